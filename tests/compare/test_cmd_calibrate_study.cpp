// `demla calibrate --study NAME` (the studies of dem/experiments/calibration_studies.hpp) and
// the options of `demla biaxial` it uses (--k-kN-per-m, --free-rotation, --dt-s, --series,
// --snapshot-at-peak), run as the built binary on tiny specimens (0.05 m side, about 70
// discs, ed up to 0.01): the job lists the studies emit; the analyses against hand-computed
// values on synthetic results (--collect); a real bond-models study with its figure-11
// snapshot, rerun from the cache; frictionless locked against free rotation (bit-identical:
// no tangential force, no torque).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/process.hpp"
#include "demla/experiments/biaxial_record.hpp"
#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using demla::test::run_demla;
using demla::test::slurp;
using nlohmann::json;

const std::vector<std::string> kTiny = {"--side-m", "0.05", "--ed-max", "0.01"};

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// The single-quoted words of one jobs.txt line (write_job_list quotes every argument).
std::vector<std::string> quoted_words(const std::string& line) {
  std::vector<std::string> w;
  std::string cur;
  bool in = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (!in && c == '\'') {
      in = true;
      cur.clear();
    } else if (in && c == '\'') {
      if (line.compare(k, 4, "'\\''") == 0) {
        cur += '\'';
        k += 3;
      } else {
        in = false;
        w.push_back(cur);
      }
    } else if (in) {
      cur += c;
    }
  }
  return w;
}

// One emitted job: its options (after "biaxial") and output files.
struct EmittedJob {
  std::map<std::string, std::string> opt;  // "--p-kPa" -> "500"; flags -> ""
  fs::path result, series, snapshot;
};

std::vector<EmittedJob> read_jobs(const fs::path& jobs_txt) {
  std::vector<EmittedJob> jobs;
  std::istringstream in(slurp(jobs_txt));
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> w = quoted_words(line);
    EmittedJob j;
    std::size_t k = 0;
    while (k < w.size() && w[k] != "biaxial") ++k;
    for (++k; k < w.size(); ++k) {
      const std::string& o = w[k];
      const bool has_value = k + 1 < w.size() && w[k + 1].rfind("--", 0) != 0;
      const std::string v = has_value ? w[k + 1] : "";
      if (o == "--result") j.result = v;
      else if (o == "--series") j.series = v;
      else if (o == "--snapshot-at-peak") j.snapshot = v;
      else j.opt[o] = v;
      if (has_value) ++k;
    }
    jobs.push_back(j);
  }
  return jobs;
}

