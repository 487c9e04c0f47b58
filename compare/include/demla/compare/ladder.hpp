#pragma once
// Error against run time (`demla compare --ladder`): the comparison over a ladder of runs, by
// resolution (lambda from coarse to fine) and by the settings that trade time for accuracy
// (the onset bracket's tolerance, the settling after each cohesion step, the time-step
// safety factor), each rung an independent DEM run cached by its inputs (run_key), so a
// finished rung is never run again and an interrupted ladder resumes. Each rung's error is
// its DEM against the pure limit-analysis sequence; the Pareto front (no other rung both
// faster and more accurate) is marked.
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
};

struct LadderOptions {
  std::vector<double> lambdas = {400.0, 200.0, 133.0, 100.0, 66.7};  // resolution rungs
  bool settings_rungs = true;  // also vary the settings at the coarsest lambda
};

// The rungs: one per lambda at the file's settings, then (settings_rungs) at the first lambda
// weathering.tolerance_rel 0.05 and 0.0025, weathering.settle_crossings 5 and 20,
// preparation.time_step_safety 0.15 and 0.5. Throws std::invalid_argument for a lambda <= 0.
std::vector<Rung> ladder_rungs(const RunSpec& base, const LadderOptions& options = {});

// One rung's row from its comparison report: lambda, settings, particles, wall_time_s (the
// DEM run), error_c_rel / error_L_rel per paired failure (against the pure LA sequence),
// error_c_first (the first failure's), mean_abs_error_c (over the paired failures).
nlohmann::json rung_row(const Rung& rung, const nlohmann::json& report);

// Marks each row's "pareto" (true when no other row has both a smaller wall time and a
// smaller |error_c_first|; rows without an error are never on the front).
void mark_pareto(nlohmann::json& rows);

}  // namespace demla::compare
