// The staged-run driver (dem/experiments/src/driver.cpp) on the shipped staged scene
// (data/scenes/staged_settle_bond.toml, settled less far: settle to equilibrium, bond,
// weather, withdraw a wall to a monitor): the state it ends in is run_stages' bit for bit, with or without a run file,
// and the file records every stage and the outcome; an interrupt stops it as interrupted; a
// run stopped inside a stage and resumed from its file's checkpoint and stage records ends as
// the uninterrupted run bit for bit; its progress reports count the part of a stage done; a
// scene without stages ends as run() alone does.
#include "demla/experiments/driver.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "demla/dem/output.hpp"
#include "demla/dem/run_file.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/stages.hpp"
#include "demla/dem/step.hpp"
#include "demla_test/dem_fixtures.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::dem;

// Settled to a ratio of 1e-2 instead of the file's 1e-3: a quarter of the steps.
constexpr double kSettleRatio = 1.0e-2;
Scene staged_scene() {
  Scene s = load_scene(DEMLA_SOURCE_DIR "/data/scenes/staged_settle_bond.toml");
  s.stages.at(0).until.equilibrium.value().value = kSettleRatio;
  return s;
}

// The uninterrupted run, by run_stages alone.
State by_run_stages(const Scene& scene) {
  State s = make_state(scene);
  const std::vector<StageResult> r = run_stages(scene, s);
  EXPECT_EQ(r.size(), scene.stages.size());
  return s;
}

}  // namespace

TEST(Driver, StagedSceneEndsAsRunStagesBitForBitAndItsFileRecordsIt) {
  const Scene scene = staged_scene();
  const State reference = by_run_stages(scene);
  const fs::path dir = demla::test::scratch_dir("driver", "staged");
  // Without a file, and with one (whose series, snapshots and checkpoints the driver writes).
  State bare = make_state(scene);
  const DriverResult r0 = drive_run(scene, bare, {});
  EXPECT_TRUE(demla::test::states_bit_identical(bare, reference));
  EXPECT_EQ(r0.outcome, RunOutcome::finished);
  State filed = make_state(scene);
  DriverResult r1;
  {
    RunOutput out(dir / "run.h5", scene);
    DriverOptions o;
    o.output = &out;
    r1 = drive_run(scene, filed, o);
  }
  EXPECT_TRUE(demla::test::states_bit_identical(filed, reference));
  EXPECT_EQ(r1.outcome, RunOutcome::finished);
  ASSERT_EQ(r1.stages.size(), scene.stages.size());
  ASSERT_EQ(r1.records.size(), scene.stages.size());
  std::uint64_t steps = 0;
  for (const StageResult& s : r1.stages) steps += s.run.steps_run;
  EXPECT_EQ(r1.run.steps_run, steps);
  EXPECT_EQ(r1.run.message, stage_label(scene, 3) + ": " + to_string(r1.stages.back().status) + ": " +
                                r1.stages.back().reason);
  const RunFileSummary f = summarize_run_file(dir / "run.h5");
  EXPECT_EQ(f.outcome, "finished");
  EXPECT_EQ(f.message, r1.run.message);
  ASSERT_EQ(f.stages.size(), scene.stages.size());
  for (std::size_t k = 0; k < f.stages.size(); ++k) {
    EXPECT_EQ(f.stages[k].name, scene.stages[k].name);
    EXPECT_EQ(f.stages[k].start_step, r1.records[k].start_step);
    EXPECT_EQ(f.stages[k].end_step, r1.records[k].end_step);
    EXPECT_EQ(f.stages[k].status, r1.records[k].status);
  }
  Scene saved;
  EXPECT_TRUE(demla::test::states_bit_identical(load_checkpoint(dir / "run.h5", saved), reference));
}

