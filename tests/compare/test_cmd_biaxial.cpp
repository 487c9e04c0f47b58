// `demla biaxial` (compare/app/cmd_biaxial.cpp), run as the built binary on a small specimen
// (0.06 m side, about 100 discs) and a short loading: its JSON against a direct library call
// run_biaxial_test on the same spec (runs are deterministic: bit-equal numbers), --result
// written atomically and equal to the printed JSON, the --out files, bad input (exit 2 naming
// the option), and a 2-thread run equal to a 1-thread run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/process.hpp"
#include "demla/experiments/biaxial.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using demla::test::run_demla;
using demla::test::slurp;
using demla::test::words;
using nlohmann::json;

const std::string kSmall = "biaxial --side-m 0.06 --ed-max 0.01 --tan-phi-mu 0.5 --rate-per-s 0.5";

// The JSON without the one field that differs run to run.
json without_time(json j) {
  j.erase("wall_time_s");
  return j;
}

TEST(CmdBiaxial, JsonEqualsADirectLibraryCallOnTheSameSpec) {
  const auto r = run_demla(words(kSmall + " --c-mu-N-per-m 20 --bond-model FF --p-kPa 80 --seed 3 --json"));
  ASSERT_EQ(r.code, 0) << r.err;
  // The option's old name (--cohesion-N, read until the next version) gives the same test, with
  // a note on stderr.
  const auto old = run_demla(words(kSmall + " --cohesion-N 20 --bond-model FF --p-kPa 80 --seed 3 --json"));
  ASSERT_EQ(old.code, 0) << old.err;
  EXPECT_NE(old.err.find("note: --cohesion-N is now --c-mu-N-per-m"), std::string::npos) << old.err;
  json a = json::parse(r.out), b = json::parse(old.out);
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a, b);
  const json j = json::parse(r.out);

  demla::dem::BiaxialSpec spec;
  spec.box_side_m = 0.06;
  spec.ed_max = 0.01;
  spec.tan_phi_mu = 0.5;
  spec.confining_pressure_Pa = 80e3;
  spec.axial_strain_rate_per_s = 0.5;
  spec.seed = 3;
  spec.bonds = demla::dem::Bonds{demla::dem::BondModel::FF, 20.0, false};
  const demla::dem::BiaxialTest t = demla::dem::run_biaxial_test(spec);
  ASSERT_TRUE(t.isotropic.reached);
  ASSERT_TRUE(t.loading.reached_ed_max);
  const auto& l = t.loading;

  EXPECT_EQ(j["micro"]["tan_phi_mu"].get<double>(), 0.5);
  EXPECT_EQ(j["micro"]["c_mu_N_per_m"].get<double>(), 20.0);
  EXPECT_EQ(j["micro"]["bond_model"], "FF");
  EXPECT_EQ(j["micro"]["p_kPa"].get<double>(), 80.0);
  EXPECT_EQ(j["specimen"]["discs"].get<std::uint32_t>(), t.generation.discs);
  EXPECT_EQ(j["specimen"]["porosity"].get<double>(), t.generation.porosity);
  EXPECT_EQ(j["specimen"]["seed"].get<std::uint64_t>(), 3u);  // the generation's, not the discs'
  EXPECT_EQ(j["specimen"]["r_min_m"].get<double>(), 1.5e-3);
  EXPECT_EQ(j["specimen"]["r_max_m"].get<double>(), 4.5e-3);
  EXPECT_EQ(j["specimen"]["side_m"].get<double>(), 0.06);
  EXPECT_EQ(j["isotropic"]["steps"].get<std::uint64_t>(), t.isotropic.steps);
  EXPECT_EQ(j["loading"]["steps"].get<std::uint64_t>(), l.steps);
  EXPECT_EQ(j["loading"]["records"].get<std::size_t>(), l.series.size());
  EXPECT_EQ(j["loading"]["bonds_formed"].get<std::uint32_t>(), l.bonds_formed);
  EXPECT_GT(l.bonds_formed, 0u);
  EXPECT_EQ(j["steps"].get<std::uint64_t>(), t.generation.steps + t.isotropic.steps + l.steps);
  // Bit-equal: the JSON's shortest round-trip text reads back the same double.
  EXPECT_EQ(j["failure"]["s_kPa"].get<double>(), l.peak.s_Pa / 1e3);
  EXPECT_EQ(j["failure"]["t_kPa"].get<double>(), l.peak.t_Pa / 1e3);
  EXPECT_EQ(j["failure"]["ed"].get<double>(), l.peak.ed);
  EXPECT_EQ(j["failure"]["ev"].get<double>(), l.peak.ev);
  EXPECT_EQ(j["failure"]["phi_deg"].get<double>(), l.phi_deg);
  EXPECT_EQ(j["failure"]["peak_at_end"].get<bool>(), l.peak_at_end);
  const auto& q = l.quasi_static;
  EXPECT_EQ(j["quasi_static"]["inertial_number_max"].get<double>(), q.max_inertial_number);
  EXPECT_EQ(j["quasi_static"]["limit"].get<double>(), spec.max_inertial_number);
  EXPECT_EQ(j["quasi_static"]["unbalanced_force_ratio_mean"].get<double>(), q.mean_unbalanced_ratio);
  EXPECT_EQ(j["quasi_static"]["wall_difference_x"].get<double>(), q.mean_sx_difference_rel);
  EXPECT_EQ(j["quasi_static"]["wall_difference_y"].get<double>(), q.mean_sy_difference_rel);
  EXPECT_EQ(j["quasi_static"]["passed"].get<bool>(), q.ok());
  EXPECT_GE(j["wall_time_s"].get<double>(), 0.0);
  // phi = asin(t / s) at the peak, in degrees (independent of the library's own figure).
  EXPECT_NEAR(j["failure"]["phi_deg"].get<double>(),
              std::asin(l.peak.t_Pa / l.peak.s_Pa) * 180.0 / 3.141592653589793, 1e-9);
}

