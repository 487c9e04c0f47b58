// The critical mechanism of a profile: bounded global searches over the two exits and the
// spiral's turn angle, each polished locally (the search box: docs/design.md, "The
// critical-mechanism search as built").
#include "demla/la/critical.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

#include <boost/math/tools/minima.hpp>

#include "search_box.hpp"
#include "validate.hpp"

namespace demla::la {
namespace {

constexpr double bound_eps = 1e-6;  // "on the bound" in the unit box

}  // namespace

namespace detail {

// The objective's value for an inadmissible mechanism: below every admissible value (> 0)
// and graded by how far the mechanism is from admissible, so that a global search over a box
// that is mostly inadmissible has a slope to follow: -1 - (how far a profile vertex between
// the exits lies outside the spiral, in log radius) for a crossing, lower for the other
// verdicts, lowest for broken geometry.
double penalty(const Profile& profile, const MechanismTrial& t) {
  switch (t.status) {
    case Admissibility::admissible: return 0.0;
    case Admissibility::crosses_profile: {
      const Mechanism& m = t.mechanism;
      const auto& pieces = profile.pieces();
      double excess = 0.0;
      for (std::size_t i = m.lower_exit.piece + 1; i <= profile.top_piece(); ++i) {
        const Vec2 v = pieces[i].start_m - m.spiral.centre_m;
        double theta = -std::atan2(v.y(), v.x());
        while (theta < m.theta0_rad) theta += 2.0 * std::numbers::pi;
        if (theta > m.thetah_rad) continue;
        excess = std::max(excess, std::log(v.norm() / m.spiral.radius_m(theta)));
      }
      return -1.0 - std::min(excess, 1.0);
    }
    case Admissibility::non_positive_work:
    case Admissibility::non_positive_area: return -2.5;
    case Admissibility::not_from_soil_at_exit:
    case Admissibility::not_into_soil_at_top: return -3.0;
    case Admissibility::below_toe_level: return -3.5;
    case Admissibility::crack_too_deep: return -2.0;
    case Admissibility::crack_closes:
    case Admissibility::crack_not_behind_crest: return -3.0;
    case Admissibility::bad_geometry: return -4.0;
  }
  return -4.0;
}

double unit_log(double v, double lo, double hi) { return std::clamp(std::log(v / lo) / std::log(hi / lo), 0.0, 1.0); }

// The face's arc length from the toe past which every face point is at the toe level or
// higher (pieces sampled, the last crossing refined by bisection).
double face_start_above_toe_level(const Profile& p) {
  const double tol = 1e-12 * p.height_m();
  const auto& pieces = p.pieces();
  double before = 0.0;
  double start = 0.0;
  for (std::size_t i = p.toe_piece(); i < p.top_piece(); ++i) {
    const Piece& piece = pieces[i];
    constexpr int n = 64;
    int last_low = -1;
    for (int k = 0; k <= n; ++k) {
      const double t = piece.start_param() + (piece.end_param() - piece.start_param()) * k / n;
      if (piece.point_m(t).y() < -tol) last_low = k;
    }
    if (last_low >= 0) {
      double lo = piece.start_param() + (piece.end_param() - piece.start_param()) * last_low / n;
      double hi = piece.start_param() + (piece.end_param() - piece.start_param()) * std::min(last_low + 1, n) / n;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (piece.point_m(mid).y() < -tol ? lo : hi) = mid;
      }
      // Arc length from the piece's start to hi.
      Piece head = piece;
      if (piece.kind == Piece::Kind::segment) head.end_m = piece.point_m(hi);
      else head.theta_end_rad = hi;
      start = before + head.length_m();
    }
    before += piece.length_m();
  }
  return start;
}

ProfilePoint lower_exit_at(const Profile& profile, const Box& b, bool below_toe, double x0, double& reach) {
  const double height = profile.height_m();
  reach = 0.0;
  if (below_toe) {
    const double room = profile.toe_m().x() - profile.front_start_x_m();
    const double far = std::min(b.max_front * height, 0.999 * room);
    const double near = std::min(b.min_front * height, 0.5 * far);
    const double dist = near * std::pow(far / near, x0);
    reach = dist;
    return profile.front_point(dist);
  }
  const double len = profile.face_length_m() - b.face_start_m;
  return profile.face_point(profile.face_length_m() - len * std::pow(b.min_face_fraction, x0));
}

MechanismTrial trial_at(const Profile& profile, double tan_phi, const Box& b, bool below_toe,
                        std::span<const double> x) {
  const double height = profile.height_m();
  double reach = 0.0;  // horizontal distance from the lower exit to the crest
  const ProfilePoint lower = lower_exit_at(profile, b, below_toe, x[0], reach);
  // The upper exit's range scales with the depth of the lower exit below the top (and, in
  // front of the toe, its distance from it), so small mechanisms high on the face are searched
  // as finely as the large ones and deep ones reach far enough behind the crest.
  const double depth = height - lower.point_m.y() + reach;
  const double ratio = b.min_exit_offset * std::pow(b.max_exit_offset / b.min_exit_offset, x[1]);
  const double room_top = profile.top_end_x_m() - profile.crest_m().x();
  const double upper_x = profile.crest_m().x() + std::min(ratio * depth, 0.999 * room_top);
  const double span = b.min_span * std::pow(b.max_span / b.min_span, x[2]);
  if (b.cracked) return make_cracked_mechanism(profile, lower, upper_x, span, tan_phi, b.kh, b.crack);
  if (b.dissipation == nullptr) return make_mechanism(profile, lower, upper_x, span, tan_phi, b.kh);
  // In a cohesion field: c_ref / gamma = work moment / integral of (c / c_ref) r^2 dtheta.
  MechanismTrial t = make_mechanism(profile, lower, upper_x, span, tan_phi, b.kh);
  if (t.admissible()) t.mechanism.c_over_gamma_m = t.mechanism.work_moment_m3 / (*b.dissipation)(t.mechanism);
  return t;
}

}  // namespace detail

