// `demla compare [SCENE.toml] [--gates G.toml ...] [--out DIR] [--json] [--junit FILE]
//  [--refresh-gates G.toml] [--set KEY=VALUE ...] [--lambda L] [--failures N] [--threads T]
//  [--cache DIR] [--run DIR] [--no-figures] [--packings N] [--tension-over-cohesion R] [--calibration FILE] [--ladder [--ladder-lambda L ...] [--ladder-seeds N]
//  [--no-ladder-settings]] [--workers N] [--emit-jobs DIR] [--stability]`: the DEM cliff against limit analysis
// (compare/compare_run.hpp: the steps, the report, the gates).
//
// A thin layer: inputs are checked first (the cliff file, every gate file, the output folder:
// exit 2 naming the file, line and key), then the library runs the DEM runs as jobs (cached in
// --cache by their inputs: a second compare reruns nothing), builds the report, evaluates the
// gates and writes DIR/index.html, report.md, report.json, the CSVs and figures; progress goes
// to stderr. Exit 0 when every gate holds, 1 when one fails (stderr names each, by how much) or
// a run could not finish, 2 for bad input, 130 on Ctrl-C (what was kept and how to resume).
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <optional>
#include <limits>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "commands.hpp"
#include "demla/compare/compare_run.hpp"
#include "demla/compare/progress.hpp"

