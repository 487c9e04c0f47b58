// One `demla compare` as a library (compare_run.hpp): its inputs are refused before anything
// runs, naming the option or file; emitted jobs are the rungs' `demla cliff` runs in their
// cache folders, and nothing runs; an earlier report's figures go, nothing else; the summary
// text holds the report's figures as printed. (The whole run, with DEM runs, Ctrl-C and the
// report's files, is tested through the command: test_cmd_compare.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/compare_run.hpp"
#include "demla_test/compare_report.hpp"
#include "demla_test/files.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using demla::compare::CompareInputError;
using demla::compare::CompareRequest;
using nlohmann::json;

const fs::path kData = fs::path(DEMLA_SOURCE_DIR) / "data";

CompareRequest small_request(const fs::path& out) {
  CompareRequest rq;
  rq.scene = kData / "scenes/cliff-uniform-small.toml";
  rq.out = out;
  rq.exe = "/nonexistent/demla";
  rq.demla_version = "test";
  return rq;
}

// The message of the CompareInputError check_compare_inputs throws ("" when none).
std::string refusal(const CompareRequest& rq) {
  try {
    demla::compare::check_compare_inputs(rq);
  } catch (const CompareInputError& e) {
    return e.what();
  }
  return "";
}

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

TEST(CompareRun, InputsAreRefusedNamingTheOptionOrFile) {
  const fs::path out = demla::test::scratch_dir("compare_run", "inputs");
  CompareRequest rq = small_request(out);
  EXPECT_EQ(refusal(rq), "");
  const demla::compare::CompareInputs in = demla::compare::check_compare_inputs(rq);
  EXPECT_EQ(in.run.scene, rq.scene);
  EXPECT_TRUE(in.gate_files.empty());

  CompareRequest missing = small_request(out);
  missing.scene = out / "nothing.toml";
  EXPECT_NE(refusal(missing).find("nothing.toml"), std::string::npos) << refusal(missing);

  CompareRequest run_and_ladder = small_request(out);
  run_and_ladder.run = out;
  run_and_ladder.ladder = true;
  EXPECT_EQ(refusal(run_and_ladder), "--run takes one run: not with --ladder, --packings or --emit-jobs");
  CompareRequest run_and_packings = small_request(out);
  run_and_packings.run = out;
  run_and_packings.packings = 3;
  EXPECT_EQ(refusal(run_and_packings), "--run takes one run: not with --ladder, --packings or --emit-jobs");

  CompareRequest add_alone = small_request(out);
  add_alone.ladder_add = {out / "report.json"};
  EXPECT_EQ(refusal(add_alone), "--ladder-add adds rungs to a ladder: give --ladder too");
  add_alone.ladder = true;
  EXPECT_EQ(refusal(add_alone), "--ladder-add " + (out / "report.json").string() + ": cannot open it");

  CompareRequest physics_refresh = small_request(out);
  physics_refresh.refresh_gates = kData / "gates/cliff-uniform-small.physics.toml";
  EXPECT_NE(refusal(physics_refresh).find("--refresh-gates takes a regression-tier gate file"), std::string::npos);

  CompareRequest other_cliff = small_request(out);
  other_cliff.gates = {kData / "gates/cliff-uniform.physics.toml"};  // the large cliff's gates
  EXPECT_NE(refusal(other_cliff), "");
  other_cliff.gates = {kData / "gates/cliff-uniform-small.physics.toml"};
  EXPECT_EQ(refusal(other_cliff), "");
}

TEST(CompareRun, RunFolderIsNamedBySceneAndKeyAndLambdaIsAnOverride) {
  CompareRequest rq = small_request("out");
  rq.lambda = 200.0;
  rq.failures = 2;
  rq.threads = 2;
  const demla::compare::RunSpec r = demla::compare::base_run(rq);
  ASSERT_EQ(r.set.size(), 1u);
  EXPECT_EQ(r.set[0], "cliff.lambda=200");
  EXPECT_EQ(r.failures, std::optional<std::uint32_t>(2));
  EXPECT_EQ(r.threads, 2);
  EXPECT_EQ(demla::compare::run_dir("cache", r),
            fs::path("cache") / ("cliff-uniform-small-" + demla::compare::run_key(r).substr(0, 16)));
}