TEST(CmdBiaxial, ResultFileIsWrittenAtomicallyAndEqualsTheJson) {
  const fs::path dir = demla::test::scratch_dir("cmd_biaxial", "result");
  const fs::path file = dir / "r.json";
  { std::ofstream(file.string() + ".tmp") << "stale partial"; }
  const auto r = run_demla(words(kSmall + " --json --result " + file.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(file));
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
  EXPECT_EQ(slurp(file), r.out);
  EXPECT_EQ(json::parse(slurp(file))["command"], "biaxial");
  // Without --json: the table on stdout, the same JSON in the file (but for the wall time).
  const auto table = run_demla(words(kSmall + " --result " + file.string()));
  ASSERT_EQ(table.code, 0) << table.err;
  EXPECT_NE(table.out.find("phi = asin(t/s)"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("quasi-static: I max"), std::string::npos) << table.out;
  EXPECT_EQ(without_time(json::parse(slurp(file))), without_time(json::parse(r.out)));
}

TEST(CmdBiaxial, OutFolderHoldsJsonSeriesAndFigures) {
  const fs::path dir = demla::test::scratch_dir("cmd_biaxial", "out");
  { std::ofstream(dir / "biaxial_t_ed.png") << "stale figure"; }
  { std::ofstream(dir / "other.txt") << "not ours"; }
  const auto r = run_demla(words(kSmall + " --json --out " + dir.string()));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(json::parse(slurp(dir / "biaxial.json")), j);
  std::ifstream csv(dir / "series.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "step,time_s,ed,ev,s_kPa,t_kPa,sx_kPa,sy_kPa,inertial_number,unbalanced_force_ratio,bonds_intact,"
            "bonds_broken_tension,bonds_broken_shear,max_overlap_over_diameter");
  std::size_t rows = 0;
  double last_ed = -1.0;
  for (std::string line; std::getline(csv, line);) {
    ++rows;
    last_ed = std::stod(line.substr(line.find(',', line.find(',') + 1) + 1));
  }
  EXPECT_EQ(rows, j["loading"]["records"].get<std::size_t>());
  EXPECT_GE(last_ed, 0.01);
  EXPECT_TRUE(fs::exists(dir / "other.txt"));
  if (demla::compare::find_program("gnuplot")) {
    for (const char* f : {"biaxial_t_ed.png", "biaxial_ev_ed.png"}) EXPECT_EQ(slurp(dir / f).substr(1, 3), "PNG") << f;
    for (const char* f : {"biaxial_t_ed.svg", "biaxial_ev_ed.svg"})
      EXPECT_NE(slurp(dir / f).find("<svg"), std::string::npos) << f;
    EXPECT_EQ(r.err.find("gnuplot not found"), std::string::npos) << r.err;
  } else {
    EXPECT_FALSE(fs::exists(dir / "biaxial_t_ed.png"));  // the stale one was removed
    EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos) << r.err;
  }
}

TEST(CmdBiaxial, BadOptionsExit2NamingTheOption) {
  const fs::path dir = demla::test::scratch_dir("cmd_biaxial", "bad");
  { std::ofstream(dir / "a_file") << "x"; }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"biaxial --ed-max 0", "--ed-max"},
      {"biaxial --p-kPa -5", "--p-kPa"},
      {"biaxial --rate-per-s nan", "--rate-per-s"},
      {"biaxial --tan-phi-mu -0.1", "--tan-phi-mu"},
      {"biaxial --c-mu-N-per-m -1", "--c-mu-N-per-m"},
      {"biaxial --bond-model XY", "--bond-model"},
      {"biaxial --c-mu-N-per-m 5 --bond-model none", "--c-mu-N-per-m"},
      {"biaxial --cohesion-N 5 --c-mu-N-per-m 5", "--cohesion-N"},  // the old name and the new
      {"biaxial --threads 0", "--threads"},
      {"biaxial --seed -1", "--seed"},
      {"biaxial --side-m 0", "--side-m"},
      {"biaxial --side-m 0.06 --out " + (dir / "a_file").string(), "--out"},
      {"biaxial --side-m 0.06 --result " + (dir / "no_such_dir" / "r.json").string(), "--result"},
  };
  for (const auto& [line, option] : cases) {
    const auto r = run_demla(words(line));
    EXPECT_EQ(r.code, 2) << line << ": " << r.err;
    EXPECT_NE(r.err.find(option), std::string::npos) << line << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << line << ": " << r.out;
  }
}

