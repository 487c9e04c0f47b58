// The direct tension test (tension.hpp): release, grips, pull, the stress on the top grip.
#include "demla/experiments/tension.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "demla/dem/bonding.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/text/number.hpp"

namespace demla::dem {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

[[noreturn]] void refuse(const char* field, const std::string& what) {
  throw std::invalid_argument(std::string("tension test '") + field + "' " + what);
}

}  // namespace

TensionResult pull_apart(const Scene& scene, State& state, const TensionPull& pull) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(pull.grip_depth_m > 0.0) || !std::isfinite(pull.grip_depth_m)) refuse("grip_depth_m", "must be > 0");
  if (!(pull.strain_rate_per_s > 0.0) || !std::isfinite(pull.strain_rate_per_s)) refuse("strain_rate_per_s", "must be > 0");
  if (!(pull.max_strain > 0.0) || !std::isfinite(pull.max_strain)) refuse("max_strain", "must be > 0");
  if (!(pull.stop_after_peak_fraction >= 0.0 && pull.stop_after_peak_fraction < 1.0))
    refuse("stop_after_peak_fraction", "must be in [0, 1)");
  if (pull.record_every_steps < 1) refuse("record_every_steps", "must be >= 1");
  if (pull.max_steps < 1) refuse("max_steps", "must be >= 1");
  ParticleStore& P = state.particles;
  TensionResult res;
  // The bounding box, and the grips: 1 top, 2 bottom (by disc index; the engine may reorder
  // the arrays, so by id once running).
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    x0 = std::min(x0, P.x_m[p] - P.radius_m[p]);
    x1 = std::max(x1, P.x_m[p] + P.radius_m[p]);
    y0 = std::min(y0, P.y_m[p] - P.radius_m[p]);
    y1 = std::max(y1, P.y_m[p] + P.radius_m[p]);
  }
  res.width_m = x1 - x0;
  res.height_m = y1 - y0;
  std::uint32_t n_ids = 0;
  for (std::uint32_t p = 0; p < P.size(); ++p) n_ids = std::max(n_ids, P.id[p] + 1);
  std::vector<std::uint8_t> grip(n_ids, 0);
  const double v_top = pull.strain_rate_per_s * res.height_m;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    const bool top = P.y_m[p] > y1 - pull.grip_depth_m, bottom = P.y_m[p] < y0 + pull.grip_depth_m;
    if (!top && !bottom) continue;
    grip[P.id[p]] = top ? 1 : 2;
    (top ? res.top_grip : res.bottom_grip) += 1;
    P.inv_mass_per_kg[p] = 0.0;  // kinematic from now on (conform_state keeps it)
    P.vx_m_per_s[p] = 0.0;
    P.vy_m_per_s[p] = top ? v_top : 0.0;
    if (!P.omega_rad_per_s.empty()) P.omega_rad_per_s[p] = 0.0;
  }
  if (res.top_grip == 0 || res.bottom_grip == 0) refuse("grip_depth_m", "leaves a grip with no disc");
  evaluate_forces(scene, state);

  // The strain from one top-grip disc's travel (all of the grip moves alike).
  std::uint32_t probe = 0;
  while (grip[P.id[probe]] != 1) ++probe;  // the top grip is not empty (checked above)
  const std::uint32_t probe_id = P.id[probe];
  const double top_y0 = P.y_m[probe];
  // The record of a state: the pull on the top grip from the discs outside it.
  auto record = [&](const State& s) {
    TensionRecord r;
    r.step = s.step;
    const ParticleStore& Q = s.particles;
    for (std::uint32_t p = 0; p < Q.size(); ++p) {
      if (Q.id[p] == probe_id) r.strain = (Q.y_m[p] - top_y0) / res.height_m;
    }
    double fy_on_grip = 0.0;
    const ContactStore& C = s.contacts;
    for (std::uint32_t c = 0; c < C.size(); ++c) {
      const bool gi = grip[Q.id[C.i[c]]] == 1, gj = grip[Q.id[C.j[c]]] == 1;
      if (gi == gj) continue;
      fy_on_grip += gj ? C.fy_N[c] : -C.fy_N[c];  // fy_N: the force on j
    }
    r.stress_Pa = -fy_on_grip / res.width_m;
    const Monitors m = compute_monitors(scene, s);
    r.bonds_intact = m.bonds_intact;
    r.bonds_broken_tension = m.bonds_broken_tension;
    r.bonds_broken_shear = m.bonds_broken_shear;
    return r;
  };
  res.series.push_back(record(state));
  const std::uint64_t step0 = state.step;
  Observer obs;
  obs.every_steps = pull.record_every_steps;
  obs.on_state = [&](const State& s) {
    if (s.step == res.series.back().step) return true;
    res.series.push_back(record(s));
    const TensionRecord& r = res.series.back();
    if (r.stress_Pa > res.peak_stress_Pa) {
      res.peak_stress_Pa = r.stress_Pa;
      res.strain_at_peak = r.strain;
    }
    if (pull.stop_after_peak_fraction > 0.0 && res.peak_stress_Pa > 0.0 &&
        r.stress_Pa < pull.stop_after_peak_fraction * res.peak_stress_Pa) {
      res.peaked = true;
      return false;
    }
    return r.strain < pull.max_strain;
  };
  const RunResult rr = run(scene, state, after_steps(state, pull.max_steps), obs);
  res.status = rr.status;
  res.message = is_trouble(rr.status) ? rr.message
                : res.peaked ? "peak " + text::significant(res.peak_stress_Pa / 1e3, 6) + " kPa at strain " +
                                   text::significant(res.strain_at_peak, 4) + ", then below " +
                                   text::significant(pull.stop_after_peak_fraction, 3) + " of it"
                             : "no drop below " + text::significant(pull.stop_after_peak_fraction, 3) +
                                   " of the peak by strain " + text::significant(res.series.back().strain, 4);
  res.steps = state.step - step0;
  res.seconds = seconds_since(t0);
  return res;
}

