#pragma once
// The stability suite (`demla compare --stability`): stiff and extreme cases of both methods,
// each of which must either run clean (finite results, no NaN, energy bounded, the guards
// quiet) or stop with a named reason; none may hang (every DEM case has a step budget).
//   LA:  phi = 0; phi = 89.9 with beta = 90; beta just above phi (34.01 on 34); 1000 failures.
//   DEM (the run's cliff, one failure): stiffness 5e3 and 5e6 kN/m (Table I's range); no
//        bonds (the cliff collapses); bonds 1e6 times the first failure's cohesion;
//        tan(phi_mu) = 0 (phi = K1); the smallest and largest lambda the cliff accepts
//        (max_particles; H >= 10 r_max).
// A case's row: {"side", "name", "status", "reason", "wall_time_s", "detail"}: "clean",
// "stopped" (a named stop: a refusal at load, a numerical-trouble stop, the step budget) or
// "failed" (a crash or a non-finite number), which the suite reports and the caller may gate on.
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "demla/compare/comparison.hpp"

namespace demla::compare {

struct StabilityOptions {
  std::uint64_t dem_step_budget = 400000;  // --stop-at-step of each DEM case (above the small
                                          // cliff's whole run: docs/measurements/stability.md)
  bool dem = true;
  bool la = true;
};

// The LA cases, in-process.
nlohmann::json stability_la_cases();

// The DEM cases as jobs on the run's cliff (results in dir/<case>/cliff.json; cached), then
// their rows. `log` gets one line per case as it ends.
nlohmann::json stability_dem_cases(const std::string& exe, const RunSpec& run, const std::filesystem::path& dir,
                                   const StabilityOptions& options, const std::function<void(const std::string&)>& log);

// Both: {"cases": [...], "clean": n, "stopped": n, "failed": n}.
nlohmann::json run_stability_suite(const std::string& exe, const RunSpec& run, const std::filesystem::path& dir,
                                   const std::function<void(const std::string&)>& log = {},
                                   const StabilityOptions& options = {});

// True when a JSON value holds a non-finite number anywhere (nlohmann writes NaN as null, so
// also when a number field is null where it was expected: callers check the fields they need).
bool has_non_finite(const nlohmann::json& j);

}  // namespace demla::compare
