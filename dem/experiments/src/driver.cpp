// The driver of a DEM run (driver.hpp).
#include "demla/experiments/driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "demla/dem/monitors.hpp"
#include "demla/dem/run_file.hpp"
#include "demla/dem/scene_io.hpp"

namespace demla::dem {

std::optional<double> eta_from_fraction(double done, double total, double elapsed_s) {
  if (!std::isfinite(done) || !std::isfinite(total) || !std::isfinite(elapsed_s) || !(done > 0.0)) return std::nullopt;
  if (done >= total) return 0.0;
  return elapsed_s * (total - done) / done;
}

std::optional<double> eta_to_threshold(double value0, double value, double target, double elapsed_s) {
  for (const double v : {value0, value, target, elapsed_s})
    if (!std::isfinite(v) || !(v > 0.0)) return std::nullopt;
  if (value <= target) return 0.0;
  if (value >= value0) return std::nullopt;
  const double rate_per_s = std::log(value0 / value) / elapsed_s;
  return std::log(value / target) / rate_per_s;
}

std::string stage_label(const Scene& scene, std::size_t k) {
  const std::string& name = scene.stages.at(k).name;
  return "stage " + std::to_string(k + 1) + "/" + std::to_string(scene.stages.size()) + (name.empty() ? "" : " '" + name + "'");
}

namespace {

using Clock = std::chrono::steady_clock;

// The progress of one stage (or of a run without stages) in this call: what it waits for,
// from the state it began with, and when its next report is due.
class StageClock {
 public:
  StageClock(const Scene& in_force, const State& s, double every_s) : scene_(in_force), every_s_(every_s),
      start_step_(s.step), start_time_s_(s.time_s), t0_(Clock::now()), last_(t0_) {}

  // Stage k of `base` begun (or resumed) at `c`.
  void wait_for(const StageStop& u, const StageCursor& c) {
    if (u.equilibrium) {
      if (u.equilibrium->criterion == EquilibriumCriterion::unbalanced_force_ratio) target_ = u.equilibrium->value;
      const std::optional<std::uint64_t> cap = u.steps ? u.steps : u.max_steps;
      if (cap) cap_step_ = c.start_step + *cap;
      return;
    }
    if (u.steps) end_step_ = c.start_step + *u.steps;
    if (u.time_s) end_time_s_ = c.start_time_s + *u.time_s;
  }
  // A run without stages.
  void wait_for(const StopCondition& stop) {
    end_step_ = stop.end_step;
    end_time_s_ = stop.end_time_s;
  }

  bool due() const { return std::chrono::duration<double>(Clock::now() - last_).count() >= every_s_; }

  RunProgress report(const State& s, bool final) {
    last_ = Clock::now();
    RunProgress p;
    const Monitors m = compute_monitors(scene_, s);
    p.kinetic_energy_J = m.kinetic_energy_J;
    p.unbalanced_force_ratio = m.unbalanced_force_ratio;
    p.contacts_active = m.contacts_active;
    p.wall_s = std::chrono::duration<double>(last_ - t0_).count();
    const double steps_done = double(s.step - start_step_);
    p.steps_per_s = p.wall_s > 0 ? steps_done / p.wall_s : 0.0;
    if (end_step_ && *end_step_ > start_step_) p.fraction = steps_done / double(*end_step_ - start_step_);
    if (end_time_s_ && *end_time_s_ > start_time_s_)
      p.fraction = std::max(p.fraction, (s.time_s - start_time_s_) / (*end_time_s_ - start_time_s_));
    if (p.fraction >= 0) p.fraction = std::min(p.fraction, 1.0);
    p.final = final;
    p.unbalanced_target = target_;
    if (final) return p;
    if (p.fraction >= 0) {
      p.eta_s = eta_from_fraction(p.fraction, 1.0, p.wall_s);
    } else if (target_) {
      // The decay of the ratio since the stage's first report.
      if (!first_) {
        first_ = {p.unbalanced_force_ratio, p.wall_s};
      } else {
        p.eta_s = eta_to_threshold(first_->first, p.unbalanced_force_ratio, *target_, p.wall_s - first_->second);
      }
      if (!p.eta_s && cap_step_)
        p.eta_at_most_s = eta_from_fraction(steps_done, double(*cap_step_) - double(start_step_), p.wall_s);
    }
    return p;
  }

