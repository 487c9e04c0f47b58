// `demla dem run` on scenes with [[stages]] (compare/app/cmd_dem.cpp, the stage runner of
// dem/src/stages.cpp): a line per stage start and end, /stages/<k> records in the run file,
// --steps refused, a max_steps cap exiting 1, and a restart at a stage boundary in a fresh
// process ending bit for bit as the uninterrupted run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "demla/dem/output.hpp"
#include "demla/dem/run_file.hpp"
#include "demla/dem/stages.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/scratch.hpp"
#include "demla_test/tolerance.hpp"

namespace fs = std::filesystem;
using namespace demla::dem;

namespace {

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

TEST(StagesCli, ExampleRunsItsStagesAndRecordsThem) {
  const fs::path dir = demla::test::scratch_dir("stages_cli", "example");
  const std::string scene = demla::test::data_path("scenes/staged_settle_bond.toml").string();
  const auto r = demla::test::run_demla({"dem", "run", scene, "--out", (dir / "out").string(), "--force"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("stage 1/4 'settle' starts at step 0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("stage 4/4 'withdraw right wall' ends at step"), std::string::npos) << r.err;
  const auto recs = read_stage_records(dir / "out" / "staged_settle_bond.h5");
  ASSERT_EQ(recs.size(), 4u);
  EXPECT_EQ(recs[0].status, "equilibrium");
  EXPECT_EQ(recs[1].status, "reached_steps");
  EXPECT_EQ(recs[2].status, "reached_steps");
  EXPECT_EQ(recs[3].status, "monitor_crossed");
  EXPECT_GT(recs[1].bonds_formed, 100u);
  for (std::size_t k = 0; k + 1 < recs.size(); ++k) {
    ASSERT_TRUE(recs[k].end_step);
    EXPECT_EQ(recs[k + 1].start_step, *recs[k].end_step);
  }
  EXPECT_EQ(*recs[1].end_step - recs[1].start_step, 1000u);

  const auto steps = demla::test::run_demla({"dem", "run", scene, "--steps", "10", "--out", (dir / "s").string()});
  EXPECT_EQ(steps.code, 2) << steps.err;
  EXPECT_NE(steps.err.find("--steps"), std::string::npos) << steps.err;
}

// Stage 0 capped by max_steps = 300 stops the run (exit 1, named reason); restarted from its
// file, the run goes on with stage 1, and ends bit for bit as a run whose stage 0 is
// "steps = 300" (the equilibrium checks do not touch the state).
TEST(StagesCli, MaxStepsExitsOneAndARestartAtTheBoundaryIsBitIdentical) {
  const fs::path dir = demla::test::scratch_dir("stages_cli", "boundary");
  const std::string base = demla::test::slurp(demla::test::data_path("scenes/staged_settle_bond.toml"));
  const std::string capped = replaced(base, "max_steps = 100000", "max_steps = 300");
  const std::string straight =
      replaced(replaced(replaced(base, "equilibrium = \"unbalanced_force_ratio\"\n", ""), "equilibrium_value = 1.0e-3\n", ""),
               "max_steps = 100000", "steps = 300");
  std::ofstream(dir / "capped.toml") << capped;
  std::ofstream(dir / "straight.toml") << straight;

  const auto a = demla::test::run_demla({"dem", "run", (dir / "capped.toml").string(), "--out", (dir / "a").string(), "--force"});
  EXPECT_EQ(a.code, 1) << a.err;
  EXPECT_NE(a.err.find("max_steps = 300 reached at step 300"), std::string::npos) << a.err;
  const auto ra = read_stage_records(dir / "a" / "capped.h5");
  ASSERT_EQ(ra.size(), 1u);
  EXPECT_EQ(ra[0].status, "max_steps_reached");

  const auto b = demla::test::run_demla({"dem", "run", (dir / "capped.toml").string(), "--out", (dir / "a").string(),
                                         "--restart", (dir / "a" / "capped.h5").string()});
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.err.find("stage 2/4 'bond' starts at step 300"), std::string::npos) << b.err;
  const auto c = demla::test::run_demla({"dem", "run", (dir / "straight.toml").string(), "--out", (dir / "c").string(), "--force"});
  ASSERT_EQ(c.code, 0) << c.err;

  Scene s1, s2;
  const State restarted = load_checkpoint(dir / "a" / "capped.restart-1.h5", s1);
  const State whole = load_checkpoint(dir / "c" / "straight.h5", s2);
  EXPECT_GT(restarted.step, 2300u);
  EXPECT_TRUE(demla::test::states_bit_identical(restarted, whole));
  // The restart's file keeps stage 0's record and adds the rest.
  const auto rb = read_stage_records(dir / "a" / "capped.restart-1.h5");
  ASSERT_EQ(rb.size(), 4u);
  EXPECT_EQ(rb[0].status, "max_steps_reached");
}

// The run file's monitors use the scene in force at each stage: gravity and damping switched
// on by a stage record the same series as the scene that has them from the start (the
// unbalanced-force ratio the stage's own equilibrium check read, the gravity energy), not
// the base scene's (no gravity: ratio of a bed held by nothing, gravity energy 0).
TEST(StagesCli, SeriesUseTheSceneInForceAtEachStage) {
  const fs::path dir = demla::test::scratch_dir("stages_cli", "in_force");
  const std::string head = R"(threads = 1
[material]
density_kg_per_m3 = 2650.0
stiffness_kN_per_m = 5.0e4
tan_phi_mu = 0.3
[particles.generate]
box_m = [0.0, 0.0, 0.1, 0.1]
r_min_mm = 1.5
r_max_mm = 4.5
count = 150
seed = 7
[time_step]
safety = 0.5
[output]
series_every_steps = 100
[[walls]]
name = "bottom"
p0_m = [0.0, 0.0]
p1_m = [0.1, 0.0]
[[walls]]
name = "left"
p0_m = [0.0, 0.2]
p1_m = [0.0, 0.0]
[[walls]]
name = "right"
p0_m = [0.1, 0.0]
p1_m = [0.1, 0.2]
)";
  const std::string until = R"([stages.until]
equilibrium = "unbalanced_force_ratio"
equilibrium_value = 1.0e-3
max_steps = 100000
check_every_steps = 100
)";
  std::ofstream(dir / "top.toml") << "name = \"top\"\n" << head
                                  << "[gravity]\nacceleration_m_per_s2 = [0.0, -9.81]\n[damping]\nalpha = 0.1\n"
                                  << "[[stages]]\nname = \"settle\"\n" << until;
  std::ofstream(dir / "staged.toml") << "name = \"staged\"\n" << head
                                     << "[[stages]]\nname = \"settle\"\ngravity_m_per_s2 = [0.0, -9.81]\ndamping_alpha = 0.1\n"
                                     << until;
  for (const char* n : {"top", "staged"}) {
    const auto r = demla::test::run_demla(
        {"dem", "run", (dir / (std::string(n) + ".toml")).string(), "--out", (dir / n).string(), "--force"});
    ASSERT_EQ(r.code, 0) << n << ": " << r.err;
  }
  const RunFileSummary top = summarize_run_file(dir / "top" / "top.h5");
  const RunFileSummary staged = summarize_run_file(dir / "staged" / "staged.h5");
  auto value = [](const RunFileSummary& s, const std::string& col) {
    for (const auto& [k, v] : s.last_row) {
      if (k == col) return std::stod(v);
    }
    ADD_FAILURE() << "no column " << col;
    return 0.0;
  };
  EXPECT_LT(value(top, "unbalanced_force_ratio"), 1e-3);
  EXPECT_LT(value(staged, "unbalanced_force_ratio"), 1e-3);
  EXPECT_GT(value(top, "energy_gravity_potential_J"), 0.0);
  EXPECT_EQ(value(staged, "energy_gravity_potential_J"), value(top, "energy_gravity_potential_J"));
  EXPECT_EQ(value(staged, "unbalanced_force_ratio"), value(top, "unbalanced_force_ratio"));
}

// A run file says how its run ended, in words apart: `finished` (every stage, or the stop
// condition, reached), `interrupted` (Ctrl-C), `stopped` (a stage's max_steps without its
// condition, with the reason); `demla dem info` shows it with the table of stages (text and
// --json), and the exported series has the stage of each row.
TEST(StagesCli, OutcomeSaysFinishedInterruptedOrStoppedAndInfoListsTheStages) {
  const fs::path dir = demla::test::scratch_dir("stages_cli", "outcome");
  const std::string base = demla::test::slurp(demla::test::data_path("scenes/staged_settle_bond.toml"));
  std::ofstream(dir / "done.toml") << base;
  std::ofstream(dir / "capped.toml") << replaced(base, "max_steps = 100000", "max_steps = 300");
  // Stage 3 (the bed at rest, weathered) made long enough for a Ctrl-C to land inside it.
  std::ofstream(dir / "long.toml") << replaced(base, "scale_cohesion = 0.01\n[stages.until]\nsteps = 1000",
                                               "scale_cohesion = 0.01\n[stages.until]\nsteps = 500000000");
  ASSERT_EQ(demla::test::run_demla({"dem", "run", (dir / "done.toml").string(), "--out", (dir / "d").string()}).code, 0);
  ASSERT_EQ(demla::test::run_demla({"dem", "run", (dir / "capped.toml").string(), "--out", (dir / "c").string()}).code, 1);
  const auto l = demla::test::run_demla({"dem", "run", (dir / "long.toml").string(), "--out", (dir / "l").string()},
                                        {"/usr/bin/timeout", "--preserve-status", "-s", "INT", "4"});
  EXPECT_EQ(l.code, 130) << l.err;

  const RunFileSummary done = summarize_run_file(dir / "d" / "done.h5");
  const RunFileSummary capped = summarize_run_file(dir / "c" / "capped.h5");
  const RunFileSummary cut = summarize_run_file(dir / "l" / "long.h5");
  EXPECT_EQ(done.outcome, "finished");
  EXPECT_EQ(capped.outcome, "stopped");
  EXPECT_NE(capped.message.find("max_steps = 300"), std::string::npos) << capped.message;
  EXPECT_EQ(cut.outcome, "interrupted");
  ASSERT_EQ(done.stages.size(), 4u);
  EXPECT_EQ(done.stages[0].status, "equilibrium");
  ASSERT_EQ(capped.stages.size(), 1u);
  EXPECT_EQ(capped.stages[0].status, "max_steps_reached");

  const auto info = demla::test::run_demla({"dem", "info", (dir / "d" / "done.h5").string()});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("status:      finished"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("withdraw right wall"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("monitor_crossed"), std::string::npos) << info.out;
  const auto cut_info = demla::test::run_demla({"dem", "info", (dir / "l" / "long.h5").string()});
  EXPECT_NE(cut_info.out.find("status:      interrupted"), std::string::npos) << cut_info.out;
  const auto js = demla::test::run_demla({"dem", "info", (dir / "d" / "done.h5").string(), "--json"});
  ASSERT_EQ(js.code, 0) << js.err;
  EXPECT_NE(js.out.find("\"outcome\": \"finished\""), std::string::npos) << js.out;
  EXPECT_NE(js.out.find("\"stages\": ["), std::string::npos) << js.out;
  EXPECT_NE(js.out.find("\"name\": \"bond\""), std::string::npos) << js.out;

  const auto csv = demla::test::run_demla({"dem", "export", (dir / "d" / "done.h5").string(), "--series", "-"});
  ASSERT_EQ(csv.code, 0) << csv.err;
  const std::string header = csv.out.substr(0, csv.out.find('\n'));
  EXPECT_NE(header.find(",stage"), std::string::npos) << header;
}
