// Successive failures under uniform weathering with strong erosion.
#include "demla/la/sequence.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sequence_steps.hpp"
#include "validate.hpp"

namespace demla::la {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

}  // namespace

namespace detail {

// Lengthens the top piece so that the search box behind the crest stays on it.
Profile with_top_room(const Profile& p, double needed_m) {
  if (p.top_end_x_m() - p.crest_m().x() >= needed_m) return p;
  std::vector<Piece> pieces = p.pieces();
  Piece& top = pieces.back();
  top.end_m = Vec2(p.crest_m().x() + 2.0 * needed_m, top.start_m.y());
  return Profile(std::move(pieces), p.toe_piece());
}

// Lengthens the front ground so that the below-toe search box stays on it (the toe moves
// forwards when a below-toe failure removes ground in front of it).
Profile with_front_room(const Profile& p, double needed_m) {
  if (p.toe_m().x() - p.front_start_x_m() >= needed_m) return p;
  std::vector<Piece> pieces = p.pieces();
  pieces.front().start_m = Vec2(p.toe_m().x() - 2.0 * needed_m, 0.0);
  return Profile(std::move(pieces), p.toe_piece());
}

// Shortens a front ground and top that a grown search lengthened back to twice the room a
// first box needs (long pieces cost precision in the points placed on them); the next search
// lengthens them again if it grows.
Profile trimmed(const Profile& p, double top_m, double front_m) {
  std::vector<Piece> pieces = p.pieces();
  if (p.top_end_x_m() - p.crest_m().x() > 2.0 * top_m) pieces.back().end_m.x() = p.crest_m().x() + 2.0 * top_m;
  const double front_x = p.toe_m().x() - 2.0 * front_m;
  if (front_x > p.front_start_x_m() && front_x < pieces.front().end_m.x()) pieces.front().start_m.x() = front_x;
  return Profile(std::move(pieces), p.toe_piece());
}

bool finite_mechanism(const Mechanism& m) {
  return std::isfinite(m.spiral.centre_m.x()) && std::isfinite(m.spiral.centre_m.y()) && std::isfinite(m.spiral.r0_m) &&
         std::isfinite(m.theta0_rad) && std::isfinite(m.thetah_rad) && std::isfinite(m.area_m2) &&
         std::isfinite(m.first_moment_m3) && std::isfinite(m.dissipation_m2) && std::isfinite(m.c_over_gamma_m);
}

Profile after_failure(const Profile& profile, const Mechanism& m, bool lengthened, const SearchOptions& search) {
  Profile next = m.cracked() ? profile.with_cracked_block_removed(m.lower_exit, m.spiral, m.theta_tip_rad, m.thetah_rad,
                                                                  m.crack_tip_m, profile.top_point(m.crack_mouth_m.x()))
                             : profile.with_block_removed(m.lower_exit, m.spiral, m.theta0_rad, m.thetah_rad, m.upper_exit);
  if (lengthened) next = trimmed(next, top_room_over_H(search), search.max_front_offset_over_H + 1.0);
  return next;
}

}  // namespace detail

using detail::finite_mechanism;
using detail::with_front_room;
using detail::with_top_room;

bool face_needs_cohesion(double phi_deg, double beta_deg, double kh) {
  return beta_deg + std::atan(kh) / deg > phi_deg;
}