// A cache written before the keys were normalised keeps a packing's run under the key of
// its overrides as given (cliff.lambda twice). The run is found there: its folder under the
// new key becomes a link to the old one (whose files name their own paths), with a note; the
// second look finds the link and says nothing. No old folder: the new path, nothing made.
TEST(CompareRun, ARunCachedUnderItsOlderKeyIsFoundThere) {
  const fs::path cache = demla::test::scratch_dir("compare_run", "legacy");
  fs::remove_all(cache);
  CompareRequest rq = small_request("out");
  rq.lambda = 200.0;
  demla::compare::RunSpec r = demla::compare::base_run(rq);
  const std::vector<std::string> legacy = {"cliff.lambda=200", "cliff.lambda=200"};
  demla::compare::RunSpec old = r;
  old.set = legacy;
  const fs::path old_dir = cache / ("cliff-uniform-small-" + demla::compare::legacy_run_key(old).substr(0, 16));
  ASSERT_NE(old_dir, demla::compare::run_dir(cache, r));
  std::string note;
  EXPECT_EQ(demla::compare::cached_run_dir(cache, r, legacy, &note), demla::compare::run_dir(cache, r));
  EXPECT_EQ(note, "");
  EXPECT_FALSE(fs::exists(demla::compare::run_dir(cache, r)));
  fs::create_directories(old_dir);
  demla::test::write_file(old_dir / "cliff.json", "{}");
  const fs::path dir = demla::compare::cached_run_dir(cache, r, legacy, &note);
  EXPECT_EQ(dir, demla::compare::run_dir(cache, r));
  EXPECT_TRUE(fs::is_symlink(dir));
  EXPECT_TRUE(fs::exists(dir / "cliff.json"));
  EXPECT_NE(note.find(old_dir.filename().string()), std::string::npos) << note;
  note.clear();
  EXPECT_EQ(demla::compare::cached_run_dir(cache, r, legacy, &note), dir);
  EXPECT_EQ(note, "");
}

TEST(CompareRun, EmittedJobsAreTheRungsRunsAndNothingRuns) {
  const fs::path out = demla::test::scratch_dir("compare_run", "emit");
  CompareRequest rq = small_request(out);
  rq.ladder = true;
  rq.ladder_lambdas = {400.0, 200.0};
  rq.ladder_settings = false;
  rq.emit_jobs = out / "jobs";
  const demla::compare::CompareInputs in = demla::compare::check_compare_inputs(rq);
  std::vector<std::string> lines;
  demla::compare::CompareHooks hooks;
  hooks.status = [&](const std::string& l) { lines.push_back(l); };
  const demla::compare::CompareResult r = demla::compare::run_compare(rq, in, hooks);
  ASSERT_TRUE(r.emitted);
  EXPECT_EQ(*r.emitted, 2u);
  EXPECT_EQ(r.cache, out / "runs");
  EXPECT_TRUE(fs::is_directory(r.cache));
  EXPECT_TRUE(lines.empty());     // nothing ran
  EXPECT_TRUE(r.report.is_null());
  const std::string jobs = demla::test::slurp(out / "jobs/jobs.txt");
  EXPECT_EQ(count_lines(jobs), 2);
  // Each line runs the given binary's cliff command into the run folder of its rung.
  EXPECT_NE(jobs.find("'/nonexistent/demla' 'cliff'"), std::string::npos) << jobs;
  EXPECT_NE(jobs.find("cliff.lambda=200"), std::string::npos) << jobs;
  EXPECT_EQ(std::distance(fs::directory_iterator(r.cache), fs::directory_iterator()), 0);  // no run started

  // One comparison: one job, in the cache folder named by its inputs.
  CompareRequest one = small_request(out);
  one.emit_jobs = out / "one";
  const demla::compare::CompareResult r1 =
      demla::compare::run_compare(one, demla::compare::check_compare_inputs(one), {});
  EXPECT_EQ(r1.emitted, std::optional<std::size_t>(1));
  const fs::path dir = demla::compare::run_dir(r1.cache, demla::compare::base_run(one));
  EXPECT_NE(demla::test::slurp(out / "one/jobs.txt").find(dir.string()), std::string::npos);
}