TEST(CmdCalibrateStudy, EachStudyEmitsItsJobs) {
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "emit");
  const std::map<std::string, std::size_t> expected = {{"stiffness", 4}, {"kp", 4},   {"bond-models", 4},
                                                       {"rotation", 22}, {"rate", 9}, {"size", 8},
                                                       {"friction-stiffness", 45}};
  for (const auto& [name, n] : expected) {
    const auto r = run_demla({"calibrate", "--study", name, "--emit-jobs", (dir / name).string()});
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    const std::vector<EmittedJob> jobs = read_jobs(dir / name / "jobs.txt");
    ASSERT_EQ(jobs.size(), n) << name;
    for (const EmittedJob& j : jobs) {
      EXPECT_EQ(j.result.parent_path(), dir / name / "results") << name;
      EXPECT_FALSE(j.series.empty()) << name;  // every analysis reads the series
    }
  }
  // The stiffness study: Table I's four k at p = 500 kPa, tan 0.2, unbonded.
  const std::vector<EmittedJob> k = read_jobs(dir / "stiffness" / "jobs.txt");
  std::vector<double> ks;
  for (const EmittedJob& j : k) {
    ks.push_back(std::stod(j.opt.at("--k-kN-per-m")));
    EXPECT_EQ(j.opt.at("--p-kPa"), "500");
    EXPECT_EQ(j.opt.at("--tan-phi-mu"), "0.2");
    EXPECT_EQ(j.opt.at("--bond-model"), "none");
  }
  EXPECT_EQ(ks, (std::vector<double>{5e3, 5e4, 5e5, 5e6}));
  // Bond models: DD, DF, FF at c_mu = 100 N and unbonded; DF (figure 11) and DD (the
  // fixed-network estimate) write the snapshot.
  std::vector<std::string> snapshots;
  for (const EmittedJob& j : read_jobs(dir / "bond-models" / "jobs.txt")) {
    if (j.opt.at("--bond-model") != "none") {
      EXPECT_EQ(j.opt.at("--c-mu-N-per-m"), "100");
    }
    if (!j.snapshot.empty()) snapshots.push_back(j.opt.at("--bond-model"));
  }
  EXPECT_EQ(snapshots, (std::vector<std::string>{"DD", "DF"}));
  // Rotation: every locked test has its free twin with the same options otherwise.
  const std::vector<EmittedJob> rot = read_jobs(dir / "rotation" / "jobs.txt");
  for (std::size_t i = 0; i + 1 < 20; i += 2) {
    EXPECT_EQ(rot[i].opt.count("--free-rotation"), 0u);
    EXPECT_EQ(rot[i + 1].opt.count("--free-rotation"), 1u);
    auto twin = rot[i + 1].opt;
    twin.erase("--free-rotation");
    EXPECT_EQ(twin, rot[i].opt);
  }
  // The size study: sides L and 2L.
  const std::vector<EmittedJob> size = read_jobs(dir / "size" / "jobs.txt");
  EXPECT_EQ(std::stod(size.front().opt.at("--side-m")), 0.2);
  EXPECT_EQ(std::stod(size.back().opt.at("--side-m")), 0.4);
  // A study's options apply: the side (and 2x for the larger of the size study), ed_max.
  const auto r = run_demla(cat({"calibrate", "--study", "size", "--emit-jobs", (dir / "size_small").string()}, kTiny));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<EmittedJob> small = read_jobs(dir / "size_small" / "jobs.txt");
  EXPECT_EQ(std::stod(small.front().opt.at("--side-m")), 0.05);
  EXPECT_EQ(std::stod(small.back().opt.at("--side-m")), 0.1);
  EXPECT_EQ(std::stod(small.back().opt.at("--ed-max")), 0.01);
}

// A synthetic result and series for one emitted job (what demla biaxial writes, reduced to
// the fields the studies read): the peak at the last record.
void write_synthetic(const EmittedJob& j, double phi_deg, const std::vector<double>& ed, const std::vector<double>& t) {
  demla::dem::BiaxialRecord r;
  r.micro.p_kPa = std::stod(j.opt.at("--p-kPa"));
  r.specimen.discs = 100;
  r.failure.phi_deg = phi_deg;
  r.failure.t_kPa = t.back();
  r.failure.ed = ed.back();
  r.failure.peak_at_end = true;
  r.failure.peak_index = ed.size() - 1;
  r.quasi_static = {1e-4, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, true, "synthetic"};
  std::ofstream(j.result) << demla::dem::biaxial_record_text(r);
  std::ofstream s(j.series);
  s << "ed,ev,s_kPa,t_kPa,max_overlap_over_diameter,bonds_intact,bonds_broken_tension,bonds_broken_shear\n";
  for (std::size_t k = 0; k < ed.size(); ++k) s << ed[k] << ",0,0," << t[k] << ",0.01,0,0,0\n";
}