// The interrupt is asked with each state handed over: raised at the 5th, the run stops there
// (inside the first stage, every_steps 100 apart), outcome interrupted in the result and the file.
TEST(Driver, InterruptStopsTheRunAsInterrupted) {
  const Scene scene = staged_scene();
  const fs::path dir = demla::test::scratch_dir("driver", "interrupt");
  State s = make_state(scene);
  DriverResult r;
  {
    RunOutput out(dir / "run.h5", scene);
    DriverOptions o;
    o.output = &out;
    int asked = 0;
    o.hooks.interrupted = [&asked] { return ++asked >= 5; };
    r = drive_run(scene, s, o);
  }
  EXPECT_EQ(r.outcome, RunOutcome::interrupted);
  EXPECT_EQ(s.step, 500u);
  ASSERT_EQ(r.stages.size(), 1u);
  EXPECT_EQ(r.stages[0].status, StageStatus::stopped_by_observer);
  EXPECT_EQ(r.run.status, RunStatus::stopped_by_observer);
  ASSERT_EQ(r.records.size(), 1u);  // the stage stopped, as its end records it
  EXPECT_EQ(r.records[0].status, "stopped_by_observer");
  EXPECT_EQ(r.records[0].end_step, 500u);
  EXPECT_EQ(summarize_run_file(dir / "run.h5").outcome, "interrupted");
  // A stop at a step (not an interrupt) is "stopped".
  State t = make_state(scene);
  DriverOptions o;
  o.stop_at_step = 250;
  EXPECT_EQ(drive_run(scene, t, o).outcome, RunOutcome::stopped);
  EXPECT_EQ(t.step, 300u);  // the first state handed over at or after it
}

// Stopped at step 1700, inside stage 2 ('bond', which started after the settling), then
// resumed from the file's last checkpoint with the cursor its stage records give: the run ends
// bit for bit as the uninterrupted one, and the resumed file holds every stage's record.
TEST(Driver, RunResumedInsideAStageEndsBitForBitAsTheUninterruptedOne) {
  const Scene scene = staged_scene();
  const State reference = by_run_stages(scene);
  const fs::path dir = demla::test::scratch_dir("driver", "resume");
  std::uint64_t bond_start = 0;
  {
    State s = make_state(scene);
    RunOutput out(dir / "first.h5", scene);
    DriverOptions o;
    o.output = &out;
    o.hooks.on_stage_start = [&](const State&, const StageCursor& c, const Stage&) {
      if (c.stage == 1) bond_start = c.start_step;
    };
    // Stop half-way through stage 2 (1000 steps); the file's last checkpoint is that state.
    o.hooks.on_state = [](const State& x, const StageCursor& c) {
      return !(c.stage == 1 && c.started && x.step >= c.start_step + 500);
    };
    const DriverResult r = drive_run(scene, s, o);
    ASSERT_EQ(r.outcome, RunOutcome::stopped);
    ASSERT_EQ(r.stages.back().stage, 1u);
  }
  ASSERT_GT(bond_start, 0u);
  Scene saved;
  State s = load_checkpoint(dir / "first.h5", saved);
  ASSERT_EQ(s.step, bond_start + 500);
  const std::vector<StageRecord> prior = read_stage_records(dir / "first.h5");
  DriverOptions o;
  o.from = stage_cursor_at(prior, s.step);
  ASSERT_EQ(o.from.stage, 1u);
  ASSERT_TRUE(o.from.started);
  o.prior = prior;
  DriverResult r;
  {
    RunOutput out(dir / "second.h5", scene);
    o.output = &out;
    r = drive_run(scene, s, o);
  }
  EXPECT_EQ(r.outcome, RunOutcome::finished);
  EXPECT_TRUE(demla::test::states_bit_identical(s, reference));
  const RunFileSummary f = summarize_run_file(dir / "second.h5");
  ASSERT_EQ(f.stages.size(), scene.stages.size());
  EXPECT_EQ(f.stages[0].end_step, prior[0].end_step);  // kept from the first file
  EXPECT_EQ(f.stages[1].start_step, bond_start);
  EXPECT_EQ(*f.stages[1].end_step, bond_start + 1000);
}

