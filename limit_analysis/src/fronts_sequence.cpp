// Successive failures in time under a cohesion field: a time root per failure, then the uniform
// sequence's profile update.
#include "demla/la/fronts_sequence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <boost/math/tools/toms748_solve.hpp>

#include "sequence_steps.hpp"
#include "validate.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

// A search that cannot go on: ends the run with its reason.
struct SearchStop {
  StopReason reason;
  std::string message;
};

}  // namespace

void TimeSearch::validate() const {
  quadrature.validate();
  if (!(max_time_yr > 0.0) || !std::isfinite(max_time_yr)) detail::throw_invalid("time.max_time_yr", max_time_yr, "finite and > 0");
  if (!(time_tolerance_rel >= 1e-15 && time_tolerance_rel <= 1e-3))
    detail::throw_invalid("time.time_tolerance_rel", time_tolerance_rel, "in [1e-15, 1e-3]");
}

void FrontsScene::validate() const {
  cliff.validate();
  fronts.validate();
  time.validate();
}

namespace {

void validate_cliff_for_field(const SequenceScene& cliff) {
  cliff.validate();
  if (!(cliff.phi_deg > 0.0))
    detail::throw_invalid("phi_deg", cliff.phi_deg, "> 0 in a cohesion field (the phi = 0 deep-circle limit is not taken there)");
  if (cliff.search.crack.mode != CrackMode::none)
    throw std::invalid_argument("search.crack.mode = " + std::string(to_string(cliff.search.crack.mode)) +
                                ": must be none in a cohesion field (cracked mechanisms are not supported there)");
}

}  // namespace

