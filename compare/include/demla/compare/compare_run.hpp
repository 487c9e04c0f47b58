#pragma once
// One `demla compare`: the DEM cliff against limit analysis, from its inputs to its report
// folder. Two steps, so that a caller can prepare the output folder between them:
//  1. check_compare_inputs: every input read and checked before anything runs (the cliff file
//     with its overrides, a given run folder, every gate file, the gate file to refresh, the
//     reports a ladder adds);
//  2. run_compare: the DEM runs as jobs (`demla cliff`, cached in the cache folder by their
//     inputs: comparison.hpp run_key; a second compare reruns nothing, an interrupted one
//     resumes), or with emit_jobs only their job list; then the report of each rung
//     (comparison.hpp build_report), the ladder's rows and trend (ladder.hpp), the stability
//     suite (stability.hpp), the gates (gates.hpp), the figures (figures.hpp) and the report's
//     files (report.hpp), the JUnit file and the refreshed gate file.
// The library prints nothing: progress lines go to the caller's hooks.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/comparison.hpp"
#include "demla/compare/gates.hpp"
#include "demla/compare/jobs.hpp"
#include "demla/compare/ladder.hpp"
#include "demla/compare/verdict.hpp"

namespace demla::compare {

// What to compare, as `demla compare` takes it.
struct CompareRequest {
  std::filesystem::path scene;               // the cliff file
  std::vector<std::filesystem::path> gates;  // gate files evaluated on the report
  std::filesystem::path out;                 // the report folder
  std::filesystem::path cache;               // the DEM runs' folder; empty: out/runs
  std::filesystem::path run;                 // a run folder made elsewhere instead of the cache's; empty: none
  std::filesystem::path junit;               // the gates as JUnit XML; empty: none
  std::filesystem::path refresh_gates;       // a regression-tier gate file rewritten from the report; empty: none
  std::vector<std::string> set;              // KEY=VALUE overrides of the cliff file
  std::optional<double> lambda;              // as set cliff.lambda=L
  std::optional<std::uint32_t> failures;     // DEM failures; default: the file's
  int threads = 1;                           // of each DEM run (same results for any)
  bool figures = true;
  bool ladder = false;                       // error against run time over a ladder of rungs
  std::vector<double> ladder_lambdas;        // empty: LadderOptions' default
  bool ladder_settings = true;               // the settings rungs too
  int ladder_seeds = 1;                      // packings per lambda
  std::vector<std::filesystem::path> ladder_add;  // reports (report.json) of comparisons made elsewhere, as rungs
  double tension_over_cohesion = 0.0;        // T / c of the LA reference with a tension cut-off (0: none;
                                             //   CompareSettings)
  std::filesystem::path calibration;         // the calibration that judges the runs (judged_calibration;
                                             //   empty: the scene's)
  int packings = 1;                          // packings of the cliff (the file's seed, then the next
                                             //   ones), judged together (verdict.hpp); not with ladder
  int workers = 1;                           // ladder or packing runs at once
  std::filesystem::path emit_jobs;           // write the DEM runs as a job list here instead of running them
  bool stability = false;                    // the stability suite into the report
  std::string exe;                           // the demla binary the jobs run
  std::string demla_version;                 // the report's provenance
};

// Input that cannot be used (a file, its line and key; an option that does not go with
// another); a caller exits 2.
struct CompareInputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
// Stopped on request while the DEM runs went: what was kept and how to resume.
struct CompareInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The inputs read by check_compare_inputs.
struct CompareInputs {
  RunSpec run;                                   // the base run: scene, overrides, failures, threads
  std::vector<GateFile> gate_files;
  std::optional<GateFile> refresh;
  std::vector<std::pair<Rung, nlohmann::json>> added;  // ladder_add: each rung and its report
  std::chrono::steady_clock::time_point started;       // when the check began (the JUnit time)
};
// Throws CompareInputError naming the file (and line and key) or the option at fault: run with
// ladder or emit_jobs, ladder_add without ladder, refresh_gates of the physics tier, a gate
// file for another cliff.
CompareInputs check_compare_inputs(const CompareRequest& request);

// The base run of a request: its scene, overrides (lambda as cliff.lambda), failures, threads.
RunSpec base_run(const CompareRequest& request);
// A run's folder in a cache: <cache>/<scene stem>-<first 16 digits of run_key>.
std::filesystem::path run_dir(const std::filesystem::path& cache, const RunSpec& run);
// The folder compare uses for a run: run_dir; when it is missing and a cache written before
// 2026-12-25 keeps the run under its older key (legacy_run_key of the overrides as given, or of
// `legacy_set`: those an older demla gave the rung), that folder under the new name, as a
// link to the old one (its files name their own paths), saying so in *note.
std::filesystem::path cached_run_dir(const std::filesystem::path& cache, const RunSpec& run,
                                     const std::optional<std::vector<std::string>>& legacy_set, std::string* note);

// The files of the report folder a compare writes (a caller removes them first).
std::span<const char* const> compare_output_files();
// The figures of an earlier report in `out` go (a shorter sequence would leave its later
// onsets' figures listed nowhere): out/gnuplot, and beside index.html the .png, .svg, .gp, .dat
// and .log files of the figures a compare makes (sequence*, error_time*, error_lambda*,
// failure-K-spiral*); nothing else.
void remove_earlier_figures(const std::filesystem::path& out);

// What run_compare tells while it goes. Every member may be empty.
struct CompareHooks {
  std::function<void(const std::string&)> status;  // a progress line (no line break); empty: none
  double log_tail_every_s = 30.0;  // how often each running job's newest log line goes to status
  // Called once while the DEM runs go, its result held until they end: e.g. an object that
  // catches SIGINT and raises the flag `interrupted` reads.
  std::function<std::shared_ptr<void>()> catch_interrupts;
  std::function<bool()> interrupted;  // true: start no further run, stop (CompareInterrupted)
};

struct CompareResult {
  std::filesystem::path cache;        // where the DEM runs are
  std::optional<std::size_t> emitted;  // emit_jobs: the jobs written (nothing else was done)
  nlohmann::json report;              // report.json as written
  std::vector<GateOutcome> outcomes;  // of every gate file, in order
  std::optional<GateRefresh> refresh;  // refresh_gates: what changed in the file rewritten
};
// Runs the comparison into request.out (made ready by the caller). Throws CompareInputError
// for a ladder rung whose cliff cannot be loaded, CompareInterrupted when hooks.interrupted
// stopped the runs (after they stopped: the finished and the checkpointed runs are kept),
// std::runtime_error for a run that failed ("DEM run failed: <id>: <why> (log <file>)") or a
// report that could not be built or written.
CompareResult run_compare(const CompareRequest& request, const CompareInputs& inputs, const CompareHooks& hooks = {});

// The text `demla compare` prints of a report: the scene, one row per failure (DEM c/(gamma H)
// with its bracket, LA and LA on the DEM profile with their errors in %, L/H of both), the run
// times (s), the calibration's 95 % band; with a ladder its rungs, the error by lambda and the
// trend; then one line per gate and the path of index.html.
std::string compare_summary_text(const nlohmann::json& report, const std::vector<GateOutcome>& outcomes,
                                 const std::filesystem::path& index_html);

}  // namespace demla::compare