TensionTest run_tension_test(const TensionSpec& spec) {
  if (!spec.specimen.bonds) refuse("specimen.bonds", "must be set: a tension test needs bonds");
  if (!(spec.grip_depth_over_r_max > 0.0) || !std::isfinite(spec.grip_depth_over_r_max))
    refuse("grip_depth_over_r_max", "must be > 0");
  TensionTest t;
  Specimen sp = build_biaxial_specimen(spec.specimen);
  Scene& scene = sp.scene;
  State& state = sp.state;
  t.isotropic = compress_isotropically(scene, state, spec.specimen);
  t.mean_diameter_m = t.isotropic.reference.mean_diameter_m;
  // Friction and bonds on the contacts present, as the biaxial loading sets them.
  scene.material.tan_phi_mu = spec.specimen.tan_phi_mu;
  Bonds b = *spec.specimen.bonds;
  b.bond_initial_contacts = false;
  scene.bonds = b;
  conform_state(scene, state);
  t.bonds_formed = bond_contacts(scene, state, b.c_mu_N_per_m);
  t.bond_tensile_strength_N_per_m =
      spec.specimen.tan_phi_mu > 0.0 ? b.c_mu_N_per_m / spec.specimen.tan_phi_mu : std::numeric_limits<double>::infinity();
  // Release: every wall moves away from the specimen (bottom and left down and left, top and
  // right up and right) at the pull's top speed and more, so none touches it again.
  const BiaxialWalls bw = find_biaxial_walls(scene);
  const double H0 = t.isotropic.reference.height_m;
  const double v = std::max(1.0, 4.0 * spec.pull.strain_rate_per_s) * H0;
  set_wall_velocity(scene, state, bw.bottom, {0.0, -v});
  set_wall_velocity(scene, state, bw.left, {-v, 0.0});
  set_wall_velocity(scene, state, bw.top, {0.0, v});
  set_wall_velocity(scene, state, bw.right, {v, 0.0});
  validate(scene);
  evaluate_forces(scene, state);
  if (spec.release_steps > 0) {
    const RunResult rr = run(scene, state, after_steps(state, spec.release_steps));
    if (is_trouble(rr.status)) {
      t.pull.status = rr.status;
      t.pull.message = "while released: " + rr.message;
      return t;
    }
  }
  // Clear of the specimen now: the walls stay where they are.
  for (std::size_t w : {bw.bottom, bw.left, bw.top, bw.right}) set_wall_fixed(scene, state, w);
  TensionPull pull = spec.pull;
  pull.grip_depth_m = spec.grip_depth_over_r_max * spec.specimen.r_max_m;
  t.pull = pull_apart(scene, state, pull);
  return t;
}

}  // namespace demla::dem