TimedSequenceResult run_field_sequence(const SequenceScene& cliff, const CohesionField& field, const TimeSearch& time) {
  validate_cliff_for_field(cliff);
  time.validate();
  const auto t0 = std::chrono::steady_clock::now();
  TimedSequenceResult res;
  res.cliff = cliff;
  const double h = cliff.height_m;
  const double tan_phi = std::tan(cliff.phi_deg * deg);
  const double ref_over_gammaH = field.reference_cohesion_Pa() / (cliff.unit_weight_N_per_m3 * h);
  // In units of H, as the uniform sequence (the field is evaluated in metres).
  SequenceScene unit_scene = cliff;
  unit_scene.height_m = 1.0;
  Profile profile = initial_profile(unit_scene);
  res.profiles.push_back(profile.scaled(h));
  const double crest0_x = profile.crest_m().x();
  double t_prev = 0.0;
  double l_prev = 0.0;
  res.stop = StopReason::completed;
  for (int k = 1; k <= cliff.failures; ++k) {
    const std::string which = "failure " + std::to_string(k) + ": ";
    profile = detail::with_front_room(detail::with_top_room(profile, top_room_over_H(cliff.search)),
                                      cliff.search.max_front_offset_over_H + 1.0);
    int searches = 0, evaluations = 0;
    // The critical search in the field at time t, cached by time (the root's bracket ends).
    std::vector<std::pair<double, CriticalResult>> cache;
    cache.reserve(256);  // more than the root's iterations: references into it stay valid
    const auto search_at = [&](double t) -> const CriticalResult& {
      for (const auto& [tc, cr] : cache)
        if (tc == t) return cr;
      const DissipationField dissipation = [&](const Mechanism& m) { return field_r2_integral(m, field, t, h, time.quadrature); };
      CriticalResult cr = find_critical_mechanism(profile, tan_phi, 1.0, cliff.search, dissipation);
      ++searches;
      evaluations += cr.evaluations;
      if (cr.optimizer_failed()) throw SearchStop{StopReason::optimizer_failure, which + "optimiser error at t = " + text::significant(t) + " yr"};
      if (!cr.found)
        throw SearchStop{StopReason::search_gave_up,
                         which + "the search gave up at t = " + text::significant(t) +
                             " yr: no admissible mechanism found in the search box, widened " +
                             std::to_string(cr.widenings) + " times; one may exist outside it"};
      if (!detail::finite_mechanism(cr.mechanism) || !std::isfinite(cr.c_over_gammaH))
        throw SearchStop{StopReason::numerical_trouble, which + "non-finite mechanism at t = " + text::significant(t) + " yr"};
      cache.emplace_back(t, std::move(cr));
      return cache.back().second;
    };
    // > 0: the profile's most critical mechanism does more work than it dissipates at t.
    const auto excess = [&](double t) { return search_at(t).c_over_gammaH / ref_over_gammaH - 1.0; };
    const FaceZero zero = steep_face_zero(profile, tan_phi, field, h);
    const auto layer = [&](double onset) {
      CohesionlessLayer c;
      c.onset_time_yr = onset;
      c.point_m = zero.point_m;
      c.L_over_H = l_prev;
      res.cohesionless_layer = c;
      res.stop = StopReason::cohesionless_layer;
      res.stop_message = which + "at t = " + text::significant(onset) + " yr the face is cohesionless at (" +
                         text::significant(zero.point_m.x()) + ", " + text::significant(zero.point_m.y()) +
                         ") m, steeper than phi: a cohesionless layer cannot stand there (ravelling, not a wedge)";
    };
    if (zero.time_yr <= t_prev) {
      layer(t_prev);
      break;
    }
    double t_fail = t_prev;
    bool cascade = false;
    try {
      if (excess(t_prev) >= 0.0) {
        cascade = k > 1;
      } else {
        const bool to_layer = zero.time_yr <= time.max_time_yr;
        const double t_hi = to_layer ? zero.time_yr * (1.0 - 1e-9) : time.max_time_yr;
        const double f_hi = t_hi > t_prev ? excess(t_hi) : -1.0;
        if (f_hi < 0.0) {
          if (to_layer) {
            layer(zero.time_yr);
          } else {
            res.stop = StopReason::no_failure_by_horizon;
            res.stop_message = which + "the slope still stands at the horizon t = " + text::significant(time.max_time_yr) + " yr";
          }
        } else {
          std::uintmax_t iterations = 200;
          const double tol = time.time_tolerance_rel;
          const auto bracket = boost::math::tools::toms748_solve(
              excess, t_prev, t_hi, excess(t_prev), f_hi,
              [tol](double a, double b) { return std::abs(b - a) <= tol * std::max(std::abs(a), std::abs(b)); },
              iterations);
          t_fail = bracket.second;
        }
      }
    } catch (const SearchStop& s) {
      res.stop = s.reason;
      res.stop_message = s.message;
    }
    res.searches += searches;
    res.evaluations += evaluations;
    if (res.stop != StopReason::completed) break;
    const CriticalResult& cr = search_at(t_fail);
    const Mechanism& m = cr.mechanism;
    if (k > 1 && cr.block_area_over_H2 < cliff.min_block_area_over_H2) {
      res.stop = StopReason::block_too_small;
      res.stop_message = which + "block area / H^2 = " + text::significant(cr.block_area_over_H2) +
                         " is below min_block_area_over_H2 = " + text::significant(cliff.min_block_area_over_H2);
      break;
    }
    if (cr.lengthened_profile) {
      profile = *cr.lengthened_profile;
      res.profiles.back() = profile.scaled(h);
    }
    Profile next = profile;
    try {
      next = detail::after_failure(profile, m, cr.lengthened_profile.has_value(), cliff.search);
    } catch (const std::exception& e) {
      res.stop = StopReason::numerical_trouble;
      res.stop_message = which + "profile update failed: " + e.what();
      break;
    }
    TimedFailure rec;
    rec.index = k;
    rec.time_yr = t_fail;
    rec.cascade = cascade;
    rec.c_ref_over_gammaH_needed = cr.c_over_gammaH;
    rec.mean_relative_cohesion = m.work_moment_m3 / m.c_over_gamma_m / m.dissipation_m2;
    rec.L_over_H = next.crest_m().x() - crest0_x;
    rec.block_area_over_H2 = cr.block_area_over_H2;
    rec.at_search_bound = cr.at_search_bound;
    rec.mechanism = scaled(m, h);
    rec.search = cr.governing();
    rec.search.mechanism = scaled(rec.search.mechanism, h);
    rec.evaluations = evaluations;
    rec.searches = searches;
    res.failures.push_back(rec);
    profile = std::move(next);
    res.profiles.push_back(profile.scaled(h));
    t_prev = t_fail;
    l_prev = rec.L_over_H;
  }
  if (res.stop == StopReason::completed)
    res.stop_message = std::to_string(res.failures.size()) + (res.failures.size() == 1 ? " failure" : " failures") + " computed as requested";
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

TimedSequenceResult run_fronts_sequence(const FrontsScene& scene) {
  scene.validate();
  const FrontsField field(scene.fronts, scene.cliff.height_m, scene.cliff.beta_deg * deg);
  TimedSequenceResult r = run_field_sequence(scene.cliff, field, scene.time);
  if (r.cohesionless_layer) {
    r.cohesionless_layer->face_retreat_rate_m_per_yr = scene.fronts.vx_m_per_yr;
    r.cohesionless_layer->crest_retreat_rate_m_per_yr =
        scene.fronts.vx_m_per_yr + scene.fronts.vy_m_per_yr / std::tan(scene.cliff.phi_deg * deg);
  }
  return r;
}

}  // namespace demla::la