namespace demla::app {

namespace {

struct CompareOptions {
  std::string scene = "data/scenes/cliff-uniform-small.toml";
  std::vector<std::string> gates;
  std::string out = "out/compare";
  std::string cache;  // default <out>/runs
  std::string run;    // a run folder made elsewhere (check_run_dir), instead of the cache's
  bool json = false;
  std::string junit;
  std::string refresh_gates;
  std::vector<std::string> set;
  std::optional<double> lambda;
  std::optional<std::uint32_t> failures;
  int threads = 1;
  bool figures = true;
  bool ladder = false;
  std::vector<double> ladder_lambdas;
  bool ladder_settings = true;
  int ladder_seeds = 1;
  std::vector<std::string> ladder_add;  // --ladder-add REPORT.json: comparisons made elsewhere
  int packings = 1;
  std::string tension_over_cohesion = "0";  // a number, or "calibration"
  std::string calibration;  // --calibration FILE: judge with it
  int workers = 1;
  std::string emit_jobs;
  bool stability = false;
};

void run_compare(const CompareOptions& o) {
  compare::CompareRequest rq;
  rq.scene = o.scene;
  rq.gates.assign(o.gates.begin(), o.gates.end());
  rq.out = o.out;
  rq.cache = o.cache;
  rq.run = o.run;
  rq.junit = o.junit;
  rq.refresh_gates = o.refresh_gates;
  rq.set = o.set;
  rq.lambda = o.lambda;
  rq.failures = o.failures;
  rq.threads = o.threads;
  rq.figures = o.figures;
  rq.ladder = o.ladder;
  rq.ladder_lambdas = o.ladder_lambdas;
  rq.ladder_settings = o.ladder_settings;
  rq.ladder_seeds = o.ladder_seeds;
  rq.ladder_add.assign(o.ladder_add.begin(), o.ladder_add.end());
  rq.packings = o.packings;
  // "calibration": the judging calibration's T / c at the runs' friction (NaN in the request).
  rq.tension_over_cohesion = o.tension_over_cohesion == "calibration" ? std::numeric_limits<double>::quiet_NaN()
                                                                      : std::stod(o.tension_over_cohesion);
  rq.calibration = o.calibration;
  rq.workers = o.workers;
  rq.emit_jobs = o.emit_jobs;
  rq.stability = o.stability;
  rq.exe = self_exe();
  rq.demla_version = DEMLA_VERSION;
  compare::CompareHooks hooks;
  if (!global_options().quiet) hooks.status = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  hooks.log_tail_every_s = isatty(fileno(stderr)) != 0 ? 2.0 : 30.0;
  hooks.catch_interrupts = [] { return std::make_shared<SigintFlag>(); };
  hooks.interrupted = [] { return SigintFlag::raised(); };
  compare::CompareResult r;
  try {
    const compare::CompareInputs in = compare::check_compare_inputs(rq);
    prepare_out_dir(o.out, compare::compare_output_files());
    r = compare::run_compare(rq, in, hooks);
  } catch (const compare::CompareInputError& e) {
    throw InputError(e.what());
  } catch (const compare::CompareInterrupted& e) {
    throw Interrupted(e.what());
  }
  if (r.emitted) {
    std::printf("demla compare: %s written to %s/jobs.txt (GNU parallel) and slurm_array.sh (sbatch %s/slurm_array.sh); "
                "run them, then demla compare again with the same options (the finished runs are reused from %s)\n",
                compare::counted(*r.emitted, "DEM run").c_str(), o.emit_jobs.c_str(), o.emit_jobs.c_str(),
                r.cache.string().c_str());
    return;
  }
  if (r.refresh) {
    std::printf("demla compare: refreshed %s: %s changed\n", o.refresh_gates.c_str(),
                compare::counted(r.refresh->changes.size(), "value").c_str());
    for (const std::string& c : r.refresh->changes) std::printf("  %s\n", c.c_str());
    for (const std::string& m : r.refresh->missing) std::printf("  not in this report (left as it was): %s\n", m.c_str());
  }
  const std::filesystem::path index_html = std::filesystem::path(o.out) / "index.html";
  if (o.json) std::printf("%s\n", r.report.dump(2).c_str());
  else std::printf("%s", compare::compare_summary_text(r.report, r.outcomes, index_html).c_str());
  std::size_t failed = 0;
  for (const compare::GateOutcome& g : r.outcomes) {
    if (!g.passed) {
      ++failed;
      std::fprintf(stderr, "demla compare: gate failed: %s\n", g.message.c_str());
    }
  }
  if (failed > 0) {
    throw CommandError(std::to_string(failed) + " of " + compare::counted(r.outcomes.size(), "gate") +
                       " failed (report: " + index_html.string() + ")");
  }
}

}  // namespace

void add_compare_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "compare", "DEM cliff against limit analysis under uniform weathering: report, accuracy gates, error against run time");
  auto o = std::make_shared<CompareOptions>();
  cmd->add_option("SCENE", o->scene, "cliff file, or the name of a shipped one (default cliff-uniform-small)")
      ->transform(existing_or_shipped("scenes"))
      ->type_name("FILE");
  cmd->add_option("--gates", o->gates, "gate file, or the name of a shipped one (data/gates/*.toml); repeatable")
      ->transform(existing_or_shipped("gates"))
      ->type_name("FILE");
  cmd->add_option("--out", o->out, "report folder (default out/compare)")->type_name("DIR");
  cmd->add_option("--cache", o->cache, "folder of the DEM runs, reused by their inputs (default OUT/runs)")->type_name("DIR");
  cmd->add_option("--run", o->run,
                  "compare this `demla cliff` run folder (its cliff.json; resumed there when unfinished) instead of one "
                  "in the cache; refused when it is a run of another cliff")
      ->check(CLI::ExistingDirectory);
  cmd->add_flag("--json", o->json, "print the report as one JSON object");
  cmd->add_option("--junit", o->junit, "also write the gates as JUnit XML to FILE")->type_name("FILE");
  cmd->add_option("--refresh-gates", o->refresh_gates,
                  "rewrite the stored values of this regression-tier gate file from the run, saying what changed")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->set, "KEY=VALUE: override a key of the cliff file (as demla cliff --set); repeatable")
      ->type_name("KEY=VALUE")
      ->check(key_equals_value());
  cmd->add_option("--lambda", o->lambda, "radius scale factor (as --set cliff.lambda=L)")->check(finite_in(0.0, true, 1e6, false));
  cmd->add_option("--failures", o->failures, "DEM failures (default: the file's weathering.failures)")->check(integer_in(1, 1000));
  cmd->add_option("--threads", o->threads, "Threads of each DEM run (same results for any count)")->check(integer_in(1, 1024));
  cmd->add_flag("!--no-figures", o->figures, "no gnuplot figures");
  cmd->add_flag("--ladder", o->ladder, "error against run time over a ladder of resolutions and settings");
  cmd->add_option("--ladder-lambda", o->ladder_lambdas, "a lambda of the ladder (repeatable; default 400 200 133 100 66.7)")
      ->check(finite_in(0.0, true, 1e6, false));
  cmd->add_flag("!--no-ladder-settings", o->ladder_settings, "only the lambda rungs (no settings rungs)");
  cmd->add_option("--ladder-add", o->ladder_add, "with --ladder: also a comparison made elsewhere (its report.json; repeatable), "
                                               "as a rung of its lambda and overrides")
      ->type_name("FILE");
  cmd->add_option("--ladder-seeds", o->ladder_seeds, "packings per lambda (the file's cliff.seed, then the next ones; default 1)")
      ->check(integer_in(1, 100));
  cmd->add_option("--packings", o->packings,
                  "packings of the cliff (seeds: the file's, then the next ones), judged together: per failure the "
                  "DEM mean, its 95 % interval and the verdict against each LA reference (default 1)")
      ->check(integer_in(1, 1000))
      ->excludes("--ladder");
  cmd->add_option("--tension-over-cohesion", o->tension_over_cohesion,
                  "T/c of the DEM (demla tension), or \"calibration\" (the T/c law of the calibration the runs are "
                  "judged with, at their tan(phi_mu): demla calibrate --sweep fine measures it): also compare with the "
                  "LA whose cracks form against a tension cut-off T = T/c x c (0: not)")
      ->type_name("R|calibration")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            if (v == "calibration") return {};
            return finite_in(0.0, false, 1e6, false)(v);
          },
          "R|calibration"));
  cmd->add_option("--calibration", o->calibration,
                  "judge the runs with this calibration file (or a shipped one: demla-fine, the fine sweep's): the LA "
                  "at its phi of the runs' tan(phi_mu), the DEM's c through its c per c_mu, its bands; the runs keep "
                  "the scene's calibration (default: judged with it)")
      ->type_name("FILE")
      ->transform(existing_or_shipped("calibration"));
  cmd->add_option("--workers", o->workers, "ladder or packing runs at once (default 1)")->check(integer_in(1, 1024));
  cmd->add_option("--emit-jobs", o->emit_jobs, "write the DEM runs as a job list (GNU parallel, Slurm array) in DIR instead of running them")
      ->type_name("DIR");
  cmd->add_flag("--stability", o->stability, "also run the stability suite (stiff and extreme cases) into the report");
  cmd->callback([o] {
    o->scene = existing_or_shipped_path(o->scene, "scenes");  // the default, outside the checkout too
    run_compare(*o);
  });
}

}  // namespace demla::app