TEST(CompareRun, EarlierFiguresGoAndNothingElse) {
  const fs::path out = demla::test::scratch_dir("compare_run", "figures");
  const std::vector<std::string> ours = {"sequence.png", "sequence.svg", "error_time.gp", "error_lambda_render.gp",
                                         "failure-1-spiral.png", "failure-12-spiral.dat", "sequence_gnuplot.log"};
  const std::vector<std::string> kept = {"index.html", "report.json", "failure-x-spiral.png", "failure--spiral.png",
                                         "failure-2-spiral.csv", "my-figure.png", "sequence.csv"};
  for (const auto& f : ours) demla::test::write_file(out / f, "x");
  for (const auto& f : kept) demla::test::write_file(out / f, "x");
  demla::test::write_file(out / "gnuplot/sequence.gp", "x");
  demla::compare::remove_earlier_figures(out);
  for (const auto& f : ours) EXPECT_FALSE(fs::exists(out / f)) << f;
  for (const auto& f : kept) EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "gnuplot"));
  // Every file the report writes is one a caller removes first.
  std::vector<std::string> files;
  for (const char* f : demla::compare::compare_output_files()) files.emplace_back(f);
  for (const char* f : {"index.html", "report.md", "report.json", "failures.csv", "gates.csv"})
    EXPECT_NE(std::find(files.begin(), files.end(), f), files.end()) << f;
}

TEST(CompareRun, SummaryTextHoldsTheReportsFiguresAsPrinted) {
  json report = demla::test::sample_report();
  report.erase("ladder");
  std::vector<demla::compare::GateOutcome> gates(2);
  gates[0].passed = true;
  gates[0].message = "failure 1 c within 40 %";
  gates[1].passed = false;
  gates[1].message = "failure 2 L off";
  const std::string s = demla::compare::compare_summary_text(report, gates, "out/index.html");
  EXPECT_EQ(s.rfind("demla compare: cliff <b>&amp; \"q\" 'a', lambda 400, 1894 discs (calibration "
                    "data/calibration/demla.txt)\n",
                    0),
            0u)
      << s;
  // Event 1: its kind, DEM with its bracket, the LA failure it is paired with and the LA on the
  // DEM profile with their errors, L/H of both.
  EXPECT_NE(s.find("  1   failure  0.0896 [0.0889, 0.0896]    1: 0.1377 (-34.9 %)            0.1302 (-31.2 %)       "
                   "0.378 / 0.462     \n"),
            std::string::npos)
      << s;
  // Event 2: no LA on the DEM profile found.
  EXPECT_NE(s.find("  2   failure  0.0512 [0.0505, 0.0512]    2: 0.0701 (-27.0 %)            -                      "
                   "0.611 / 0.733     \n"),
            std::string::npos)
      << s;
  EXPECT_NE(s.find("  run time: DEM 61.2 s, LA 0.40 s, LA on the DEM profiles 3.00 s\n"), std::string::npos);
  EXPECT_EQ(s.find("ladder"), std::string::npos);
  EXPECT_NE(s.find("  gate passed: failure 1 c within 40 %\n  gate FAILED: failure 2 L off\n  report: out/index.html\n"),
            std::string::npos)
      << s;

  // With a ladder: a line per rung (its error in %, the Pareto front marked), per lambda, the trend.
  json rows = demla::test::sample_report()["ladder"]["rungs"];
  demla::compare::mark_pareto(rows);
  report["ladder"] = {{"rungs", rows},
                      {"by_lambda", demla::compare::ladder_by_lambda(rows)},
                      {"trend", demla::compare::ladder_trend(rows)}};
  const std::string l = demla::compare::compare_summary_text(report, {}, "index.html");
  EXPECT_NE(l.find("    lambda-200                            7623 discs     155.0 s  -21 %  (Pareto front)\n"),
            std::string::npos)
      << l;
  EXPECT_NE(l.find("    lambda-200-slow                       7623 discs     300.0 s  -25 %\n"), std::string::npos) << l;
  EXPECT_NE(l.find("  the error as lambda falls: " + report["ladder"]["trend"]["verdict"].get<std::string>()),
            std::string::npos);
  EXPECT_NE(l.find("    lambda 200 "), std::string::npos) << l;
}

}  // namespace
