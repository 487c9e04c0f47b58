// The cliff under the weathering fronts (cliff_fronts.hpp): weathering in chunks, onsets by
// kinetic energy, follow to rest with erosion, events and the retreat series.
#include "demla/experiments/cliff_fronts.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla/experiments/cliff_events.hpp"
#include "demla/text/number.hpp"

namespace demla::dem {

namespace {

// The linear map macro c -> c_mu the uniform case uses (c_mu = lambda c tan^K4 / K3).
double micro_per_Pa(const CliffDerived& d) { return d.first_failure_c_mu_N_per_m / d.first_failure_cohesion_Pa; }

}  // namespace

double fronts_bond_c_mu_N_per_m(const CliffSpec& spec, const CliffDerived& d, const State& s, std::uint32_t c, double t_yr) {
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  const std::uint32_t i = C.i[c], j = C.j[c];
  const double dx = P.x_m[j] - P.x_m[i], dy = P.y_m[j] - P.y_m[i];
  const double dist = std::hypot(dx, dy);
  // The contact point on the line of centres: r_i + gap / 2 from disc i (the overlap's middle).
  const double along = dist > 0.0 ? 0.5 * (dist + P.radius_m[i] - P.radius_m[j]) / dist : 0.0;
  const double xc = P.x_m[i] + along * dx, yc = P.y_m[i] + along * dy;
  const FrontsDamage D = fronts_damage(spec.fronts, spec.height_m, xc - d.x_face_m, d.y_top_m - yc, t_yr);
  return micro_per_Pa(d) * spec.fronts.c_ini_Pa * (1.0 - D.D);
}

FrontsResult weather_fronts(const CliffSpec& spec, const Scene& prepared, const State& start, const FrontsHooks& hooks,
                            const FrontsStart* resume) {
  const auto t0 = std::chrono::steady_clock::now();
  validate(spec);
  validate_fronts(spec.fronts);
  const FrontsSpec& F = spec.fronts;
  const SuccessiveSpec& w = spec.weathering;
  const CliffDerived d = derive(spec);
  const Scene sc = weathering_scene(prepared);
  const double H = spec.height_m;
  FrontsResult out;
  State s = start;
  conform_state(sc, s);
  out.c_ini_mu_N_per_m = micro_per_Pa(d) * F.c_ini_Pa;
  out.fully_weathered_yr = cliff_fully_weathered_yr(spec);
  const double yr_per_s = F.years_per_sim_second();

  // The event measures (cliff_events.hpp), as the uniform case's.
  EventGeometry eg;
  eg.x_face_m = d.x_face_m;
  eg.width_m = d.width_m;
  eg.height_m = H;
  eg.porosity = spec.porosity;
  eg.strip_m = 2.0 * d.r_max_m;
  eg.band_m = 2.0 * d.r_max_m;
  eg.move_m = w.crest_move_over_r_max * d.r_max_m;
  std::vector<std::uint8_t> moved_before;
  auto mark = [&](const FrontsEvent& e) {
    for (std::uint32_t id : e.left_in_place_ids) {
      if (id >= moved_before.size()) moved_before.resize(id + 1, 0);
      moved_before[id] = 1;
    }
  };
  auto L_of = [&](double crest_x) { return (crest_x - d.x_face_m) / H; };

  double t_yr = 0.0;
  double next_series = 0.0;
  if (resume) {
    out.events = resume->events;
    out.series = resume->series;
    t_yr = resume->time_yr;
    next_series = resume->next_series_yr;
    out.cohesion_updates = resume->cohesion_updates;
    for (const FrontsEvent& e : out.events) mark(e);
  } else {
    set_cohesion(s, out.c_ini_mu_N_per_m);  // 0. the intact cliff
  }
  State reference = s;  // the previous rest: what an event's moves are counted from

  const RestSpec rs = rest_spec(spec, d, w);
  const double erode_m = erosion_distance_m(w, d.r_max_m, H);
  auto onset_ke = [&](const State& x) {
    if (!w.weathering.onset_bonded_only) return kinetic_energy_J(x);
    std::vector<std::uint8_t> body = has_intact_bond(x);
    for (std::uint32_t p = 0; p < x.particles.size(); ++p) body[p] = body[p] && x.particles.y_m[p] > d.y_ground_m;
    return kinetic_energy_J(x, body);
  };
  auto series_point = [&](const State& x) {
    RetreatPoint p{t_yr, L_of(crest_x_m(x, moved_before, eg)), L_of(surface_crest_x_m(x, eg)), x.step};
    out.series.push_back(p);
    return p;
  };
  if (!resume) {
    const RetreatPoint p = series_point(s);
    if (hooks.on_series) hooks.on_series(p, s);
    next_series = F.series_every_years;
  }

  // One event, from its onset state x to rest (the weathering paused): fills e.
  auto follow = [&](FrontsEvent& e, State& x) -> bool {
    const auto tf = std::chrono::steady_clock::now();
    const State onset = x;
    const std::vector<double> ref = positions_by_id(x, true);
    std::vector<std::uint32_t> removed_ids;
    auto erode = [&](State& y) {
      if (w.erosion != Erosion::strong) return;
      e.removed_particles += erode_moved(sc, y, ref, erode_m, removed_ids);
    };
    RestOutcome ro;
    try {
      ro = follow_to_rest(sc, x, rs, erode);
    } catch (const std::runtime_error& ex) {
      throw std::runtime_error("following event " + std::to_string(e.index) + " at " + text::significant(t_yr, 9) + " yr: " + ex.what());
    }
    out.dem_steps += ro.follow_steps + ro.quiet_steps;
    out.follow_steps += ro.follow_steps + ro.quiet_steps;
    e.follow_steps = ro.follow_steps;
    e.quiet_steps = ro.quiet_steps;
    e.rest_by = ro.rest_by;
    e.rest_step = x.step;
    e.rest_time_s = x.time_s;
    e.particles_at_rest = x.particles.size();
    // What the event did, on the rest profile against the previous rest.
    const EventMeasure em = measure_event(reference, x, removed_ids, moved_before, eg);
    e.L_over_H = L_of(em.crest_x_m);
    e.L_surface_over_H = L_of(surface_crest_x_m(x, eg));
    e.detached_area_over_H2 = em.detached_area_m2 / (H * H);
    e.moved_particles = em.moved;
    e.left_in_place_ids = em.left_in_place_ids;
    std::vector<std::uint32_t> moved_ids = removed_ids;
    moved_ids.insert(moved_ids.end(), em.left_in_place_ids.begin(), em.left_in_place_ids.end());
    {
      std::vector<std::uint8_t> is_moved;
      for (std::uint32_t id : moved_ids) {
        if (id >= is_moved.size()) is_moved.resize(id + 1, 0);
        is_moved[id] = 1;
      }
      const ParticleStore& R = reference.particles;
      for (std::uint32_t p = 0; p < R.size(); ++p) {
        if (R.id[p] < is_moved.size() && is_moved[R.id[p]] && R.inv_mass_per_kg[p] > 0.0) e.detached_mass_kg_per_m += 1.0 / R.inv_mass_per_kg[p];
      }
    }
    const DetachedBonds db = detached_bonds(onset, moved_ids, spec.porosity);
    e.bonded_fraction = db.bonded_fraction;
    e.largest_cluster_area_over_H2 = db.largest_cluster_area_m2 / (H * H);
    e.largest_cluster_discs = db.largest_cluster_discs;
    const double crest_move_m = fronts_crest_move_m(crest_x_m(reference, moved_before, eg), em.crest_x_m,
                                                    surface_crest_x_m(reference, eg), surface_crest_x_m(x, eg));
    e.kind = fronts_event_kind(db, H, F.wedge_min_area_over_H2, crest_move_m, eg.strip_m);
    {
      const ContactStore& C = x.contacts;
      for (std::uint32_t c = 0; c < C.size() && !C.bond.empty(); ++c) {
        if (C.bond[c] == static_cast<std::uint8_t>(BondState::intact) && C.c_mu_N_per_m[c] > 0.0) ++e.bonds_holding_at_rest;
      }
    }
    mark(e);
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
    return ro.rested;
  };

  for (;;) {
    if (t_yr >= F.max_years) {
      out.stop = "max_years";
      out.stop_message = "reached " + text::significant(F.max_years, 9) + " yr (fronts.max_years)";
      break;
    }
    // 1. A chunk of weathering: the bonds' cohesion at t, then update_every_steps steps.
    set_cohesion_by(s, [&](std::uint32_t c, double, double, double cur) {
      return std::min(cur, fronts_bond_c_mu_N_per_m(spec, d, s, c, t_yr));
    });
    ++out.cohesion_updates;
    evaluate_forces(sc, s);
    StopCondition chunk;
    chunk.end_step = s.step + F.update_every_steps;
    const double ts0 = s.time_s;
    const std::uint64_t s0 = s.step;
    const RunResult r = run(sc, s, chunk);
    out.dem_steps += s.step - s0;
    out.weathering_steps += s.step - s0;
    if (is_trouble(r.status)) {
      throw std::runtime_error("weathering fronts at " + text::significant(t_yr, 9) + " yr: " + r.message);
    }
    t_yr += (s.time_s - ts0) * yr_per_s;
    // 2. An onset: the event, followed to rest with the weathering paused.
    if (onset_ke(s) > w.weathering.onset_ke_ratio * cliff_energy_scale_J(spec, s)) {
      FrontsEvent e;
      e.index = static_cast<int>(out.events.size()) + 1;
      e.time_yr = t_yr;
      e.onset_step = s.step;
      e.onset_time_s = s.time_s;
      if (hooks.on_event) hooks.on_event("onset", e, s);
      const bool rested = follow(e, s);
      out.events.push_back(e);
      if (hooks.on_event) hooks.on_event("rest", e, s);
      out.series.push_back({t_yr, e.L_over_H, e.L_surface_over_H, s.step});
      if (hooks.on_series) hooks.on_series(out.series.back(), s);
      reference = s;
      if (!rested) {
        out.stop = "not_at_rest";
        out.stop_message = "event " + std::to_string(e.index) + " not at rest after " +
                           text::significant(w.max_follow_crossings, 9) + " crossing times";
        break;
      }
      if (hooks.on_rest) hooks.on_rest(FrontsStart{out.events, out.series, t_yr, next_series, out.cohesion_updates}, s);
      if (!(e.L_surface_over_H * H <= d.width_m - d.x_face_m - H)) {
        out.stop = "cliff_gone";
        out.stop_message = "the cliff is gone: the surface's crest is less than H from the back wall after event " + std::to_string(e.index);
        break;
      }
      if (out.events.size() >= F.max_events) {
        out.stop = "max_events";
        out.stop_message = std::to_string(F.max_events) + " events (fronts.max_events)";
        break;
      }
      if (t_yr >= out.fully_weathered_yr) {
        out.stop = "fully_weathered";
        out.stop_message = "fully weathered at " + text::significant(out.fully_weathered_yr, 9) + " yr, at rest after event " +
                           std::to_string(e.index);
        break;
      }
      continue;
    }
    // 4. The retreat series between events.
    if (t_yr >= next_series) {
      const RetreatPoint p = series_point(s);
      if (hooks.on_series) hooks.on_series(p, s);
      while (next_series <= t_yr) next_series += F.series_every_years;
    }
    if (t_yr >= out.fully_weathered_yr) {
      out.stop = "fully_weathered";
      out.stop_message = "fully weathered at " + text::significant(out.fully_weathered_yr, 9) + " yr, no event pending";
      break;
    }
  }
  out.time_yr = t_yr;
  out.final_state = std::move(s);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

double cliff_fully_weathered_yr(const CliffSpec& spec) {
  const CliffDerived d = derive(spec);
  return fronts_fully_weathered_yr(spec.fronts, spec.height_m, d.width_m - d.x_face_m);
}

std::string bonded_crest_text(double L_over_H) {
  if (std::isnan(L_over_H)) return "none";
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", L_over_H);
  return b;
}

}  // namespace demla::dem