namespace {

using detail::Box;
using detail::box_for;
using detail::penalty;
using detail::trial_at;
using detail::unit_log;

// Box coordinates (x1, x2) of an upper exit and a span, for a lower exit of the given depth.
std::array<double, 2> upper_and_span_coords(const Profile& profile, const Box& b, double depth, double upper_x,
                                            double span) {
  const double ratio = std::max((upper_x - profile.crest_m().x()) / depth, b.min_exit_offset);
  return {unit_log(ratio, b.min_exit_offset, b.max_exit_offset), unit_log(std::max(span, b.min_span), b.min_span, b.max_span)};
}

// The best point of a pass on an outer size bound of its box: the farthest upper exit behind
// the crest, or (below the toe) the farthest lower exit in front of it. A bigger box may hold a
// more critical mechanism.
bool at_size_bound(const PassResult& pr) {
  const auto& x = pr.local.x;
  return x.size() == 3 && (x[1] > 1.0 - bound_eps || (pr.pass == "below_toe" && x[0] > 1.0 - bound_eps));
}

// On any other bound: the smallest upper-exit offset, the smallest or largest turn, the lower
// exit closest to the crest.
bool at_other_bound(const PassResult& pr) {
  const auto& x = pr.local.x;
  return x.size() == 3 && (x[1] < bound_eps || x[2] > 1.0 - bound_eps || x[2] < bound_eps ||
                           (pr.pass != "below_toe" && x[0] > 1.0 - bound_eps));
}

PassResult run_pass(const std::string& name, const Profile& profile, double tan_phi, const Box& box,
                    const SearchOptions& opt, const Optimizer& optimizer, const std::vector<std::array<double, 3>>& seeds) {
  PassResult pr;
  pr.pass = name;
  pr.searched = true;
  const bool below = name == "below_toe";
  auto value3 = [&](std::span<const double> x) {
    const MechanismTrial t = trial_at(profile, tan_phi, box, below, x);
    return t.admissible() ? t.mechanism.c_over_gamma_m : penalty(profile, t);  // units of H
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
  // Seeds (Culmann's wedge, the toe optimum moved in front of the toe) that score better than
  // the global best start the local polish instead.
  double start_value = pr.global.value;
  for (const auto& seed : seeds) {
    const double v = value3(seed);
    ++pr.global.global.evaluations;
    if (v > start_value) {
      start_value = v;
      start = seed;
    }
  }
  if (!(start_value > 0.0)) return pr;  // nothing admissible to polish
  pr.local = optimizer.local_pass(value3, lo3, hi3, start);
  if (pr.local.x.size() != 3 || !(pr.local.value > 0.0)) return pr;
  // Re-evaluate the best point: the reported mechanism is exactly the one that scored.
  const MechanismTrial t = trial_at(profile, tan_phi, box, below, pr.local.x);
  if (!t.admissible() || !std::isfinite(t.mechanism.c_over_gamma_m)) return pr;
  pr.found = true;
  pr.mechanism = t.mechanism;
  pr.c_over_gammaH = t.mechanism.c_over_gamma_m;
  pr.at_search_bound = at_size_bound(pr) || at_other_bound(pr);
  pr.box_growth = box.grow;
  return pr;
}

}  // namespace

namespace detail {

Box box_for(const Profile& profile, double tan_phi, const SearchOptions& o, double shrink, double grow) {
  // Near phi = beta the critical sliver along a straight face is thin as cot(phi) - cot(beta):
  // its upper-exit offset and span scale with it, so the box's lower bounds do too.
  // Under a horizontal load kh the face fails like one atan(kh) steeper (the resultant body
  // force is turned by that much).
  double thin = 1.0;
  if (profile.is_straight() && tan_phi > 0.0) {
    const Vec2 face = profile.crest_m() - profile.toe_m();
    const double cot_face = o.kh == 0.0 ? face.x() / face.y()
                                        : 1.0 / std::tan(std::atan2(face.y(), face.x()) + std::atan(o.kh));
    thin = std::clamp(1.0 / tan_phi - cot_face, 1e-9, 1.0);
  }
  Box b{};
  b.min_face_fraction = o.min_face_fraction / (shrink * shrink);
  b.min_exit_offset = o.min_exit_offset_over_depth * thin / shrink;
  b.max_exit_offset = o.max_exit_offset_over_depth * grow;
  b.min_front = o.min_front_offset_over_H / shrink;
  b.max_front = o.max_front_offset_over_H * grow;
  b.min_span = o.min_span_rad * thin / shrink;
  b.max_span = o.max_span_rad;
  b.face_start_m = face_start_above_toe_level(profile);
  b.kh = o.kh;
  b.grow = grow;
  if (o.crack.mode == CrackMode::given_depth) {
    // Depths in units of the profile's height (H in the searches, which run on the unit profile).
    b.cracked = true;
    b.crack.depth_m = o.crack.depth_over_H * profile.height_m();
    b.crack.tension_over_c = o.crack.tension_over_c;
    b.crack.tension_over_gamma_m = o.crack.tension_over_gammaH * profile.height_m();
  }
  return b;
}

}  // namespace detail

namespace {

// One attempt over all passes, in units of the profile's height.
void search(const Profile& profile, double tan_phi, const SearchOptions& options, const Optimizer& optimizer,
            double shrink, double grow, const DissipationField* dissipation, CriticalResult& res) {
  Box box = box_for(profile, tan_phi, options, shrink, grow);
  box.dissipation = dissipation;
  std::vector<std::array<double, 3>> toe_seeds;
  if (profile.is_straight() && tan_phi > 0.0) {
    // Culmann's plane wedge through the toe (face angle beta, plane at (beta + phi) / 2; under
    // a horizontal load kh, at (beta + phi - atan(kh)) / 2), as the thinnest spiral of the box
    // through its exits.
    const Vec2 face = profile.crest_m() - profile.toe_m();
    const double beta = std::atan2(face.y(), face.x());
    const double plane = options.kh == 0.0 ? 0.5 * (beta + std::atan(tan_phi))
                                           : 0.5 * (beta + std::atan(tan_phi) - std::atan(options.kh));
    const double h = profile.height_m();
    const double upper_x = profile.toe_m().x() + h / std::tan(plane);
    const auto c = upper_and_span_coords(profile, box, h, upper_x, box.min_span);
    toe_seeds.push_back({0.0, c[0], c[1]});
  }
  res.toe = run_pass("toe", profile, tan_phi, box, options, optimizer, toe_seeds);
  res.face.pass = "face";
  if (!profile.is_straight()) res.face = run_pass("face", profile, tan_phi, box, options, optimizer, {});
  res.below_toe.pass = "below_toe";
  const bool want_below = options.below_toe == BelowToe::always ||
                          (options.below_toe == BelowToe::straight_only && profile.is_straight());
  if (want_below) {
    // Seeds: the best toe and face mechanisms with their lower exit moved in front of the toe
    // (just in front, and half-way and all the way across the box in log distance: deep
    // circles at phi = 0 improve all the way to the bound).
    std::vector<std::array<double, 3>> seeds;
    for (const PassResult* p : {&res.toe, &res.face}) {
      if (!p->found) continue;
      for (const double x0 : {0.0, 0.5, 1.0}) {
        const double d = box.min_front * std::pow(box.max_front / box.min_front, x0) * profile.height_m();
        const auto c = upper_and_span_coords(profile, box, profile.height_m() + d, p->mechanism.upper_exit.point_m.x(),
                                             p->mechanism.thetah_rad - p->mechanism.theta0_rad);
        seeds.push_back({x0, c[0], c[1]});
      }
    }
    res.below_toe = run_pass("below_toe", profile, tan_phi, box, options, optimizer, seeds);
  }
  res.evaluations += res.toe.evaluations() + res.face.evaluations() + res.below_toe.evaluations();
}

// The profile with its front ground and top lengthened (in metres) to hold a box grown by
// `grow`: the farthest front exit and the farthest upper exit behind the crest; unchanged when
// they fit.
Profile lengthened(const Profile& p, const SearchOptions& o, double grow, double h) {
  const double height = p.height_m() / h;
  const double front = (o.max_front_offset_over_H * grow * height + height) * h;
  const double top = (o.max_exit_offset_over_depth * grow * height * (1.0 + o.max_front_offset_over_H * grow) + height) * h;
  std::vector<Piece> pieces = p.pieces();
  bool changed = false;
  if (p.toe_m().x() - p.front_start_x_m() < front) {
    pieces.front().start_m = Vec2(p.toe_m().x() - 2.0 * front, 0.0);
    changed = true;
  }
  if (p.top_end_x_m() - p.crest_m().x() < top) {
    pieces.back().end_m = Vec2(p.crest_m().x() + 2.0 * top, pieces.back().start_m.y());
    changed = true;
  }
  return changed ? Profile(std::move(pieces), p.toe_piece()) : p;
}

// The parameters of a mechanism's exits on a lengthened copy of its profile (only the first
// and the last piece, both segments, differ).
void reexpress_on(Mechanism& m, const Profile& p) {
  const auto t_on = [](const Piece& s, const Vec2& q) { return (q.x() - s.start_m.x()) / (s.end_m.x() - s.start_m.x()); };
  if (m.lower_exit.piece == 0) m.lower_exit.param = t_on(p.pieces().front(), m.lower_exit.point_m);
  m.upper_exit.param = t_on(p.pieces().back(), m.upper_exit.point_m);
}

}  // namespace

std::string_view to_string(Extent e) {
  switch (e) {
    case Extent::finite: return "finite";
    case Extent::infinite_size: return "infinite_size";
    case Extent::unbounded: return "unbounded";
  }
  return "unknown";
}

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
  if (max_widenings < 0 || max_widenings > 10) detail::throw_invalid("search.max_widenings", max_widenings, "in [0, 10]");
  if (!(kh >= 0.0 && kh < 1.0)) detail::throw_invalid("search.kh", kh, "in [0, 1)");
  if (max_box_growths < 0 || max_box_growths > 8)
    detail::throw_invalid("search.max_box_growths", max_box_growths, "in [0, 8]");
  if (!(max_span_rad > min_span_rad && max_span_rad < std::numbers::pi))
    detail::throw_invalid("search.max_span_rad", max_span_rad, "in (min_span_rad, pi)");
  if (!(crack.depth_over_H >= 0.0 && crack.depth_over_H < 1.0))
    detail::throw_invalid("search.crack.depth_over_H", crack.depth_over_H, "in [0, 1)");
  if (!(crack.tension_over_c >= 0.0) || !std::isfinite(crack.tension_over_c))
    detail::throw_invalid("search.crack.tension_over_c", crack.tension_over_c, ">= 0 and finite");
  if (!(crack.tension_over_gammaH >= 0.0) || !std::isfinite(crack.tension_over_gammaH))
    detail::throw_invalid("search.crack.tension_over_gammaH", crack.tension_over_gammaH, ">= 0 and finite");
  if (crack.depth_scan_points < 2 || crack.depth_scan_points > 1000)
    detail::throw_invalid("search.crack.depth_scan_points", crack.depth_scan_points, "in [2, 1000]");
}

