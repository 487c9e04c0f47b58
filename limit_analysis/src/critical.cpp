// The critical mechanism of a profile: bounded global searches over the two exits and the
// spiral's turn angle, each polished locally (see critical.hpp for the search box).
#include "demla/la/critical.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "validate.hpp"

namespace demla::la {
namespace {

constexpr double infeasible_value = -1.0;  // below every admissible c / (gamma H) (> 0)
constexpr double bound_eps = 1e-6;          // "on the bound" in the unit box

PassResult run_pass(const std::string& name, const Profile& profile, double tan_phi, double height,
                    const SearchOptions& opt, const Optimizer& optimizer) {
  PassResult pr;
  pr.pass = name;
  pr.searched = true;
  const bool below = name == "below_toe";
  auto value3 = [&](std::span<const double> x) {
    const MechanismTrial t = mechanism_at(profile, tan_phi, opt, below, x);
    return t.admissible() ? t.mechanism.c_over_gamma_m / height : infeasible_value;
  };
  const std::array<double, 3> lo3{0.0, 0.0, 0.0};
  const std::array<double, 3> hi3{1.0, 1.0, 1.0};
  std::array<double, 3> start{0.0, 0.5, 0.5};
  if (name == "toe") {
    // Lower exit pinned at the toe: a 2-parameter global search.
    auto value2 = [&](std::span<const double> y) {
      const std::array<double, 3> x{0.0, y[0], y[1]};
      return value3(x);
    };
    const std::array<double, 2> lo2{0.0, 0.0};
    const std::array<double, 2> hi2{1.0, 1.0};
    pr.global = optimizer.global_pass(value2, lo2, hi2, opt.toe_global_evaluations);
    if (pr.global.x.size() == 2) start = {0.0, pr.global.x[0], pr.global.x[1]};
  } else {
    pr.global = optimizer.global_pass(value3, lo3, hi3, opt.optimizer.global_max_evaluations);
    if (pr.global.x.size() == 3) start = {pr.global.x[0], pr.global.x[1], pr.global.x[2]};
  }
  if (!(pr.global.value > 0.0)) return pr;  // nothing admissible to polish
  pr.local = optimizer.local_pass(value3, lo3, hi3, start);
  if (pr.local.x.size() != 3 || !(pr.local.value > 0.0)) return pr;
  // Re-evaluate the best point: the reported mechanism is exactly the one that scored.
  const MechanismTrial t = mechanism_at(profile, tan_phi, opt, below, pr.local.x);
  if (!t.admissible() || !std::isfinite(t.mechanism.c_over_gamma_m)) return pr;
  pr.found = true;
  pr.mechanism = t.mechanism;
  pr.c_over_gammaH = t.mechanism.c_over_gamma_m / height;
  const auto& x = pr.local.x;
  pr.at_search_bound = x[1] > 1.0 - bound_eps || x[1] < bound_eps || x[2] > 1.0 - bound_eps ||
                       x[2] < bound_eps || (below && x[0] > 1.0 - bound_eps) ||
                       (!below && x[0] > 1.0 - bound_eps);
  return pr;
}

}  // namespace

void SearchOptions::validate() const {
  optimizer.validate();
  if (toe_global_evaluations < 1 || toe_global_evaluations > 10000000)
    detail::throw_invalid("search.toe_global_evaluations", toe_global_evaluations, "in [1, 1e7]");
  if (!(min_face_fraction > 0.0 && min_face_fraction < 1.0))
    detail::throw_invalid("search.min_face_fraction", min_face_fraction, "in (0, 1)");
  if (!(min_exit_offset_over_depth > 0.0 && min_exit_offset_over_depth < max_exit_offset_over_depth))
    detail::throw_invalid("search.min_exit_offset_over_depth", min_exit_offset_over_depth,
                          "in (0, max_exit_offset_over_depth)");
  if (!(max_exit_offset_over_depth > 0.0 && max_exit_offset_over_depth <= 10.0))
    detail::throw_invalid("search.max_exit_offset_over_depth", max_exit_offset_over_depth, "in (0, 10]");
  if (!(min_front_offset_over_H > 0.0 && min_front_offset_over_H < max_front_offset_over_H))
    detail::throw_invalid("search.min_front_offset_over_H", min_front_offset_over_H,
                          "in (0, max_front_offset_over_H)");
  if (!(max_front_offset_over_H > 0.0 && max_front_offset_over_H <= 10.0))
    detail::throw_invalid("search.max_front_offset_over_H", max_front_offset_over_H, "in (0, 10]");
  if (!(min_span_rad > 0.0 && min_span_rad < std::numbers::pi))
    detail::throw_invalid("search.min_span_rad", min_span_rad, "in (0, pi)");
  if (!(max_span_rad > min_span_rad && max_span_rad < std::numbers::pi))
    detail::throw_invalid("search.max_span_rad", max_span_rad, "in (min_span_rad, pi)");
}

MechanismTrial mechanism_at(const Profile& profile, double tan_phi, const SearchOptions& opt, bool below_toe,
                            std::span<const double> x) {
  const double height = profile.height_m();
  ProfilePoint lower;
  if (below_toe) {
    const double room = profile.toe_m().x() - profile.front_start_x_m();
    const double far = std::min(opt.max_front_offset_over_H * height, 0.999 * room);
    const double near = opt.min_front_offset_over_H * height;
    lower = profile.front_point(near * std::pow(far / near, x[0]));
  } else {
    const double len = profile.face_length_m();
    lower = profile.face_point(len - len * std::pow(opt.min_face_fraction, x[0]));
  }
  // The upper exit's range scales with the depth of the lower exit below the top, so small
  // mechanisms high on the face are searched as finely as the large ones.
  const double depth = height - lower.point_m.y();
  const double ratio = opt.min_exit_offset_over_depth *
                       std::pow(opt.max_exit_offset_over_depth / opt.min_exit_offset_over_depth, x[1]);
  const double room_top = profile.top_end_x_m() - profile.crest_m().x();
  const double upper_x = profile.crest_m().x() + std::min(ratio * depth, 0.999 * room_top);
  const double span = opt.min_span_rad * std::pow(opt.max_span_rad / opt.min_span_rad, x[2]);
  return make_mechanism(profile, lower, upper_x, span, tan_phi);
}

CriticalResult find_critical_mechanism(const Profile& profile, double tan_phi, double reference_height_m,
                                       const SearchOptions& options) {
  options.validate();
  if (!(tan_phi >= 0.0) || !std::isfinite(tan_phi)) detail::throw_invalid("tan_phi", tan_phi, ">= 0 and finite");
  if (!(reference_height_m > 0.0) || !std::isfinite(reference_height_m))
    detail::throw_invalid("reference_height_m", reference_height_m, "> 0 and finite");
  const auto optimizer = make_optimizer(options.optimizer);
  CriticalResult res;
  res.toe = run_pass("toe", profile, tan_phi, reference_height_m, options, *optimizer);
  res.face.pass = "face";
  if (!profile.is_straight()) res.face = run_pass("face", profile, tan_phi, reference_height_m, options, *optimizer);
  res.below_toe.pass = "below_toe";
  const bool want_below = options.below_toe == BelowToe::always ||
                          (options.below_toe == BelowToe::straight_only && profile.is_straight());
  if (want_below) res.below_toe = run_pass("below_toe", profile, tan_phi, reference_height_m, options, *optimizer);
  res.evaluations = res.toe.evaluations() + res.face.evaluations() + res.below_toe.evaluations();
  const PassResult* best = nullptr;
  for (const PassResult* p : {&res.toe, &res.face, &res.below_toe}) {
    if (p->found && (best == nullptr || p->c_over_gammaH > best->c_over_gammaH)) best = p;
  }
  if (best != nullptr) {
    res.found = true;
    res.mechanism = best->mechanism;
    res.c_over_gammaH = best->c_over_gammaH;
    res.pass = best->pass;
    res.at_search_bound = best->at_search_bound;
  }
  return res;
}

}  // namespace demla::la