TEST(CmdCalibrateStudy, RateStudyReportsTheLargestChangePerHalving) {
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "rate");
  ASSERT_EQ(run_demla({"calibrate", "--study", "rate", "--emit-jobs", dir.string()}).code, 0);
  const std::vector<EmittedJob> jobs = read_jobs(dir / "jobs.txt");
  ASSERT_EQ(jobs.size(), 9u);
  // phi = 30 + 2 rate + 0.1 tan: per set the halvings change phi by 2 (0.2 - 0.1) = 0.2 and
  // 2 (0.1 - 0.05) = 0.1 deg; the largest is 0.2 (below 0.5: converged).
  for (const EmittedJob& j : jobs) {
    const double rate = std::stod(j.opt.at("--rate-per-s"));
    write_synthetic(j, 30 + 2 * rate + 0.1 * std::stod(j.opt.at("--tan-phi-mu")), {0.0, 0.1}, {0.0, 100.0});
  }
  const auto r = run_demla({"calibrate", "--study", "rate", "--collect", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["summary"]["max_phi_change_per_halving_deg"].get<double>(), 0.2, 1e-12);
  EXPECT_TRUE(j["summary"]["converged"].get<bool>());
  EXPECT_EQ(j["summary"]["sets"].size(), 3u);
  EXPECT_FALSE(j.contains("jobs"));  // collected, nothing run
  EXPECT_EQ(json::parse(slurp(dir / "study.json"))["summary"], j["summary"]);
  // A missing result is an error naming it, not a study of fewer tests.
  fs::remove(jobs[4].result);
  const auto miss = run_demla({"calibrate", "--study", "rate", "--collect", dir.string()});
  EXPECT_EQ(miss.code, 1);
  EXPECT_NE(miss.err.find(jobs[4].result.filename().string()), std::string::npos) << miss.err;
}