void SequenceScene::validate() const {
  if (!(phi_deg >= 0.0 && phi_deg < 90.0)) detail::throw_invalid("phi_deg", phi_deg, "in [0, 90)");
  if (!(beta_deg > 0.0 && beta_deg <= 90.0)) detail::throw_invalid("beta_deg", beta_deg, "in (0, 90]");
  // A horizontal load kh turns the resultant body force by atan(kh): the face then fails like
  // one atan(kh) steeper, so it needs cohesion while beta + atan(kh) > phi.
  const double kh = search.kh > 0.0 && search.kh < 1.0 ? search.kh : 0.0;  // search.validate() checks it
  const double psi_deg = std::atan(kh) / deg;
  if (!face_needs_cohesion(phi_deg, beta_deg, kh)) {
    if (psi_deg == 0.0)
      detail::throw_invalid("beta_deg", beta_deg, "steeper than phi_deg = " + text::significant(phi_deg) +
                                                      ": in (" + text::significant(phi_deg) + ", 90]");
    const std::string lo = text::significant(phi_deg - psi_deg);
    detail::throw_invalid("beta_deg", beta_deg,
                          "steeper than phi_deg - atan(kh) = " + lo +
                              " (else the face stands without cohesion under kh = " +
                              text::significant(search.kh) + "): in (" + lo + ", 90]");
  }
  if (!(height_m > 0.0) || !std::isfinite(height_m)) detail::throw_invalid("height_m", height_m, "finite and > 0");
  if (!(unit_weight_N_per_m3 > 0.0) || !std::isfinite(unit_weight_N_per_m3))
    detail::throw_invalid("unit_weight_N_per_m3", unit_weight_N_per_m3, "finite and > 0");
  // Cohesions are c/(gamma H) times gamma H: that product must be a normal number.
  const double gamma_h = unit_weight_N_per_m3 * height_m;
  if (!std::isfinite(gamma_h) || !(gamma_h >= std::numeric_limits<double>::min()))
    detail::throw_invalid("unit_weight_N_per_m3 * height_m", gamma_h,
                          "a normal number in Pa (gamma H overflows or underflows)");
  if (failures < 1 || failures > 1000) detail::throw_invalid("failures", failures, "an integer in [1, 1000]");
  if (!(min_block_area_over_H2 >= 0.0 && min_block_area_over_H2 < 1.0))
    detail::throw_invalid("min_block_area_over_H2", min_block_area_over_H2, "in [0, 1)");
  if (!(min_c_over_gammaH >= 0.0 && min_c_over_gammaH < 1.0))
    detail::throw_invalid("min_c_over_gammaH", min_c_over_gammaH, "in [0, 1)");
  search.validate();
}

std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::completed: return "completed";
    case StopReason::search_gave_up: return "search_gave_up";
    case StopReason::block_too_small: return "block_too_small";
    case StopReason::cohesion_too_small: return "cohesion_too_small";
    case StopReason::optimizer_failure: return "optimizer_failure";
    case StopReason::numerical_trouble: return "numerical_trouble";
    case StopReason::infinite_mechanism: return "infinite_mechanism";
    case StopReason::unbounded_cohesion: return "unbounded_cohesion";
    case StopReason::cohesionless_layer: return "cohesionless_layer";
    case StopReason::no_failure_by_horizon: return "no_failure_by_horizon";
  }
  return "unknown";
}

// The room the search needs behind the crest, in units of H: the farthest upper exit of a
// below-toe mechanism (and some).
double top_room_over_H(const SearchOptions& o) {
  return o.max_exit_offset_over_depth * (1.0 + o.max_front_offset_over_H) + 1.0;
}

Profile initial_profile(const SequenceScene& s) {
  const double h = s.height_m;
  return Profile::straight_slope(h, s.beta_deg * deg, (s.search.max_front_offset_over_H + 2.0) * h,
                                 (2.0 * top_room_over_H(s.search)) * h);
}