std::string_view to_string(CrackMode m) {
  switch (m) {
    case CrackMode::none: return "none";
    case CrackMode::given_depth: return "given_depth";
    case CrackMode::free_depth: return "free_depth";
  }
  return "unknown";
}

MechanismTrial mechanism_at(const Profile& profile, double tan_phi, const SearchOptions& opt, bool below_toe,
                            std::span<const double> x) {
  return trial_at(profile, tan_phi, box_for(profile, tan_phi, opt, 1.0), below_toe, x);
}

namespace {

// The crack of the most critical depth: the searches at given depths i / n H (i = 0 .. n - 1),
// then Brent's method on c/(gamma H) between the best one's neighbours (to 1e-6 H in depth);
// a depth whose search finds nothing scores 0. The result is the search at the best depth, with
// the evaluations of all.
CriticalResult critical_over_crack_depths(const Profile& profile_m, double tan_phi, double h,
                                          const SearchOptions& options) {
  SearchOptions at = options;
  at.crack.mode = CrackMode::given_depth;
  int searches = 0, evaluations = 0;
  std::optional<CriticalResult> best;
  double best_depth = 0.0;
  const auto search_at = [&](double depth) {
    at.crack.depth_over_H = depth;
    CriticalResult r = find_critical_mechanism(profile_m, tan_phi, h, at);
    ++searches;
    evaluations += r.evaluations;
    const double v = r.found ? r.c_over_gammaH : 0.0;
    if (r.found && (!best || v > best->c_over_gammaH)) {
      best = std::move(r);
      best_depth = depth;
    }
    return v;
  };
  const int n = options.crack.depth_scan_points;
  int best_i = 0;
  double best_v = -1.0;
  for (int i = 0; i < n; ++i) {
    const double v = search_at(double(i) / n);
    if (v > best_v) {
      best_v = v;
      best_i = i;
    }
  }
  const double max_depth = 1.0 - 1e-6;
  const double lo = std::max(0.0, double(best_i - 1) / n);
  const double hi = std::min(max_depth, double(best_i + 1) / n);
  std::uintmax_t iterations = 60;
  (void)boost::math::tools::brent_find_minima([&](double d) { return -search_at(d); }, lo, hi, 20, iterations);
  if (!best) {
    at.crack.depth_over_H = 0.0;
    CriticalResult r = find_critical_mechanism(profile_m, tan_phi, h, at);
    r.evaluations = evaluations;
    r.crack_depth_searches = searches;
    return r;
  }
  CriticalResult r = std::move(*best);
  r.evaluations = evaluations;
  r.crack_depth_searches = searches;
  r.crack_depth_over_H = best_depth;
  r.crack_depth_at_bound = best_depth >= max_depth - 1e-3;
  return r;
}

}  // namespace