// Reports every state (progress_every_s 0): within stage 2 (1000 steps) the part done is the
// steps since its start over 1000 and the time left is known; the settling stage waits for
// the unbalanced-force ratio below its value; each stage ends with one final report.
TEST(Driver, ProgressReportsThePartOfAStageDoneAndWhatItWaitsFor) {
  const Scene scene = staged_scene();
  State s = make_state(scene);
  DriverOptions o;
  o.hooks.progress_every_s = 0.0;
  std::vector<std::uint64_t> start(scene.stages.size());
  std::vector<int> finals(scene.stages.size()), reports(scene.stages.size());
  o.hooks.on_stage_start = [&](const State&, const StageCursor& c, const Stage&) { start[c.stage] = c.start_step; };
  o.hooks.on_progress = [&](const State& x, const RunProgress& p) {
    ASSERT_LT(p.stage, scene.stages.size());
    EXPECT_EQ(p.stages, scene.stages.size());
    EXPECT_EQ(p.label, stage_label(scene, p.stage));
    if (p.final) {
      ++finals[p.stage];
      return;
    }
    ++reports[p.stage];
    if (p.stage == 0) {
      ASSERT_TRUE(p.unbalanced_target);
      EXPECT_EQ(*p.unbalanced_target, kSettleRatio);
      EXPECT_EQ(p.fraction, -1.0);
    }
    if (p.stage == 1) {
      EXPECT_DOUBLE_EQ(p.fraction, double(x.step - start[1]) / 1000.0);
      EXPECT_TRUE(p.eta_s);
      EXPECT_FALSE(p.unbalanced_target);
    }
  };
  EXPECT_EQ(drive_run(scene, s, o).outcome, RunOutcome::finished);
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    EXPECT_EQ(finals[k], 1) << k;
    EXPECT_GT(reports[k], 0) << k;
  }
}

// A scene without stages: one run() to its stop condition (given in the options here), with
// the same end state and result.
TEST(Driver, SceneWithoutStagesEndsAsRunDoes) {
  Scene scene = staged_scene();
  scene.stages.clear();
  const StopCondition stop = after_steps(State{}, 1500);
  State a = make_state(scene);
  const RunResult ra = run(scene, a, stop);
  State b = make_state(scene);
  DriverOptions o;
  o.stop = stop;
  const DriverResult rb = drive_run(scene, b, o);
  EXPECT_TRUE(demla::test::states_bit_identical(a, b));
  EXPECT_EQ(rb.run.status, ra.status);
  EXPECT_EQ(rb.run.steps_run, ra.steps_run);
  EXPECT_EQ(rb.outcome, RunOutcome::finished);
  EXPECT_TRUE(rb.stages.empty());
}

// A restart has nothing left to run when every stage ended, or a run without stages reached
// its end_step, its end_time_s or (by its file's status at that step) its stop monitor.
TEST(Driver, RestartWithNothingLeftSaysWhy) {
  const Scene staged = staged_scene();
  State s;
  s.step = 700;
  s.time_s = 0.25;
  s.dt_s = 1e-5;
  const fs::path none = demla::test::scratch_dir("driver", "restart") / "absent.h5";
  StageCursor c;
  c.stage = staged.stages.size() - 1;
  EXPECT_EQ(restart_nothing_left(staged, {}, s, c, none), "");
  c.stage = staged.stages.size();
  EXPECT_EQ(restart_nothing_left(staged, {}, s, c, none),
            "all " + std::to_string(staged.stages.size()) +
                " stages ended at step 700; add a stage to the scene to run longer (a restart runs the stages after "
                "the last one done)");

  Scene plain = staged;
  plain.stages.clear();
  StopCondition stop;
  stop.end_step = 701;
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, none), "");
  stop.end_step = 700;
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, none),
            "the run reached its end_step = 700 at step 700; give --steps N to run N steps more");
  stop.end_step.reset();
  stop.end_time_s = 0.25 + 0.5e-6 * s.dt_s;  // within 1e-6 of a step: reached
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, none).rfind("the run reached its end_time_s = ", 0), 0u);
  stop.end_time_s = 0.25 + 2e-6 * s.dt_s;
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, none), "");

  // The monitor: crossed at the step of the file's end; a checkpoint file alone says nothing.
  stop.end_time_s.reset();
  stop.monitor = MonitorStop{};
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, none), "");
  const fs::path file = none.parent_path() / "crossed.h5";
  {
    State start = make_state(plain);
    RunOutput out(file, plain);
    out.observe(start);
    RunResult r;
    r.status = RunStatus::monitor_crossed;
    out.finish(start, r);
    s.step = start.step;
  }
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, file),
            "its stop monitor crossed at step " + std::to_string(s.step) + "; give --steps N to run N steps more");
  s.step += 100;
  EXPECT_EQ(restart_nothing_left(plain, stop, s, {}, file), "");
}