// The preset and the same scene as a file take one code path: `demla biaxial SCENE.toml` on
// the preset of kSmall written out (scene_to_toml) prints the JSON of the options form, bit
// for bit (the peak t included) but for the wall time.
TEST(CmdBiaxial, SceneFileGivesTheSameResultAsTheOptions) {
  const fs::path dir = demla::test::scratch_dir("cmd_biaxial", "scene");
  demla::dem::BiaxialSpec spec;
  spec.box_side_m = 0.06;
  spec.ed_max = 0.01;
  spec.tan_phi_mu = 0.5;
  spec.axial_strain_rate_per_s = 0.5;
  spec.bonds = demla::dem::Bonds{demla::dem::BondModel::DF, 20.0, false};
  const fs::path file = dir / "small_biaxial.toml";
  demla::dem::save_scene(file, demla::dem::biaxial_scene(spec));
  const auto opts = run_demla(words(kSmall + " --c-mu-N-per-m 20 --json"));
  const auto scene = run_demla(words("biaxial " + file.string() + " --json"));
  ASSERT_EQ(opts.code, 0) << opts.err;
  ASSERT_EQ(scene.code, 0) << scene.err;
  const json a = json::parse(opts.out), b = json::parse(scene.out);
  EXPECT_EQ(a["failure"]["t_kPa"].get<double>(), b["failure"]["t_kPa"].get<double>());
  EXPECT_EQ(without_time(a), without_time(b));
  EXPECT_EQ(b["micro"]["bond_model"], "DF");
  EXPECT_EQ(b["loading"]["rate_per_s"].get<double>(), 0.5);
  EXPECT_EQ(b["loading"]["ed_max"].get<double>(), 0.01);
  // --threads overrides the file's; the result stays the same.
  const auto two = run_demla(words("biaxial " + file.string() + " --json --threads 2"));
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(without_time(json::parse(two.out)), without_time(b));
}

// With a scene file the options that describe the test are refused (the file gives them);
// a missing file, a scene that is no biaxial box, are bad input.
TEST(CmdBiaxial, SceneFileRefusesPresetOptionsAndNonBiaxialScenes) {
  const std::string data = DEMLA_SOURCE_DIR "/data/scenes/";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"biaxial " + data + "biaxial.toml --tan-phi-mu 0.3", "--tan-phi-mu"},
      {"biaxial " + data + "biaxial.toml --side-m 0.1", "--side-m"},
      {"biaxial " + data + "biaxial.toml --c-mu-N-per-m 5", "--c-mu-N-per-m"},
      {"biaxial /no/such/scene.toml", "SCENE"},
      {"biaxial " + data + "settling_bed.toml", "not a biaxial scene"},
      {"biaxial " + data + "biaxial_specimen.toml", "not a biaxial scene"},
  };
  for (const auto& [line, what] : cases) {
    const auto r = run_demla(words(line));
    EXPECT_EQ(r.code, 2) << line << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << line << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << line << ": " << r.out;
  }
}

// A scene file's dt_s above the critical step (found once the discs exist) is bad input that
// names the file, line and column of the key, as --dt-s names the option.
TEST(CmdBiaxial, SceneFileDtAboveTheCriticalStepNamesTheKeysLine) {
  std::string text = slurp(DEMLA_SOURCE_DIR "/data/scenes/biaxial.toml");
  const std::size_t at = text.find("\n[damping]\n");
  ASSERT_NE(at, std::string::npos);
  text.insert(at + 1, "[time_step]\ndt_s = 1.0e-3\n\n");
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + at + 1, '\n')) + 1;
  const fs::path dir = demla::test::scratch_dir("cmd_biaxial", "scene_dt");
  std::ofstream(dir / "dt.toml") << text;
  const auto r = run_demla({"biaxial", (dir / "dt.toml").string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find((dir / "dt.toml").string() + ":" + std::to_string(line) + ":8: key 'time_step.dt_s': value 0.001 s is above the critical time step"),
            std::string::npos)
      << r.err;
}

TEST(CmdBiaxial, TwoThreadsGiveTheSameResultAsOne) {
  const auto one = run_demla(words(kSmall + " --c-mu-N-per-m 20 --json --threads 1"));
  const auto two = run_demla(words(kSmall + " --c-mu-N-per-m 20 --json --threads 2"));
  ASSERT_EQ(one.code, 0) << one.err;
  ASSERT_EQ(two.code, 0) << two.err;
  EXPECT_EQ(without_time(json::parse(one.out)), without_time(json::parse(two.out)));
}

}  // namespace