namespace {

// The search of find_critical_mechanism, with the closed-form dissipation (dissipation null) or a
// cohesion field's.
CriticalResult critical_search(const Profile& profile_m, double tan_phi, double reference_height_m,
                               const SearchOptions& options, const DissipationField* dissipation) {
  options.validate();
  if (!(tan_phi >= 0.0) || !std::isfinite(tan_phi)) detail::throw_invalid("tan_phi", tan_phi, ">= 0 and finite");
  if (!(reference_height_m > 0.0) || !std::isfinite(reference_height_m))
    detail::throw_invalid("reference_height_m", reference_height_m, "> 0 and finite");
  CriticalResult res;
  // A horizontal body force beyond tan(phi) fails the level ground itself: a mechanism of size R
  // does work ~ (kh - tan phi) gamma R^3 against a dissipation ~ c R^2, so no cohesion holds.
  if (options.kh > tan_phi) {
    res.extent = Extent::unbounded;
    return res;
  }
  if (options.crack.mode == CrackMode::free_depth) return critical_over_crack_depths(profile_m, tan_phi, reference_height_m, options);
  // Work in units of the reference height (moments grow as H^3: metres overflow at H ~ 1e100).
  const double h = reference_height_m;
  const auto optimizer = make_optimizer(options.optimizer);
  // A search that finds nothing is repeated over a wider box (smaller mechanisms), up to
  // max_widenings times; if still nothing, the result says the search gave up. Within an
  // attempt, while a pass's best reaches an outer size bound, the passes are repeated over a
  // box grown tenfold there (on a profile lengthened to hold it), up to max_box_growths times;
  // each pass keeps its best over the boxes.
  std::optional<Profile> longest;  // in metres, when lengthened
  double final_grow = 1.0;
  for (int attempt = 0; attempt <= options.max_widenings; ++attempt) {
    res.widenings = attempt;
    CriticalResult best_of;  // per pass, its best over the growths
    double grow = 1.0;
    for (int g = 0; g <= options.max_box_growths; ++g, grow *= 10.0) {
      std::optional<Profile> long_m;
      if (g > 0) long_m = lengthened(profile_m, options, grow, h);
      const Profile& base_m = long_m ? *long_m : profile_m;
      const Profile profile = h == 1.0 ? base_m : base_m.scaled(1.0 / h);
      CriticalResult level;
      search(profile, tan_phi, options, *optimizer, std::pow(10.0, attempt), grow, dissipation, level);
      res.evaluations += level.evaluations;
      if (long_m) longest = long_m;
      final_grow = grow;
      bool reached = false;
      for (auto [keep, now] : {std::pair{&best_of.toe, &level.toe}, std::pair{&best_of.face, &level.face},
                               std::pair{&best_of.below_toe, &level.below_toe}}) {
        if (now->found && at_size_bound(*now)) reached = true;
        if (!keep->searched || (now->found && (!keep->found || now->c_over_gammaH > keep->c_over_gammaH)) ||
            (!keep->found && (now->global.failed() || now->local.failed())))
          *keep = *now;
      }
      if (level.optimizer_failed() || !reached) break;
    }
    res.toe = best_of.toe;
    res.face = best_of.face;
    res.below_toe = best_of.below_toe;
    if (res.toe.found || res.face.found || res.below_toe.found || res.optimizer_failed()) break;
  }
  // Every mechanism on the longest profile searched (only its first and last pieces differ);
  // an outer size bound counts only for the largest box: smaller boxes' bounds lie inside it.
  for (PassResult* p : {&res.toe, &res.face, &res.below_toe}) {
    if (!p->found) continue;
    if (longest) reexpress_on(p->mechanism, h == 1.0 ? *longest : longest->scaled(1.0 / h));
    p->at_search_bound = at_other_bound(*p) || (at_size_bound(*p) && p->box_growth == final_grow);
  }
  res.lengthened_profile = longest;
  res.box_growth = final_grow;
  const PassResult* best = nullptr;
  for (const PassResult* p : {&res.toe, &res.face, &res.below_toe}) {
    if (p->found && (best == nullptr || p->c_over_gammaH > best->c_over_gammaH)) best = p;
  }
  if (best != nullptr) {
    res.found = true;
    res.mechanism = best->mechanism;
    res.c_over_gammaH = best->c_over_gammaH;
    res.block_area_over_H2 = best->mechanism.area_m2;
    res.pass = best->pass;
    res.at_search_bound = best->at_search_bound;
    // Without friction or seismic load, circles deepening without bound under any profile tend
    // to a finite value (deep_circle_c_over_gammaH): when no finite mechanism found needs as
    // much, that limit is the supremum, approached but never reached. A friction so small that
    // a spiral grows by less than rounding over half a turn makes circles too.
    if (dissipation == nullptr && tan_phi * std::numbers::pi < std::numeric_limits<double>::epsilon() &&
        options.kh == 0.0) {
      const double deep = deep_circle_c_over_gammaH(profile_m.height_m() / h);
      if (deep > res.c_over_gammaH) {
        res.extent = Extent::infinite_size;
        res.c_over_gammaH = deep;
        res.at_search_bound = false;
      }
    }
  }
  // Back to metres (the mechanisms; c / (gamma H) and the area / H^2 are dimensionless).
  for (PassResult* p : {&res.toe, &res.face, &res.below_toe}) {
    if (!p->found) continue;
    if (h != 1.0) p->mechanism = scaled(p->mechanism, h);
  }
  if (h != 1.0 && res.found) res.mechanism = scaled(res.mechanism, h);
  res.crack_depth_over_H = res.found ? res.mechanism.crack_depth_m / h : 0.0;
  return res;
}

}  // namespace