SequenceResult run_failure_sequence(const SequenceScene& scene) {
  scene.validate();
  const auto t0 = std::chrono::steady_clock::now();
  SequenceResult res;
  res.scene = scene;
  const double h = scene.height_m;
  const double tan_phi = std::tan(scene.phi_deg * deg);
  // The sequence is computed in units of H (the profile has height 1): the dimensionless
  // results do not depend on H at all, and nothing overflows; records are scaled to metres.
  SequenceScene unit_scene = scene;
  unit_scene.height_m = 1.0;
  Profile profile = initial_profile(unit_scene);
  res.profiles.push_back(profile.scaled(h));
  const double crest0_x = profile.crest_m().x();
  double c_prev = std::numeric_limits<double>::infinity();
  auto stop = [&](StopReason r, std::string msg) {
    res.stop = r;
    res.stop_message = std::move(msg);
  };
  res.stop = StopReason::completed;
  for (int k = 1; k <= scene.failures; ++k) {
    const std::string which = "failure " + std::to_string(k) + ": ";
    profile = with_front_room(with_top_room(profile, top_room_over_H(scene.search)),
                              scene.search.max_front_offset_over_H + 1.0);
    const CriticalResult cr = find_critical_mechanism(profile, tan_phi, 1.0, scene.search);
    res.evaluations += cr.evaluations;
    if (cr.extent == Extent::unbounded) {
      stop(StopReason::unbounded_cohesion,
           which + "kh = " + text::significant(scene.search.kh) + " exceeds tan(phi) = " +
               text::significant(tan_phi) +
               ": the level ground itself fails under this horizontal load, so no cohesion holds the slope (the "
               "upper bound is unbounded)");
      break;
    }
    if (cr.optimizer_failed()) {
      std::string detail;
      for (const PassResult* p : {&cr.toe, &cr.face, &cr.below_toe}) {
        if (p->global.failed() || p->local.failed())
          detail += " " + p->pass + " (" + p->global.global.status + ", " + p->local.local.status + ")";
      }
      stop(StopReason::optimizer_failure, which + "optimiser error in pass" + detail);
      break;
    }
    if (!cr.found) {
      stop(StopReason::search_gave_up,
           which + "the search gave up: no admissible mechanism found in the search box, widened " +
               std::to_string(cr.widenings) + " times (" + std::to_string(cr.evaluations) +
               " evaluations); one may exist outside it");
      break;
    }
    if (cr.extent == Extent::infinite_size) {
      UnboundedFailure u;
      u.index = k;
      u.critical_c_over_gammaH = cr.c_over_gammaH;
      u.cascade = cr.c_over_gammaH >= c_prev;
      u.c_over_gammaH = u.cascade ? c_prev : cr.c_over_gammaH;
      u.gammaH_over_c = 1.0 / u.c_over_gammaH;
      u.cohesion_Pa = u.c_over_gammaH * scene.unit_weight_N_per_m3 * h;
      res.unbounded_failure = u;
      stop(StopReason::infinite_mechanism,
           which + "a circle of unbounded depth: c/(gamma H) = " + text::significant(cr.c_over_gammaH) +
               " (gamma H/c = " + text::significant(1.0 / cr.c_over_gammaH) +
               "), approached as it deepens without bound, above every finite mechanism; the ground fails as a "
               "whole, no finite block: the sequence ends");
      break;
    }
    const Mechanism& m = cr.mechanism;
    if (!finite_mechanism(m) || !std::isfinite(cr.c_over_gammaH)) {
      stop(StopReason::numerical_trouble, which + "non-finite mechanism");
      break;
    }
    // The scene's minima end a sequence; they never hide its first failure.
    if (k > 1 && cr.c_over_gammaH < scene.min_c_over_gammaH) {
      stop(StopReason::cohesion_too_small, which + "critical c/(gamma H) = " + text::significant(cr.c_over_gammaH) +
                                               " is below min_c_over_gammaH = " +
                                               text::significant(scene.min_c_over_gammaH));
      break;
    }
    const double area_h2 = cr.block_area_over_H2;
    if (k > 1 && area_h2 < scene.min_block_area_over_H2) {
      stop(StopReason::block_too_small, which + "block area / H^2 = " + text::significant(area_h2) +
                                            " is below min_block_area_over_H2 = " +
                                            text::significant(scene.min_block_area_over_H2));
      break;
    }
    // A search grown past the front ground or top lengthened them: its mechanism lies on that
    // profile, which the record keeps.
    if (cr.lengthened_profile) {
      profile = *cr.lengthened_profile;
      res.profiles.back() = profile.scaled(h);
    }
    Profile next = profile;
    try {
      next = detail::after_failure(profile, m, cr.lengthened_profile.has_value(), scene.search);
    } catch (const std::exception& e) {
      stop(StopReason::numerical_trouble, which + "profile update failed: " + e.what());
      break;
    }
    FailureRecord rec;
    rec.index = k;
    rec.critical_c_over_gammaH = cr.c_over_gammaH;
    rec.cascade = cr.c_over_gammaH >= c_prev;
    rec.c_over_gammaH = rec.cascade ? c_prev : cr.c_over_gammaH;
    rec.gammaH_over_c = 1.0 / rec.c_over_gammaH;
    rec.cohesion_Pa = rec.c_over_gammaH * scene.unit_weight_N_per_m3 * h;
    rec.L_over_H = next.crest_m().x() - crest0_x;
    rec.block_area_over_H2 = area_h2;
    rec.at_search_bound = cr.at_search_bound;
    rec.mechanism = scaled(m, h);
    rec.search = cr.governing();
    rec.search.mechanism = scaled(rec.search.mechanism, h);
    rec.evaluations = cr.evaluations;
    rec.widenings = cr.widenings;
    rec.crack_depth_over_H = cr.crack_depth_over_H;
    rec.crack_depth_at_bound = cr.crack_depth_at_bound;
    res.failures.push_back(rec);
    profile = std::move(next);
    res.profiles.push_back(profile.scaled(h));
    c_prev = rec.c_over_gammaH;
  }
  if (res.stop == StopReason::completed) {
    res.stop_message = std::to_string(res.failures.size()) + (res.failures.size() == 1 ? " failure" : " failures") + " computed as requested";
  }
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace demla::la
