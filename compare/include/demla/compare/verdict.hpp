#pragma once
// The DEM-against-LA verdict over packings (`demla compare --packings N`): per DEM failure k
// (numbered among the failures, slips and remnants left out: comparison.hpp pair_failures),
// quantity (c/(gamma H), L/H) and reference (the pure LA sequence's failure paired with it by
// mechanism; the LA on the DEM's own profile before the same event, which takes the measured
// height and the bulged face in; and, when the report has it, the LA with a tension cut-off at
// the DEM's own T / c, paired by mechanism), the signed relative error of each packing, their mean, and a
// 95 % interval of that mean that holds what is uncertain:
//  - packing scatter: Student t(0.975, n - 1) sd / sqrt(n) over the n packings that have
//    failure k (none for n = 1);
//  - calibration: the calibration's 95 % band on c per c_mu (report "calibration_band"
//    c_rel_ci) on the DEM value (c only), and its band on phi on the pure LA's critical c
//    ("c_over_gammaH_phi_ci") and retreat ("L_over_H_phi_ci"), systematic: they do not shrink
//    with n;
//  - onset bracket (c only): the DEM value is the bracket's standing end; the onset lies up
//    to its width (mean over the packings, relative) below: on the lower side only;
//  - crest resolution (L only): the crest is read to a strip of 2 r_max, half a strip either
//    side (r_max / H, relative to the reference).
// Each side's parts are added in quadrature (independent errors): error_ci = [mean - sqrt(sum
// lo^2), mean + sqrt(sum hi^2)]; the DEM value's interval is reference_mean (1 + error_ci).
// The VERDICT: "disagrees" when 0 lies outside error_ci (the reference outside the interval);
// else "unresolved" when the interval's half-width (hi - lo) / 2 is above the target (it
// cannot tell an error of the target from none); else "agrees" (then |mean| <= the target).
// Of two or more packings, a row that only one has is "unresolved" (its scatter is unknown;
// "note" says so). Beside the verdict, for L/H against the pure LA: the LA's own L window
// (the retreats of the mechanisms within 1 % of the critical c, la.failures[].L_over_H_window)
// as errors, "la_window_error" [lo, hi], and whether the mean error lies in it
// ("error_within_la_window"): an L error the LA itself cannot tell from none.
#include <vector>

#include <nlohmann/json.hpp>

namespace demla::compare {

struct VerdictOptions {
  double target_c_rel = 0.10;  // |error| allowed in c/(gamma H)
  double target_L_rel = 0.10;  // in L/H
};

// The verdicts over the reports of N packings of one cliff (build_report of each, paired):
// {"packings": N, "targets": {...}, "method": "...", "verdicts": [{failure, quantity,
// reference, packings, dem_mean, dem_sd, reference_mean, error, error_sd, error_ci [lo, hi],
// ci_lo, ci_hi, parts {packing, calibration, bracket, resolution: [lo, hi] half-widths},
// verdict, note, la_window_error, error_within_la_window}]}, ordered by failure, quantity, reference. A failure k is judged over the packings
// that have it (at least one); a reference missing in a packing (no LA failure paired, the
// profile search found none) leaves that packing out of that row. Keys: docs/formats/records.md.
nlohmann::json packing_verdicts(const std::vector<nlohmann::json>& reports, const VerdictOptions& options = {});

}  // namespace demla::compare
