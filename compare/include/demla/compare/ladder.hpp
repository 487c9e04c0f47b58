#pragma once
// Error against run time (`demla compare --ladder`): the comparison over a ladder of runs, by
// resolution (lambda from coarse to fine) and by the settings that trade time for accuracy
// (the onset bracket's tolerance, the settling after each cohesion step, the time-step
// safety factor), each rung an independent DEM run cached by its inputs (run_key), so a
// finished rung is never run again and an interrupted ladder resumes. Each rung's error is
// its DEM against the pure limit-analysis sequence; the Pareto front (no other rung both
// faster and more accurate) is marked.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/comparison.hpp"

namespace demla::compare {

struct Rung {
  std::string name;    // "lambda-200", "lambda-400-tolerance-0.05", ...
  RunSpec run;         // the base run with this rung's overrides appended
  double lambda = 0.0;
  nlohmann::json settings = nlohmann::json::object();  // the overrides as {key: value}
  // The overrides an older demla gave this rung, when they differ (a packing's rung named its
  // lambda again): an older cache holds its run under their key (legacy_run_key).
  std::optional<std::vector<std::string>> legacy_set;
};

struct LadderOptions {
  std::vector<double> lambdas = {400.0, 200.0, 133.0, 100.0, 66.7};  // resolution rungs
  bool settings_rungs = true;  // also vary the settings at the coarsest lambda
  int seeds = 1;               // packings per lambda, >= 1: the file's seed, then first_seed + 1, ...
  std::uint64_t first_seed = 1;  // the file's cliff.seed
  // Each rung sets cliff.lambda (the ladder); false: the rungs keep the base run's own lambda
  // (the packings of one run, lambdas = {its lambda}: packing 1 is the run itself).
  bool lambda_override = true;
};

// The rungs: per lambda, `seeds` packings at the file's settings (the file's seed, named
// "lambda-L"; then cliff.seed = first_seed + k, "lambda-L-seed-S", settings {"cliff.seed": S}),
// then (settings_rungs) at the first lambda weathering.tolerance_rel 0.05 and 0.0025,
// weathering.settle_crossings 5 and 20, preparation.time_step_safety 0.15 and 0.5. Throws
// std::invalid_argument for a lambda <= 0 or seeds < 1.
std::vector<Rung> ladder_rungs(const RunSpec& base, const LadderOptions& options = {});

// A resolution rung's row (rung_row): its settings empty or only a packing seed (cliff.seed),
// with a first-failure error. The rows ladder_by_lambda, ladder_trend and the error_lambda
// figure count.
bool is_resolution_row(const nlohmann::json& row);

// The resolution rungs' scatter: rows (rung_row) whose settings are empty or only a seed,
// grouped by lambda (in the rows' order): {lambda, runs, mean_error_c_first,
// sd_error_c_first (sample standard deviation; null below 2 runs), min_error_c_first,
// max_error_c_first, ci95_low_error_c_first, ci95_high_error_c_first (the mean's 95 % Student-t
// interval; null below 2 runs), rms_error_c_first (sqrt of the mean squared error: what one run
// at that lambda is off by, bias and scatter together), mean_error_L_first, mean_wall_time_s}.
// Rows without a first-failure error are not counted.
nlohmann::json ladder_by_lambda(const nlohmann::json& rows);

// Does the DEM error fall as lambda falls? Least squares of each packing's |first-failure
// c/(gamma H) error| on log10(lambda), over the same rows as ladder_by_lambda:
// {points, lambdas (distinct), slope_per_decade (d|error| / d log10 lambda: > 0 when the
// error is larger at coarser lambda), slope_ci95_low, slope_ci95_high (Student-t, points - 2
// degrees of freedom), verdict}. verdict: "falling" when the interval lies above 0, "rising"
// when below, "not resolved" when it contains 0, "too few runs" below 3 points or 2 lambdas
// (slope and interval null then).
nlohmann::json ladder_trend(const nlohmann::json& rows);

// A rung for a comparison made elsewhere (`--ladder-add REPORT.json`: a `demla compare` report,
// say of a finer lambda run on its own scene file): lambda from its scene, settings from its
// overrides ("KEY=VALUE", cliff.lambda left out; numbers as numbers), named like the ladder's
// own ("lambda-66.7", "lambda-66.7-seed-3", "lambda-400-weathering.settle_crossings-5").
// Throws std::invalid_argument when the report has no scene with a lambda or an override
// without '='.
Rung added_rung(const nlohmann::json& report);

// One rung's row from its comparison report: lambda, settings, particles, wall_time_s (the
// DEM run), error_c_rel / error_L_rel per paired failure (against the pure LA sequence),
// error_c_first (the first failure's), mean_abs_error_c (over the paired failures).
nlohmann::json rung_row(const Rung& rung, const nlohmann::json& report);

// Marks each row's "pareto" (true when no other row has both a smaller wall time and a
// smaller |error_c_first|; rows without an error are never on the front).
void mark_pareto(nlohmann::json& rows);

}  // namespace demla::compare