 private:
  const Scene& scene_;
  double every_s_;
  std::uint64_t start_step_;
  double start_time_s_;
  std::optional<std::uint64_t> end_step_, cap_step_;
  std::optional<double> end_time_s_, target_;
  Clock::time_point t0_, last_;
  std::optional<std::pair<double, double>> first_;  // (unbalanced ratio, wall s) at the first report
};

// Whether the run goes on after `s`; says why not.
struct StopCheck {
  const DriverOptions& o;
  bool interrupted = false;
  bool operator()(const State& s) {
    if (o.hooks.interrupted && o.hooks.interrupted()) {
      interrupted = true;
      return false;
    }
    return !(o.stop_at_step && s.step >= *o.stop_at_step);
  }
};

// The Observer handing states to the output (when there is one) and to `also` at the steps
// that are multiples of o.every_steps (as RunOutput::observer does).
Observer observer_of(const DriverOptions& o, std::function<bool(const State&)> also) {
  if (o.output) return o.output->observer(std::move(also), o.every_steps);
  Observer obs;
  obs.every_steps = o.every_steps;
  obs.on_state = [also = std::move(also), every = o.every_steps](const State& s) {
    return every == 0 || s.step % every != 0 || also(s);
  };
  return obs;
}

DriverResult drive_unstaged(const Scene& scene, State& state, const DriverOptions& o) {
  const StopCondition stop = o.stop ? *o.stop : scene.stop;
  StopCheck go{o};
  StageClock clock(scene, state, o.hooks.progress_every_s);
  clock.wait_for(stop);
  const StageCursor none;
  DriverResult r;
  if (o.output) o.output->observe(state);
  const Observer writer = observer_of(o, [&](const State& s) {
    if (!go(s)) return false;
    if (o.hooks.on_progress && clock.due()) o.hooks.on_progress(s, clock.report(s, false));
    return true;
  });
  Observer obs;
  obs.every_steps = writer.every_steps;
  obs.on_state = [&](const State& s) { return writer.on_state(s) && (!o.hooks.on_state || o.hooks.on_state(s, none)); };
  r.run = run(scene, state, stop, obs);
  if (o.hooks.on_progress) o.hooks.on_progress(state, clock.report(state, true));
  r.outcome = outcome_of(r.run);
  if (r.run.status == RunStatus::stopped_by_observer && go.interrupted) r.outcome = RunOutcome::interrupted;
  if (o.output) o.output->finish(state, r.run, r.outcome);
  return r;
}

DriverResult drive_staged(const Scene& scene, State& state, const DriverOptions& o) {
  const std::size_t n = scene.stages.size();
  DriverResult r;
  for (const StageRecord& rec : o.prior) {
    if (rec.stage < o.from.stage) r.records.push_back(rec);
  }
  if (o.output) {
    for (const StageRecord& rec : r.records) o.output->write_stage(rec);
    o.output->enter_stage(std::min(o.from.stage, n - 1));
    o.output->observe(state);
  }
  std::vector<Scene> scenes;
  for (std::size_t k = 0; k < n; ++k) scenes.push_back(scene_for_stage(scene, k));
  std::optional<StageClock> clock;
  std::optional<std::size_t> stage;  // the stage running
  StopCheck go{o};
  const Observer writer = observer_of(o, [&](const State& s) {
    if (!go(s)) return false;
    if (clock && o.hooks.on_progress && clock->due()) {
      RunProgress p = clock->report(s, false);
      p.stage = *stage;
      p.stages = n;
      p.label = stage_label(scene, *stage);
      o.hooks.on_progress(s, p);
    }
    return true;
  });
  StageObserver obs;
  obs.every_steps = writer.every_steps;
  obs.on_state = [&](const State& s, const StageCursor& c) {
    if (!writer.on_state(s)) return false;
    return !o.hooks.on_state || o.hooks.on_state(s, c);
  };
  obs.on_stage_start = [&](const State& s, const StageCursor& c, const Stage& st) {
    StageRecord rec;
    rec.stage = c.stage;
    rec.name = st.name;
    rec.start_step = c.start_step;
    rec.start_time_s = c.start_time_s;
    if (o.output) {
      o.output->enter_stage(c.stage);
      o.output->write_stage(rec);
    }
    stage = c.stage;
    clock.emplace(scenes[c.stage], s, o.hooks.progress_every_s);
    clock->wait_for(st.until, c);
    if (o.hooks.on_stage_start) o.hooks.on_stage_start(s, c, st);
  };
  obs.on_stage_end = [&](const State& s, const StageResult& sr) {
    if (clock && o.hooks.on_progress) {
      RunProgress p = clock->report(s, true);
      p.stage = sr.stage;
      p.stages = n;
      p.label = stage_label(scene, sr.stage);
      o.hooks.on_progress(s, p);
    }
    clock.reset();
    const StageRecord rec = stage_record(sr, s.time_s);
    if (o.output) o.output->write_stage(rec);
    r.records.push_back(rec);
    if (o.hooks.on_stage_end) o.hooks.on_stage_end(s, sr);
  };
  r.stages = run_stages(scene, state, obs, o.from);
  for (const StageResult& sr : r.stages) r.run.steps_run += sr.run.steps_run;
  if (r.stages.empty()) {
    r.run.message = "all " + std::to_string(n) + " stages were done at step " + std::to_string(state.step);
  } else {
    const StageResult& last = r.stages.back();
    r.run.status = last.status == StageStatus::stopped_by_observer ? RunStatus::stopped_by_observer : last.run.status;
    r.run.last_good_step = last.run.last_good_step;
    r.run.message = stage_label(scene, last.stage) + ": " + to_string(last.status) + ": " + last.reason;
    if (is_trouble(r.run.status)) {
      r.outcome = RunOutcome::failed;
    } else if (last.status == StageStatus::stopped_by_observer && go.interrupted) {
      r.outcome = RunOutcome::interrupted;
    } else {
      r.outcome = stage_done(last.status) && last.stage + 1 == n ? RunOutcome::finished : RunOutcome::stopped;
    }
  }
  if (o.output) o.output->finish(state, r.run, r.outcome);
  return r;
}

}  // namespace

std::string restart_nothing_left(const Scene& scene, const StopCondition& stop, const State& state,
                                 const StageCursor& cursor, const std::filesystem::path& source) {
  const std::string at = " at step " + std::to_string(state.step);
  if (!scene.stages.empty()) {
    if (cursor.stage < scene.stages.size()) return "";
    return "all " + std::to_string(scene.stages.size()) + " stages ended" + at +
           "; add a stage to the scene to run longer (a restart runs the stages after the last one done)";
  }
  std::string source_status;
  std::uint64_t source_final = 0;
  try {
    const RunFileSummary src = summarize_run_file(source);
    source_status = src.status;
    for (const auto& [k, v] : src.root_attributes) {
      if (k == "final_step") source_final = std::stoull(v);
    }
  } catch (const std::exception&) {
    // a standalone checkpoint file: no status of its own
  }
  std::string why;
  if (stop.end_step && state.step >= *stop.end_step) {
    why = "the run reached its end_step = " + std::to_string(*stop.end_step) + at;
  } else if (stop.end_time_s && state.time_s >= *stop.end_time_s - 1e-6 * state.dt_s) {
    why = "the run reached its end_time_s = " + format_double(*stop.end_time_s) + at;
  } else if (stop.monitor && source_status == "monitor_crossed" && source_final == state.step) {
    why = "its stop monitor crossed" + at;
  }
  return why.empty() ? why : why + "; give --steps N to run N steps more";
}

DriverResult drive_run(const Scene& scene, State& state, const DriverOptions& options) {
  return scene.stages.empty() ? drive_unstaged(scene, state, options) : drive_staged(scene, state, options);
}

}  // namespace demla::dem
