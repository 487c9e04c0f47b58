// Run files read back (dem/src/run_file.cpp): the summary holds what the run wrote (status,
// snapshots, checkpoints, series rows), the CSV export has every monitor column with the
// values the run recorded, and a file that is not a run file is refused. Also through
// `demla dem info` / `demla dem export`.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "demla/dem/monitors.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/run_file.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/step.hpp"
#include "demla/text/number.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

namespace demla::dem {
namespace {

namespace fs = std::filesystem;

const char* kPile = R"(name = "pile"
[material]
stiffness_kN_per_m = 1.0e3
[gravity]
acceleration_m_per_s2 = [0.0, -9.81]
[damping]
alpha = 0.1
[particles]
x_m = [0.01, 0.02, 0.03]
y_m = [0.004, 0.004, 0.012]
radius_m = [0.004, 0.004, 0.004]
[output]
snapshot_fields = ["x_m", "y_m", "radius_m"]
snapshot_every_steps = 400
series_every_steps = 100
checkpoint_every_steps = 800
[stop]
end_step = 1600
[[walls]]
name = "floor"
p0_m = [0.0, 0.0]
p1_m = [0.04, 0.0]
)";

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

fs::path write_run(const fs::path& dir, State& state, Monitors& last) {
  const Scene scene = parse_scene(kPile, "pile.toml");
  state = make_state(scene);
  RunOutput out(dir / "pile.h5", scene);
  out.observe(state);
  const RunResult r = run(scene, state, scene.stop, out.observer());
  out.finish(state, r);
  last = compute_monitors(scene, state);
  return out.path();
}

TEST(RunFile, SummaryAndSeriesAreWhatTheRunWrote) {
  const fs::path dir = demla::test::scratch_dir("run_file", "summary");
  State state;
  Monitors last;
  const fs::path file = write_run(dir, state, last);
  const RunFileSummary s = summarize_run_file(file);
  EXPECT_EQ(s.format, "demla-dem-run");
  EXPECT_EQ(s.scene_name, "pile");
  EXPECT_EQ(s.status, "reached_end_step");
  EXPECT_EQ(s.snapshots, (std::vector<std::uint64_t>{0, 400, 800, 1200, 1600}));
  EXPECT_EQ(s.checkpoints, list_checkpoints(file));
  EXPECT_EQ(s.series_rows, 17u);  // steps 0, 100, ..., 1600
  EXPECT_FALSE(s.has_failure_state);
  EXPECT_GT(s.scene_keys, 10u);

  std::ostringstream csv;
  EXPECT_EQ(export_series_csv(file, csv), 17u);
  const auto rows = csv_rows(csv.str());
  ASSERT_EQ(rows.size(), 18u);
  const auto& header = rows[0];
  ASSERT_GE(header.size(), 3u);
  EXPECT_EQ(header[0], "step");
  EXPECT_EQ(header[1], "time_s");
  auto col = [&](const std::string& name) {
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c] == name) return c;
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(rows[r].size(), header.size());
    EXPECT_EQ(rows[r][0], std::to_string(100 * (r - 1)));
  }
  // The last row holds the final state's monitors, bit for bit (shortest round-trip text).
  const auto& end = rows.back();
  EXPECT_EQ(end[col("particles")], "3");
  EXPECT_EQ(end[col("kinetic_energy_J")], text::number(last.kinetic_energy_J));
  EXPECT_EQ(end[col("wall_stress_Pa[floor]")], text::number(last.wall_stress_Pa[0]));
  EXPECT_EQ(std::stod(end[col("time_s")]), state.time_s);
}

TEST(RunFile, NotARunFileIsRefused) {
  const fs::path dir = demla::test::scratch_dir("run_file", "refused");
  std::ofstream(dir / "x.h5") << "not hdf5\n";
  EXPECT_ANY_THROW(summarize_run_file(dir / "x.h5"));
  EXPECT_ANY_THROW(summarize_run_file(dir / "absent.h5"));
}

TEST(RunFile, InfoAndExportCommands) {
  const fs::path dir = demla::test::scratch_dir("run_file", "cli");
  State state;
  Monitors last;
  const fs::path file = write_run(dir, state, last);
  const auto info = demla::test::run_demla({"dem", "info", file.string()});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("status:      finished"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("(run status reached_end_step)"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("checkpoints: "), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("17 rows"), std::string::npos) << info.out;
  const auto json = demla::test::run_demla({"dem", "info", file.string(), "--json"});
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_NE(json.out.find("\"series_rows\": 17"), std::string::npos) << json.out;
  const auto ex = demla::test::run_demla({"dem", "export", file.string(), "--series", (dir / "s.csv").string()});
  ASSERT_EQ(ex.code, 0) << ex.err;
  std::ostringstream direct;
  export_series_csv(file, direct);
  EXPECT_EQ(demla::test::slurp(dir / "s.csv"), direct.str());
  std::ofstream(dir / "bad.h5") << "x\n";
  const auto bad = demla::test::run_demla({"dem", "info", (dir / "bad.h5").string()});
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.err.rfind("demla: error: ", 0), 0u) << bad.err;
}

}  // namespace
}  // namespace demla::dem
