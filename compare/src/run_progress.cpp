// The progress of a DEM run on stderr (run_progress.hpp).
#include "demla/compare/run_progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

#include "demla/compare/progress.hpp"
#include "demla/experiments/cliff_fronts.hpp"

namespace demla::compare {

StatusLines::StatusLines(std::string prefix, bool quiet)
    : prefix_(std::move(prefix)), quiet_(quiet), tty_(isatty(fileno(stderr)) != 0) {}

void StatusLines::line(const std::string& text) {
  if (quiet_) return;
  std::fprintf(stderr, "%s%s: %s\n", tty_ && showing_ ? "\r\033[K" : "", prefix_.c_str(), text.c_str());
  std::fflush(stderr);
  showing_ = false;
}

void StatusLines::in_place(const std::string& text) {
  if (quiet_) return;
  if (!tty_) return line(text);
  std::fprintf(stderr, "\r\033[K%s: %s", prefix_.c_str(), text.c_str());
  std::fflush(stderr);
  showing_ = true;
}

void StatusLines::end_in_place() {
  if (quiet_ || !showing_) return;
  std::fprintf(stderr, "\n");
  std::fflush(stderr);
  showing_ = false;
}

std::string progress_text(const dem::RunProgress& p, std::uint64_t step, double time_s) {
  std::string eta;
  if (p.final) {
    eta = "done";
  } else {
    eta = eta_text(p.eta_s);
    if (p.unbalanced_target) {
      char to[64];
      std::snprintf(to, sizeof to, " to unbalanced < %.3g", *p.unbalanced_target);
      eta += to;
      if (!p.eta_s && p.eta_at_most_s) eta += " (at most " + format_duration(*p.eta_at_most_s) + ")";
    }
  }
  char pct[16] = "";
  if (p.fraction >= 0) std::snprintf(pct, sizeof pct, " %.1f%%", 100.0 * p.fraction);
  char line[400];
  std::snprintf(line, sizeof line, "%s%sstep %llu%s  t = %.5g s  KE = %.4g J  unbalanced %.3g  %.0f steps/s  %s",
                p.label.c_str(), p.label.empty() ? "" : ": ", static_cast<unsigned long long>(step), pct, time_s,
                p.kinetic_energy_J, p.unbalanced_force_ratio, p.steps_per_s, eta.c_str());
  return line;
}

void print_stages(StatusLines& out, std::function<std::string(std::size_t)> label, dem::DriverHooks& hooks) {
  hooks.progress_every_s = out.tty() ? 0.25 : 10.0;
  hooks.on_progress = [&out](const dem::State& s, const dem::RunProgress& p) {
    if (!p.final) return out.in_place(progress_text(p, s.step, s.time_s));
    if (out.tty()) {
      out.in_place(progress_text(p, s.step, s.time_s));
      out.end_in_place();
    }
  };
  hooks.on_stage_start = [&out, label](const dem::State& s, const dem::StageCursor& c, const dem::Stage&) {
    char at[96];
    std::snprintf(at, sizeof at, " at step %llu (t = %.6g s)", static_cast<unsigned long long>(s.step), s.time_s);
    out.line(label(c.stage) + (s.step == c.start_step ? " starts" : " resumes") + at);
  };
  hooks.on_stage_end = [&out, label](const dem::State& s, const dem::StageResult& r) {
    char at[160];
    std::snprintf(at, sizeof at, " ends at step %llu (%llu steps, t = %.6g s", static_cast<unsigned long long>(s.step),
                  static_cast<unsigned long long>(r.end_step - r.start_step), s.time_s);
    std::string did = at;
    if (r.bonds_formed > 0) did += ", " + counted(r.bonds_formed, "bond") + " formed";
    if (r.discs_removed > 0) did += ", " + counted(r.discs_removed, "disc") + " removed";
    out.line(label(r.stage) + did + "): " + to_string(r.status) + ": " + r.reason);
  };
}

// ---- The cliff -------------------------------------------------------------------------------

namespace {

// `hook` (may be empty) preceded by `first`.
template <class F, class G> F preceded(F hook, G first) {
  if (!hook) return F(std::move(first));
  return F([hook = std::move(hook), first = std::move(first)](const auto&... a) {
    first(a...);
    hook(a...);
  });
}

}  // namespace

void CliffProgress::attach(dem::CliffRunHooks& h) {
  print_stages(out_, [this](std::size_t k) { return dem::stage_label(*scene_, k); }, h.preparation);
  h.on_preparation = preceded(h.on_preparation,
                                                              [this](const dem::CliffPreparationStart& p) { preparation(p); });
  h.on_weathering =
      preceded(h.on_weathering, [this](const dem::CliffWeatheringStart& w) { weathering(w); });
  h.on_event = preceded(
      h.on_event, [this](const char* what, const dem::SuccessiveFailure& f, const dem::State& s) { event(what, f, s); });
  h.on_trial = preceded(
      h.on_trial, [this](int index, double c, bool stood, const dem::State& s) { trial(index, c, stood, s); });
  h.on_weathered = preceded(h.on_weathered, [this](const dem::SuccessiveResult& r) {
    out_.end_in_place();
    out_.line("weathering: " + r.stop_message);
  });
  h.on_fronts_event = preceded(
      h.on_fronts_event, [this](const char* what, const dem::FrontsEvent& e, const dem::State& s) { fronts_event(what, e, s); });
  h.on_fronts_series =
      preceded(h.on_fronts_series, [this](const dem::RetreatPoint& p, const dem::State& s) { fronts_series(p, s); });
  h.on_fronts_weathered = preceded(h.on_fronts_weathered, [this](const dem::FrontsResult& r) {
    out_.end_in_place();
    out_.line("weathering fronts: " + r.stop_message + " (" + counted(r.events.size(), "event") + ", " +
              std::to_string(r.dem_steps) + " steps)");
  });
}

void CliffProgress::fronts_event(const char* what, const dem::FrontsEvent& e, const dem::State& s) {
  if (std::string(what) == "onset") return;  // the line at rest says it all
  char line[400];
  std::snprintf(line, sizeof line,
                "event %d at %.4g yr (onset step %llu, rest step %llu, %s): %s, crest L/H %s (surface %.3f), detached %.4f H^2 "
                "(%u discs, largest bonded cluster %.4f H^2), %u removed, %u left",
                e.index, e.time_yr, static_cast<unsigned long long>(e.onset_step), static_cast<unsigned long long>(s.step),
                e.rest_by.empty() ? "not at rest" : e.rest_by.c_str(), e.kind.c_str(), dem::bonded_crest_text(e.L_over_H).c_str(), e.L_surface_over_H, e.detached_area_over_H2,
                e.moved_particles, e.largest_cluster_area_over_H2, e.removed_particles, e.particles_at_rest);
  out_.line(line);
}

void CliffProgress::fronts_series(const dem::RetreatPoint& p, const dem::State& s) {
  const auto now = Clock::now();
  if (!out_.tty() && std::chrono::duration<double>(now - last_series_line_).count() < 10.0) return;
  last_series_line_ = now;
  const double elapsed = std::chrono::duration<double>(now - t0_).count();
  std::optional<double> eta;
  if (p.time_yr > 0.0 && max_years_ > p.time_yr) eta = elapsed * (max_years_ - p.time_yr) / p.time_yr;
  char line[240];
  std::snprintf(line, sizeof line, "weathering fronts: %.4g of %.4g yr, crest L/H %s (surface %.3f) (step %llu), %s", p.time_yr,
                max_years_, dem::bonded_crest_text(p.L_over_H).c_str(), p.L_surface_over_H, static_cast<unsigned long long>(s.step), eta_text(eta).c_str());
  out_.in_place(line);
}

void CliffProgress::preparation(const dem::CliffPreparationStart& p) {
  scene_ = &p.scene;
  const dem::CliffDerived d = dem::derive(p.spec);
  char line[600];
  std::snprintf(line, sizeof line,
                "%s: %u discs, lambda %g, tan phi_mu %.6g (calibration %s), bonds %.6g N, dt %.4g s%s | writing %s",
                cliff_file_.c_str(), p.state.particles.size(), p.spec.lambda, d.tan_phi_mu,
                p.spec.calibration_source.c_str(), d.bond_c_mu_N_per_m, p.state.dt_s,
                p.resumed_from ? (" | resuming " + p.resumed_from->string() + " at step " + std::to_string(p.state.step)).c_str()
                               : "",
                p.run_file.string().c_str());
  out_.line(line);
}

double fronts_horizon_yr(const dem::CliffWeatheringStart& w) {
  return w.fully_weathered_yr > 0.0 ? std::min(w.max_years, w.fully_weathered_yr) : w.max_years;
}

void CliffProgress::weathering(const dem::CliffWeatheringStart& w) {
  failures_ = w.failures;
  failures_kept_ = w.failures_kept;
  if (w.policy == dem::WeatheringPolicy::fronts) {
    out_.line("weathering fronts, " + dem::to_string(w.erosion) + " erosion, into " + w.file.string() + " ...");
    if (w.resumed_from) {
      out_.line("resuming the fronts after event " + std::to_string(w.failures_kept) + " (at rest) from step " +
                std::to_string(w.resumed_step) + " of " + w.resumed_from->string());
    } else if (!w.not_resumed.empty()) {
      out_.line(w.progress_file.string() + " not resumed: " + w.not_resumed + "; the fronts start from the prepared state");
    }
    max_years_ = fronts_horizon_yr(w);
    t0_ = last_series_line_ = Clock::now();
    return;
  }
  out_.line("uniform weathering to " + counted(w.failures, "failure") + ", " + dem::to_string(w.erosion) + " erosion ...");
  if (w.resumed_from) {
    char what[160];
    if (w.lowering) {
      std::snprintf(what, sizeof what, "inside failure %d's bracket (after %s)", w.lowering->index,
                    counted(w.lowering->lowering_steps, "lowering step").c_str());
    } else {
      std::snprintf(what, sizeof what, "after failure %d%s", w.failures_kept, w.last_at_rest ? "" : " (not yet at rest)");
    }
    out_.line(std::string("resuming the weathering ") + what + " from step " + std::to_string(w.resumed_step) + " of " +
              w.resumed_from->string() + ", into " + w.file.string());
  } else if (!w.not_resumed.empty()) {
    out_.line(w.progress_file.string() + " not resumed: " + w.not_resumed + "; the weathering starts from the prepared state");
  }
  // A resumed bracket goes on counting its trials after its standing lowering steps.
  bracket_index_ = w.lowering ? w.lowering->index : 0;
  bracket_trials_ = w.lowering ? static_cast<int>(w.lowering->lowering_steps) : 0;
  t0_ = last_rest_ = last_trial_line_ = Clock::now();
  per_failure_s_ = 0.0;
}

void CliffProgress::event(const char* what, const dem::SuccessiveFailure& f, const dem::State& s) {
  char line[480];
  if (std::string(what) == "onset") {
    std::snprintf(line, sizeof line,
                  "failure %d of %u onset at step %llu: c/(gamma H) = %.4f (bracket %.4f - %.4f), rearmost moving top disc "
                  "at %.3f H, %s moving",
                  f.index, failures_, static_cast<unsigned long long>(s.step), f.c_over_gammaH, f.c_fail_over_gammaH,
                  f.c_over_gammaH, f.L_onset_over_H, counted(f.moving_particles, "disc").c_str());
  } else {
    // The time left at the rate of the failures done in this invocation.
    last_rest_ = Clock::now();
    const int done_here = f.index - failures_kept_;
    per_failure_s_ = std::chrono::duration<double>(last_rest_ - t0_).count() / std::max(1, done_here);
    const int left = static_cast<int>(failures_) - f.index;
    const std::string eta =
        left > 0 ? "; " + counted(static_cast<std::size_t>(left), "failure") + " left, " +
                       eta_text(eta_from_fraction(done_here, done_here + left, per_failure_s_ * done_here)) +
                       " (if each takes as long as those so far)"
                 : "";
    const std::string quiet_phase =
        f.quiet_steps ? ", quiet phase " + std::to_string(f.quiet_steps) + " damped steps moved discs by up to " +
                            std::to_string(f.quiet_move_over_r_max).substr(0, 6) + " r_max"
                      : "";
    std::snprintf(line, sizeof line, "failure %d of %u at rest at step %llu (%s): a %s, crest at %.3f H, %s removed, %u left%s%s",
                  f.index, failures_, static_cast<unsigned long long>(s.step),
                  f.rest_by.empty() ? "not at rest" : f.rest_by.c_str(), f.kind.c_str(), f.L_over_H,
                  counted(f.removed_particles, "disc").c_str(), f.particles_at_rest, quiet_phase.c_str(), eta.c_str());
  }
  out_.line(line);
}

void CliffProgress::trial(int index, double c_over_gammaH, bool stood, const dem::State& s) {
  if (index != bracket_index_) {
    bracket_index_ = index;
    bracket_trials_ = 0;
  }
  ++bracket_trials_;
  const auto now = Clock::now();
  if (!out_.tty() && std::chrono::duration<double>(now - last_trial_line_).count() < 10.0) return;
  last_trial_line_ = now;
  // The failures from this one on at the time per failure so far, less the time since the
  // last rest; unknown before a first failure, or once this one runs over.
  std::optional<double> eta;
  if (per_failure_s_ > 0.0) {
    const double left_s = per_failure_s_ * (static_cast<int>(failures_) - index + 1) -
                          std::chrono::duration<double>(now - last_rest_).count();
    if (left_s > 0.0) eta = left_s;
  }
  char line[240];
  std::snprintf(line, sizeof line, "failure %d of %u: trial %d at c/(gamma H) = %.5f %s (step %llu), %s", index, failures_,
                bracket_trials_, c_over_gammaH, stood ? "stands" : "fails", static_cast<unsigned long long>(s.step),
                eta_text(eta).c_str());
  out_.in_place(line);
}

}  // namespace demla::compare
