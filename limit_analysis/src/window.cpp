// The L window of a failure: the largest c / (gamma H) at a fixed upper exit, g(L), by a
// bounded 2-parameter search (lower exit, turn angle) on the critical search's box, and the
// ends of { g >= (1 - f) c_crit } by TOMS 748, bracketed outward from the critical L.
#include "demla/la/window.hpp"

#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <string>

#include "demla/text/number.hpp"
#include "search_box.hpp"
#include "validate.hpp"

namespace demla::la {
namespace {

// g at one upper exit (units of H) and the mechanism that gives it.
struct Best {
  bool found = false;
  double c = 0.0;
  Mechanism mechanism;
  int evaluations = 0;
};

// The mechanism with its lower exit at box coordinate x0 (face, or in front of the toe) and
// turn angle at box coordinate xs, its upper exit (with a crack, the crack) at upper_x.
MechanismTrial trial(const Profile& p, double tan_phi, const detail::Box& b, bool below, double x0, double xs,
                     double upper_x) {
  double reach = 0.0;
  const ProfilePoint lower = detail::lower_exit_at(p, b, below, x0, reach);
  const double span = b.min_span * std::pow(b.max_span / b.min_span, xs);
  // With a crack, upper_x is the crack's (the new crest): the spiral through its tip.
  if (b.cracked && b.crack.depth_m > 0.0)
    return make_cracked_mechanism_through_tip(p, lower, upper_x, span, tan_phi, b.kh, b.crack);
  return make_mechanism(p, lower, upper_x, span, tan_phi, b.kh);
}

// Passes as the critical search's: the lower exit at the toe (the turn angle alone), on the face
// and, when the options search it, in front of the toe; each 2-parameter pass is polished
// locally from the better of its global best and the toe pass's best.
Best best_at(const Profile& p, double tan_phi, const SearchOptions& opt, const Optimizer& optimizer, double upper_x) {
  const detail::Box box = detail::box_for(p, tan_phi, opt, 1.0);
  Best best;
  auto objective = [&](bool below) {
    return [&, below](std::span<const double> x) {
      const MechanismTrial t = trial(p, tan_phi, box, below, x[0], x[1], upper_x);
      return t.admissible() ? t.mechanism.c_over_gamma_m : detail::penalty(p, t);
    };
  };
  auto keep = [&](bool below, const std::vector<double>& x) {
    if (x.size() != 2) return;
    const MechanismTrial t = trial(p, tan_phi, box, below, x[0], x[1], upper_x);
    if (t.admissible() && std::isfinite(t.mechanism.c_over_gamma_m) && (!best.found || t.mechanism.c_over_gamma_m > best.c)) {
      best.found = true;
      best.c = t.mechanism.c_over_gamma_m;
      best.mechanism = t.mechanism;
    }
  };
  // Toe: the turn angle alone.
  const auto face = objective(false);
  auto toe = [&](std::span<const double> y) {
    const std::array<double, 2> x{0.0, y[0]};
    return face(x);
  };
  const std::array<double, 1> lo1{0.0};
  const std::array<double, 1> hi1{1.0};
  const OptimizeResult toe_global = optimizer.global_pass(toe, lo1, hi1, opt.toe_global_evaluations);
  best.evaluations += toe_global.evaluations();
  const std::array<double, 2> toe_seed{0.0, toe_global.x.empty() ? 0.5 : toe_global.x[0]};
  const double toe_value = toe_global.x.empty() ? -4.0 : toe_global.value;
  const std::array<double, 2> lo2{0.0, 0.0};
  const std::array<double, 2> hi2{1.0, 1.0};
  const bool want_below =
      opt.below_toe == BelowToe::always || (opt.below_toe == BelowToe::straight_only && p.is_straight());
  for (const bool below : {false, true}) {
    if (below && !want_below) continue;
    const auto f = objective(below);
    const OptimizeResult g = optimizer.global_pass(f, lo2, hi2, opt.optimizer.global_max_evaluations);
    best.evaluations += g.evaluations();
    std::array<double, 2> start = toe_seed;
    double start_value = below ? f(toe_seed) : toe_value;  // below: just in front of the toe
    best.evaluations += below ? 1 : 0;
    if (g.x.size() == 2 && g.value > start_value) {
      start = {g.x[0], g.x[1]};
      start_value = g.value;
    }
    if (!(start_value > 0.0)) continue;
    const OptimizeResult l = optimizer.local_pass(f, lo2, hi2, start);
    best.evaluations += l.evaluations();
    keep(below, l.x.size() == 2 ? l.x : std::vector<double>(start.begin(), start.end()));
  }
  return best;
}

}  // namespace

std::string_view to_string(WindowEnd e) {
  switch (e) {
    case WindowEnd::root: return "root";
    case WindowEnd::range_limit: return "range_limit";
  }
  return "unknown";
}

void WindowOptions::validate() const {
  if (!(fraction > 0.0 && fraction < 1.0)) detail::throw_invalid("window.fraction", fraction, "in (0, 1)");
  if (scan_points < 8 || scan_points > 10000)
    detail::throw_invalid("window.scan_points", scan_points, "an integer in [8, 10000]");
  if (!(window_tolerance_over_H > 0.0 && window_tolerance_over_H <= 0.01))
    detail::throw_invalid("window.window_tolerance_over_H", window_tolerance_over_H, "in (0, 0.01]");
}

FixedExitBest max_c_at_upper_exit(const Profile& profile_m, double tan_phi, double reference_height_m,
                                  const SearchOptions& search, double L_over_H, double original_crest_x_m) {
  search.validate();
  const double h = reference_height_m;
  const Profile p = h == 1.0 ? profile_m : profile_m.scaled(1.0 / h);
  const auto optimizer = make_optimizer(search.optimizer);
  const Best b = best_at(p, tan_phi, search, *optimizer, original_crest_x_m / h + L_over_H);
  FixedExitBest out;
  out.found = b.found;
  out.c_over_gammaH = b.found ? b.c : 0.0;
  out.mechanism = b.found && h != 1.0 ? scaled(b.mechanism, h) : b.mechanism;
  out.evaluations = b.evaluations;
  return out;
}

LWindow l_over_h_window(const Profile& profile, double tan_phi, double reference_height_m,
                        const SearchOptions& search, const Mechanism& critical, double fraction) {
  WindowOptions w;
  w.fraction = fraction;
  return l_over_h_window(profile, tan_phi, reference_height_m, search, critical, w, profile.crest_m().x());
}

LWindow l_over_h_window(const Profile& profile_m, double tan_phi, double reference_height_m,
                        const SearchOptions& search, const Mechanism& critical, const WindowOptions& window,
                        double original_crest_x_m) {
  search.validate();
  window.validate();
  if (!(tan_phi >= 0.0) || !std::isfinite(tan_phi)) detail::throw_invalid("tan_phi", tan_phi, ">= 0 and finite");
  if (!(reference_height_m > 0.0) || !std::isfinite(reference_height_m))
    detail::throw_invalid("reference_height_m", reference_height_m, "> 0 and finite");
  const double h = reference_height_m;
  const Profile p = h == 1.0 ? profile_m : profile_m.scaled(1.0 / h);
  const double crest0 = original_crest_x_m / h;
  const auto optimizer = make_optimizer(search.optimizer);
  LWindow w;
  w.fraction = window.fraction;
  w.c_over_gammaH_critical = critical.c_over_gamma_m / h;
  w.c_over_gammaH_target = (1.0 - window.fraction) * w.c_over_gammaH_critical;
  w.L_over_H_critical = (critical.cracked() ? critical.crack_mouth_m.x() : critical.upper_exit.point_m.x()) / h - crest0;
  // The upper-exit range: just behind the current crest to the box's farthest upper exit of a
  // lower exit at the toe (the top's end, if nearer).
  const detail::Box box = detail::box_for(p, tan_phi, search, 1.0);
  const double depth = p.height_m() - p.toe_m().y();
  const double room_top = p.top_end_x_m() - p.crest_m().x();
  w.L_over_H_range_lo = p.crest_m().x() - crest0;
  w.L_over_H_range_hi = w.L_over_H_range_lo + std::min(box.max_exit_offset * depth, 0.999 * room_top);
  const double lo_limit = w.L_over_H_range_lo + 1e-9 * depth;  // strictly behind the crest
  if (!(w.c_over_gammaH_critical > 0.0) || !(w.L_over_H_critical > w.L_over_H_range_lo) ||
      !(w.L_over_H_critical < w.L_over_H_range_hi)) {
    w.message = "the critical mechanism's upper exit (L/H = " + text::significant(w.L_over_H_critical) +
                ") is not inside the upper-exit range searched, or its c/(gamma H) is not positive";
    return w;
  }
  std::map<double, double> g_of;  // every evaluation of g, by L/H
  auto g = [&](double L) {
    if (const auto it = g_of.find(L); it != g_of.end()) return it->second;
    const Best b = best_at(p, tan_phi, search, *optimizer, crest0 + L);
    w.evaluations += b.evaluations;
    ++w.profile_evaluations;
    const double v = b.found ? b.c : 0.0;
    g_of[L] = v;
    return v;
  };
  const double target = w.c_over_gammaH_target;
  w.c_over_gammaH_at_critical_L = g(w.L_over_H_critical);
  if (!(w.c_over_gammaH_at_critical_L >= target)) {
    w.message = "the search at the critical upper exit found c/(gamma H) = " +
                text::significant(w.c_over_gammaH_at_critical_L) + ", below the target " + text::significant(target);
    return w;
  }
  // One end: steps doubling from 0.01 H outward to a point below the target (or the range's
  // end), then TOMS 748 between the last point above and the first below.
  const auto end = [&](double dir, double limit, double& L_end, double& c_end, WindowEnd& how) {
    double a = w.L_over_H_critical;
    double step = 0.01 * depth;
    for (;;) {
      const double b = dir > 0 ? std::min(a + step, limit) : std::max(a - step, limit);
      const double gb = g(b);
      if (gb < target) {
        const auto hf = [&](double L) { return g(L) - target; };
        std::uintmax_t iterations = 100;
        const double tol = window.window_tolerance_over_H;
        const auto r = boost::math::tools::toms748_solve(
            hf, std::min(a, b), std::max(a, b), dir > 0 ? g(a) - target : gb - target,
            dir > 0 ? gb - target : g(a) - target, [tol](double x, double y) { return std::abs(y - x) <= tol; },
            iterations);
        // The end is the bracket's side that is still inside the window.
        L_end = dir > 0 ? r.first : r.second;
        if (g(L_end) < target) L_end = a;  // rounding in g: the last point bracketed above
        c_end = g(L_end);
        how = WindowEnd::root;
        return;
      }
      if (b == limit) {
        L_end = b;
        c_end = gb;
        how = WindowEnd::range_limit;
        return;
      }
      a = b;
      step *= 2.0;
    }
  };
  end(-1.0, lo_limit, w.L_over_H_lo, w.c_over_gammaH_lo, w.lo_end);
  end(+1.0, w.L_over_H_range_hi, w.L_over_H_hi, w.c_over_gammaH_hi, w.hi_end);
  // The coarse scan: is there another region reaching the target?
  w.scan_points = window.scan_points;
  const double slack = 2.0 * window.window_tolerance_over_H;
  for (int i = 0; i < window.scan_points; ++i) {
    const double L = w.L_over_H_range_lo + (w.L_over_H_range_hi - w.L_over_H_range_lo) * (i + 0.5) / window.scan_points;
    if (L >= w.L_over_H_lo - slack && L <= w.L_over_H_hi + slack) continue;
    const double v = g(L);
    if (v >= target && !w.second_region) {
      w.second_region = true;
      w.second_region_L_over_H = L;
      w.second_region_c_over_gammaH = v;
    }
  }
  w.found = true;
  const auto end_text = [](WindowEnd e) { return e == WindowEnd::root ? "" : " (end of the range searched)"; };
  w.message = "L/H in [" + text::significant(w.L_over_H_lo) + end_text(w.lo_end) + ", " +
              text::significant(w.L_over_H_hi) + end_text(w.hi_end) + "] within " +
              text::significant(100.0 * window.fraction) + " % of the critical c/(gamma H) = " +
              text::significant(w.c_over_gammaH_critical) + " (critical L/H = " +
              text::significant(w.L_over_H_critical) + ")" +
              (w.second_region ? "; a second region reaches it too, at L/H = " +
                                     text::significant(w.second_region_L_over_H)
                               : "; no other region in a scan of " + std::to_string(window.scan_points) + " points");
  return w;
}

}  // namespace demla::la