TEST(CmdCalibrateStudy, KpStudyMeasuresTheDifferenceOfTheNormalisedCurves) {
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "kp");
  ASSERT_EQ(run_demla({"calibrate", "--study", "kp", "--emit-jobs", dir.string()}).code, 0);
  const std::vector<EmittedJob> jobs = read_jobs(dir / "jobs.txt");
  ASSERT_EQ(jobs.size(), 4u);
  // Curves t = p a ed with a = 10 (k/p = 1e3, first of each pair), 12 (its twin), 20, 20.5:
  // on ed in [0, 0.05] the t/p differences are largest at the end: 0.05 x 2 = 0.1 and
  // 0.05 x 0.5 = 0.025. The twin's records fall between the first's (interpolated).
  const double a[4] = {10.0, 12.0, 20.0, 20.5};
  for (std::size_t k = 0; k < 4; ++k) {
    const double p = std::stod(jobs[k].opt.at("--p-kPa"));
    std::vector<double> ed, t;
    const int n = k % 2 == 0 ? 11 : 8;
    for (int i = 0; i < n; ++i) {
      ed.push_back(0.05 * i / (n - 1));
      t.push_back(p * a[k] * ed.back());
    }
    write_synthetic(jobs[k], 20.0, ed, t);
  }
  const auto r = run_demla({"calibrate", "--study", "kp", "--collect", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  ASSERT_EQ(j["summary"]["pairs"].size(), 2u);
  EXPECT_NEAR(j["summary"]["pairs"][0]["max_t_over_p_difference"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(j["summary"]["pairs"][1]["max_t_over_p_difference"].get<double>(), 0.025, 1e-12);
  EXPECT_NEAR(j["summary"]["pairs"][0]["k_over_p"].get<double>(), 1000.0, 1e-9);
  EXPECT_NEAR(j["summary"]["pairs"][1]["k_over_p"].get<double>(), 100.0, 1e-9);
}

TEST(CmdCalibrateStudy, SizeStudyComparesTheMeansWithTheScatterOfTheSmaller) {
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "size");
  ASSERT_EQ(run_demla({"calibrate", "--study", "size", "--emit-jobs", dir.string()}).code, 0);
  const std::vector<EmittedJob> jobs = read_jobs(dir / "jobs.txt");
  ASSERT_EQ(jobs.size(), 8u);
  // Small: 30, 31, 32, 33 (mean 31.5, sd sqrt(5/3) = 1.291); large: 32 +- 0.1 (mean 32):
  // difference 0.5 <= 2 sd: agree.
  const double phi[8] = {30, 31, 32, 33, 31.9, 32.1, 31.9, 32.1};
  for (std::size_t k = 0; k < 8; ++k) write_synthetic(jobs[k], phi[k], {0.0, 0.1}, {0.0, 100.0});
  const auto r = run_demla({"calibrate", "--study", "size", "--collect", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["summary"]["difference_deg"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["summary"]["scatter_sd_deg"].get<double>(), std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_TRUE(j["summary"]["agree"].get<bool>());
}

// The friction-stiffness study on synthetic peaks: every test at s = 2p, t = s sin(phi) with phi
// a known law per k, so each set's envelope is phi with c = 0 and each k's law is recovered;
// its distance to the paper's 11.2 + 1.90 phi_mu at phi_mu = 2 and 17.79 deg (phi = 15, 45):
//   5e4: 10 + 1.4 mu   -> -2.2 at 2.0 (15 - 12.8), -8.9 at 17.79: not within 2 deg;
//   5e5: 11.7 + 1.9 mu -> +0.5 at both ends: within;
//   5e6: 9 + 2.4 mu    -> -1.2 and +6.7: not within.
TEST(CmdCalibrateStudy, FrictionStiffnessStudyFitsOneLawPerStiffness) {
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "friction_stiffness");
  ASSERT_EQ(run_demla({"calibrate", "--study", "friction-stiffness", "--emit-jobs", dir.string()}).code, 0);
  const std::vector<EmittedJob> jobs = read_jobs(dir / "jobs.txt");
  ASSERT_EQ(jobs.size(), 45u);
  const std::map<double, std::pair<double, double>> law = {{5e4, {10.0, 1.4}}, {5e5, {11.7, 1.9}}, {5e6, {9.0, 2.4}}};
  for (const EmittedJob& j : jobs) {
    EXPECT_EQ(j.opt.at("--bond-model"), "none");
    const double k = std::stod(j.opt.at("--k-kN-per-m")), tan = std::stod(j.opt.at("--tan-phi-mu"));
    const double p = std::stod(j.opt.at("--p-kPa"));
    const double mu = std::atan(tan) * 180.0 / std::numbers::pi;
    const double phi = law.at(k).first + law.at(k).second * mu;
    const double s = 2.0 * p, t = s * std::sin(phi * std::numbers::pi / 180.0);
    demla::dem::BiaxialRecord res;
    res.micro.p_kPa = p;
    res.micro.tan_phi_mu = tan;
    res.specimen.discs = 100;
    res.failure = {s, t, 0.05, 0.0, phi, false, 1, 0.0};
    res.quasi_static = {1e-4, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 0.0, true, "synthetic"};
    std::ofstream(j.result) << demla::dem::biaxial_record_text(res);
    std::ofstream series(j.series);
    series.precision(17);
    series << "ed,ev,s_kPa,t_kPa,max_overlap_over_diameter,bonds_intact,bonds_broken_tension,bonds_broken_shear\n"
           << "0,0,0,0,0,0,0,0\n0.05,0," << s << ',' << t << ',' << 1.0 / (p + k / 1e3) << ",0,0,0\n";
  }
  const auto r = run_demla({"calibrate", "--study", "friction-stiffness", "--collect", dir.string(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& laws = j["summary"]["laws"];
  ASSERT_EQ(laws.size(), 3u);
  const double lo = (15.0 - 11.2) / 1.9, hi = (45.0 - 11.2) / 1.9;
  for (const json& l : laws) {
    const double k = l["k_kN_per_m"].get<double>();
    const auto [k1, k2] = law.at(k);
    EXPECT_NEAR(l["K1_deg"].get<double>(), k1, 1e-9) << k;
    EXPECT_NEAR(l["K2"].get<double>(), k2, 1e-9) << k;
    EXPECT_NEAR(l["difference_at_phi15_deg"].get<double>(), k1 + k2 * lo - 15.0, 1e-9) << k;
    EXPECT_NEAR(l["difference_at_phi45_deg"].get<double>(), k1 + k2 * hi - 45.0, 1e-9) << k;
    EXPECT_EQ(l["within_2_deg"].get<bool>(), k == 5e5) << k;
    ASSERT_EQ(l["sets"].size(), 5u);
    for (const json& set : l["sets"]) {
      EXPECT_NEAR(set["cohesion_kPa"].get<double>(), 0.0, 1e-9);
      // The overlap of the set's p = 500 kPa test.
      EXPECT_NEAR(set["overlap_over_diameter_at_p_max"].get<double>(), 1.0 / (500.0 + k / 1e3), 1e-15);
    }
  }
}

TEST(CmdCalibrateStudy, BondModelsStudyOnATinySpecimenWithItsSnapshotAndCache) {
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "bond_models");
  const std::vector<std::string> args =
      cat({"calibrate", "--study", "bond-models", "--out", dir.string(), "--json", "--workers", "2"}, kTiny);
  const auto r = run_demla(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["jobs"]["done"].get<int>(), 4);
  ASSERT_EQ(j["tests"].size(), 4u);
  // The snapshot of the DF test: one disc row per disc, one bond row per bond formed, and its
  // counts those of the series at the peak.
  fs::path snapshot, dd_snapshot;
  json df, dd;
  for (const auto& e : fs::directory_iterator(dir / "results")) {
    if (!e.path().string().ends_with(".snapshot.csv")) continue;
    const json res = json::parse(slurp(fs::path(e.path().string().substr(0, e.path().string().size() - 13) + ".json")));
    if (res["micro"]["bond_model"] == "DF") {
      snapshot = e.path();
      df = res;
    } else if (res["micro"]["bond_model"] == "DD") {
      dd_snapshot = e.path();
      dd = res;
    }
  }
  ASSERT_FALSE(snapshot.empty());
  ASSERT_FALSE(dd_snapshot.empty());
  std::istringstream in(slurp(snapshot));
  std::string line;
  int discs = 0, bonds = 0, intact = 0, tension = 0, shear = 0;
  while (std::getline(in, line)) {
    if (line.rfind("disc,", 0) == 0) ++discs;
    if (line.rfind("bond,", 0) == 0) {
      ++bonds;
      intact += line.ends_with(",intact");
      tension += line.ends_with(",tension");
      shear += line.ends_with(",shear");
    }
  }
  EXPECT_EQ(discs, df["specimen"]["discs"].get<int>());
  EXPECT_EQ(bonds, df["loading"]["bonds_formed"].get<int>());
  EXPECT_GT(bonds, 50);
  EXPECT_EQ(intact + tension + shear, bonds);
  // The fixed-network estimate is DD's: its bonds, its peak beside it.
  const json fixed = j["summary"]["fixed_network"];
  EXPECT_EQ(fixed["bonds"].get<int>(), dd["loading"]["bonds_formed"].get<int>());
  EXPECT_EQ(fixed["discs"].get<int>(), dd["specimen"]["discs"].get<int>());
  EXPECT_DOUBLE_EQ(fixed["t_DD_kPa"].get<double>(), dd["failure"]["t_kPa"].get<double>());
  EXPECT_GT(fixed["t_estimate_kPa"].get<double>(), 0.0);
  const json fig11 = j["summary"]["figure11"];
  EXPECT_EQ(fig11["bonds_intact"].get<int>(), intact);
  EXPECT_EQ(fig11["bonds_broken_tension"].get<int>(), tension);
  EXPECT_EQ(fig11["bonds_broken_shear"].get<int>(), shear);
  // The snapshot is at the peak: its header's step is the peak record's (the table's broken
  // fraction at the peak agrees with it).
  const std::size_t peak = df["failure"]["peak_index"].get<std::size_t>();
  std::istringstream series(slurp(fs::path(snapshot.string().substr(0, snapshot.string().size() - 13) + ".series.csv")));
  std::getline(series, line);
  for (std::size_t k = 0; k <= peak; ++k) std::getline(series, line);
  const std::string step = line.substr(0, line.find(','));
  EXPECT_NE(slurp(snapshot).find("step " + step + ","), std::string::npos) << step;
  // The study's files.
  for (const char* f : {"study.txt", "study.json", "curve_0.dat", "fig11_discs.dat", "bond_models_t_ed.gp"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  if (demla::compare::find_program("gnuplot")) {
    for (const char* f : {"bond_models_t_ed.png", "bond_models_t_ed.svg", "bond_network_df_peak.png",
                          "bond_network_df_peak.svg"})
      EXPECT_GT(fs::file_size(dir / f), 1000u) << f;
  }
  // Rerun: every test cached, the same summary.
  const auto again = run_demla(args);
  ASSERT_EQ(again.code, 0) << again.err;
  const json j2 = json::parse(again.out);
  EXPECT_EQ(j2["jobs"]["cached"].get<int>(), 4);
  EXPECT_EQ(j2["jobs"]["done"].get<int>(), 0);
  EXPECT_EQ(j2["summary"], j["summary"]);
}

TEST(CmdCalibrateStudy, FrictionlessLockedAndFreeRotationAreBitIdenticalWithOneTimeStep) {
  // tan(phi_mu) = 0: no tangential force, so no torque: free rotation must change nothing once
  // both runs use the same time step (free rotation's critical one is smaller, step.hpp).
  const fs::path dir = demla::test::scratch_dir("calibrate_study", "rotation");
  const std::vector<std::string> base = {"biaxial", "--tan-phi-mu", "0", "--p-kPa", "100", "--dt-s", "1e-6",
                                         "--json", "--series"};
  const auto locked = run_demla(cat(cat(base, {(dir / "locked.csv").string()}), kTiny));
  const auto free = run_demla(cat(cat(base, {(dir / "free.csv").string(), "--free-rotation"}), kTiny));
  ASSERT_EQ(locked.code, 0) << locked.err;
  ASSERT_EQ(free.code, 0) << free.err;
  const json l = json::parse(locked.out), f = json::parse(free.out);
  EXPECT_FALSE(l["micro"]["free_rotation"].get<bool>());
  EXPECT_TRUE(f["micro"]["free_rotation"].get<bool>());
  EXPECT_EQ(l["failure"], f["failure"]);
  EXPECT_EQ(l["loading"]["steps"], f["loading"]["steps"]);
  EXPECT_EQ(slurp(dir / "locked.csv"), slurp(dir / "free.csv"));
  // With friction the rotation matters (the same specimen, another response).
  const std::vector<std::string> rub = {"biaxial", "--tan-phi-mu", "0.5", "--p-kPa", "100", "--dt-s", "1e-6", "--json"};
  const auto rl = run_demla(cat(rub, kTiny));
  const auto rf = run_demla(cat(cat(rub, {"--free-rotation"}), kTiny));
  ASSERT_EQ(rl.code, 0) << rl.err;
  ASSERT_EQ(rf.code, 0) << rf.err;
  EXPECT_EQ(json::parse(rl.out)["specimen"], json::parse(rf.out)["specimen"]);
  EXPECT_LT(json::parse(rf.out)["failure"]["t_kPa"].get<double>(), json::parse(rl.out)["failure"]["t_kPa"].get<double>());
}

TEST(CmdCalibrateStudy, BadInputIsRefused) {
  const auto unknown = run_demla({"calibrate", "--study", "stifness"});
  EXPECT_EQ(unknown.code, 2) << unknown.err;
  // A time step above the critical one: refused naming the option.
  const auto dt = run_demla(cat({"biaxial", "--dt-s", "1e-3"}, kTiny));
  EXPECT_EQ(dt.code, 2) << dt.err;
  EXPECT_NE(dt.err.find("--dt-s"), std::string::npos) << dt.err;
  const auto damp = run_demla(cat({"biaxial", "--damping", "1"}, kTiny));
  EXPECT_EQ(damp.code, 2) << damp.err;
}

}  // namespace