CriticalResult find_critical_mechanism(const Profile& profile_m, double tan_phi, double reference_height_m,
                                       const SearchOptions& options) {
  return critical_search(profile_m, tan_phi, reference_height_m, options, nullptr);
}

CriticalResult find_critical_mechanism(const Profile& profile_m, double tan_phi, double reference_height_m,
                                       const SearchOptions& options, const DissipationField& dissipation) {
  if (options.crack.mode != CrackMode::none)
    throw std::invalid_argument("search.crack.mode = " + std::string(to_string(options.crack.mode)) +
                                ": must be none with a cohesion field (cracked mechanisms are not supported in a field)");
  if (!dissipation) throw std::invalid_argument("dissipation: must be a callable field");
  return critical_search(profile_m, tan_phi, reference_height_m, options, &dissipation);
}

double deep_circle_c_over_gammaH(double height_over_H) {
  // A circle of radius R whose chord on the front ground subtends 2a, centred above the
  // profile's middle: the soil above the front ground level (height h) adds gamma h R^2 sin^2 a
  // / 2 to the work as R -> infinity (the segment below it is symmetric: no work), against a
  // dissipation 2 a R^2 c. The best a solves tan a = 2 a.
  double a = 1.1;
  for (int k = 0; k < 60; ++k) {
    const double c = std::cos(a);
    a -= (std::tan(a) - 2.0 * a) / (1.0 / (c * c) - 2.0);
  }
  const double s = std::sin(a);
  return height_over_H * s * s / (4.0 * a);
}

}  // namespace demla::la
