#pragma once
// The L window of a failure: the range of crest retreat L/H over the admissible mechanisms
// that need nearly the critical cohesion. With g(L) = the largest c / (gamma H) of a mechanism
// whose upper exit lies at retreat L (L/H measured from the ORIGINAL crest, as
// FailureRecord::L_over_H), the window is
//     [L_lo, L_hi] = { L : g(L) >= (1 - fraction) c_crit },   c_crit = the critical mechanism's.
// g is a bounded 2-parameter search over the lower exit (toe, face, or in front of the toe, as
// the critical search) and the turn angle, on the critical search's box (optimizer.hpp:
// a global pass polished locally); the ends are roots of g(L) - (1 - fraction) c_crit found by
// TOMS 748, bracketed by steps doubling outward from the critical L. Assumed: g exceeds the
// target on one interval around the critical L (g unimodal there). Checked, not assumed: a
// coarse scan of g over the whole upper-exit range of the search box reports any scan point
// outside [L_lo, L_hi] that reaches the target (second_region); a region narrower than the
// scan step can be missed. With a crack of given depth (search.crack given_depth) L is the
// crack's mouth (the new crest) and g is over the spirals through its tip
// (make_cracked_mechanism_through_tip); for a crack of free depth pass the failure's depth as
// given: the window at that depth.
#include <string>

#include "demla/la/critical.hpp"
#include "demla/la/mechanism.hpp"
#include "demla/la/profile.hpp"

namespace demla::la {

// How an end of the window was fixed.
enum class WindowEnd {
  root,        // g crosses the target there (TOMS 748 to window_tolerance_over_H)
  range_limit, // g is still above the target at the end of the upper-exit range searched: the
               //   current crest (lower end) or the search box's farthest upper exit (upper end)
};
std::string_view to_string(WindowEnd e);

struct LWindow {
  bool found = false;                 // the window was computed (else message says why)
  double fraction = 0.0;              // f
  double c_over_gammaH_critical = 0.0;  // c_crit: the critical mechanism's
  double c_over_gammaH_target = 0.0;    // (1 - f) c_crit
  double L_over_H_critical = 0.0;       // the critical mechanism's retreat
  double c_over_gammaH_at_critical_L = 0.0;  // g(L_crit): c_crit up to the searches' accuracy
  double L_over_H_lo = 0.0;
  double L_over_H_hi = 0.0;
  double c_over_gammaH_lo = 0.0;  // g at each end (the target, at a root)
  double c_over_gammaH_hi = 0.0;
  WindowEnd lo_end = WindowEnd::root;
  WindowEnd hi_end = WindowEnd::root;
  double L_over_H_range_lo = 0.0;  // the upper-exit range searched (the current crest to the
  double L_over_H_range_hi = 0.0;  //   box's farthest upper exit for a lower exit at the toe)
  int scan_points = 0;             // the coarse scan over that range
  bool second_region = false;      // a scan point outside [lo, hi] reaches the target
  double second_region_L_over_H = 0.0;  // the first such point
  double second_region_c_over_gammaH = 0.0;
  int profile_evaluations = 0;     // evaluations of g (root finding, brackets and scan)
  int evaluations = 0;             // mechanism evaluations over all of them
  std::string message;             // one line: what was found, or why nothing was
};

// Inputs beyond the critical result. fraction in (0, 1); scan_points in [8, 10000].
struct WindowOptions {
  double fraction = 0.01;
  int scan_points = 64;
  double window_tolerance_over_H = 1e-6;  // root tolerance on L/H, in (0, 0.01]
  void validate() const;                  // throws std::invalid_argument naming the field and range
};

// profile (metres) is the one `critical` lies on (CriticalResult::lengthened_profile when the
// search lengthened it); original_crest_x_m: the abscissa L is measured from (the intact
// slope's crest; the profile's own crest for a first failure). reference_height_m: H.
LWindow l_over_h_window(const Profile& profile, double tan_phi, double reference_height_m,
                        const SearchOptions& search, const Mechanism& critical, const WindowOptions& window,
                        double original_crest_x_m);
// The first failure's: L from the profile's own crest.
LWindow l_over_h_window(const Profile& profile, double tan_phi, double reference_height_m,
                        const SearchOptions& search, const Mechanism& critical, double fraction);

// g(L): the largest c / (gamma H) of an admissible mechanism whose upper exit (with a crack,
// crack) lies at original_crest_x_m + L_over_H * H (0 when none is found), and the mechanism
// (metres).
struct FixedExitBest {
  bool found = false;
  double c_over_gammaH = 0.0;
  Mechanism mechanism;
  int evaluations = 0;
};
FixedExitBest max_c_at_upper_exit(const Profile& profile, double tan_phi, double reference_height_m,
                                  const SearchOptions& search, double L_over_H, double original_crest_x_m);

}  // namespace demla::la
