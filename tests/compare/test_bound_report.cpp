// `demla bound` as a library (bound_report.hpp): the angle and input rules name the input at
// fault; one slope's results are demla::la's own (sequence, factor of safety, critical
// height), computed here independently; the record, the CSV and its column list, the figure's
// data and the stderr lines; the chart's points, counts, files and table.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/compare/bound_report.hpp"
#include "demla/la/practice.hpp"
#include "demla/la/sequence.hpp"
#include "demla_test/files.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using demla::compare::BoundInputError;
using demla::compare::BoundInputs;
using demla::compare::BoundRun;
using demla::compare::BoundSolve;
using nlohmann::json;
namespace la = demla::la;

// The key and message of the BoundInputError f throws ("" and "" when it throws none).
template <class F>
std::pair<std::string, std::string> refusal(F&& f) {
  try {
    f();
  } catch (const BoundInputError& e) {
    return {e.key, e.what()};
  }
  return {"", ""};
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Blocks of a gnuplot data file: runs of number lines, separated by blank lines.
std::vector<std::size_t> block_sizes(const std::string& dat) {
  std::vector<std::size_t> sizes;
  bool in_block = false;
  for (const std::string& l : lines(dat)) {
    if (l.empty() || l[0] == '#') {
      in_block = false;
      continue;
    }
    if (!in_block) sizes.push_back(0);
    in_block = true;
    ++sizes.back();
  }
  return sizes;
}

BoundInputs paper_cliff(int failures) {
  BoundInputs in;
  in.phi_deg = 34.0;
  in.beta_deg = 90.0;
  in.height_m = 40.0;
  in.unit_weight_kN_m3 = 20.0;
  in.failures = failures;
  in.failures_given = true;
  return in;
}

TEST(BoundReport, AnglesAreANumberOrARangeAndTheirRefusalsNameTheKey) {
  using demla::compare::check_bound_angles;
  using demla::compare::parse_bound_angles;
  EXPECT_EQ(parse_bound_angles("34", "phi_deg", false), std::vector<double>{34.0});
  EXPECT_EQ(parse_bound_angles("10:40:10", "phi_deg", true), (std::vector<double>{10, 20, 30, 40}));
  EXPECT_EQ(parse_bound_angles("60:60:5", "beta_deg", true), std::vector<double>{60.0});
  // B that STEP does not reach exactly: the last value below it.
  EXPECT_EQ(parse_bound_angles("50:71:10", "beta_deg", true), (std::vector<double>{50, 60, 70}));
  const auto [k1, m1] = refusal([] { parse_bound_angles("10:40:10", "phi_deg", false); });
  EXPECT_EQ(k1, "phi_deg");
  EXPECT_NE(m1.find("needs --chart"), std::string::npos) << m1;
  const auto [k2, m2] = refusal([] { parse_bound_angles("abc", "beta_deg", true); });
  EXPECT_EQ(k2, "beta_deg");
  EXPECT_EQ(m2, "value 'abc' is not a finite number in (0, 90] (or A:B:STEP)");
  EXPECT_EQ(refusal([] { parse_bound_angles("10:40", "phi_deg", true); }).second, "value '10:40' is not A:B:STEP");
  EXPECT_NE(refusal([] { parse_bound_angles("40:10:5", "phi_deg", true); }).second.find("A <= B"), std::string::npos);
  EXPECT_NE(refusal([] { parse_bound_angles("0:80:0.001", "phi_deg", true); }).second.find("at most 10001"),
            std::string::npos);
  EXPECT_EQ(refusal([] { check_bound_angles({10, 95}, "phi_deg"); }),
            std::make_pair(std::string("phi_deg"), std::string("value 95 is not a finite number in [0, 90)")));
  EXPECT_EQ(refusal([] { check_bound_angles({0}, "beta_deg"); }).first, "beta_deg");
  EXPECT_EQ(refusal([] { check_bound_angles({0, 89.9}, "phi_deg"); }).first, "");
  EXPECT_EQ(refusal([] { check_bound_angles({90}, "beta_deg"); }).first, "");
}

TEST(BoundReport, InputRulesNameTheInputAtFault) {
  using demla::compare::check_bound_inputs;
  BoundInputs gentle;
  gentle.phi_deg = 30.0;
  gentle.beta_deg = 30.0;
  const auto [k1, m1] = refusal([&] { check_bound_inputs(gentle); });
  EXPECT_EQ(k1, "beta_deg");
  EXPECT_EQ(m1, "value 30 must be steeper than --phi-deg 30: in (30, 90]");
  // kh turns the body force by atan(kh): the face must be steeper than phi - atan(kh).
  gentle.kh = 0.1;
  gentle.beta_deg = 24.0;
  EXPECT_EQ(refusal([&] { check_bound_inputs(gentle); }).first, "beta_deg");
  gentle.beta_deg = 25.0;  // > 30 - atan(0.1) = 24.29 deg
  EXPECT_EQ(refusal([&] { check_bound_inputs(gentle); }).first, "");
  // kh above tan(phi): the level ground fails; refused but for a factor of safety.
  BoundInputs seismic;
  seismic.phi_deg = 5.0;
  seismic.kh = 0.1;  // tan(5 deg) = 0.0875
  const auto [k2, m2] = refusal([&] { check_bound_inputs(seismic); });
  EXPECT_EQ(k2, "kh");
  EXPECT_NE(m2.find("exceeds tan(phi) = 0.0874887"), std::string::npos) << m2;
  seismic.solve = BoundSolve::factor;
  seismic.cohesion_kPa = 10.0;
  seismic.height_m = 10.0;
  seismic.unit_weight_kN_m3 = 20.0;
  seismic.beta_deg = 3.0;  // any face, for a factor of safety
  EXPECT_EQ(refusal([&] { check_bound_inputs(seismic); }).first, "");
  // gamma H must be a normal number of Pa.
  BoundInputs tiny = paper_cliff(1);
  tiny.height_m = 1e-320;
  const auto [k3, m3] = refusal([&] { check_bound_inputs(tiny); });
  EXPECT_EQ(k3, "height_m");
  EXPECT_NE(m3.find("underflows"), std::string::npos) << m3;
  BoundInputs heavy = paper_cliff(1);
  heavy.unit_weight_kN_m3 = 1e306;
  EXPECT_EQ(refusal([&] { check_bound_inputs(heavy); }).first, "unit_weight_kN_m3");
  // What goes with what is solved for.
  BoundInputs factor = paper_cliff(1);
  factor.solve = BoundSolve::factor;
  factor.cohesion_kPa = 100.0;
  factor.height_m.reset();
  EXPECT_EQ(refusal([&] { check_bound_inputs(factor); }),
            std::make_pair(std::string("solve"), std::string("'factor' needs --height-m")));
  factor.cohesion_kPa.reset();
  EXPECT_EQ(refusal([&] { check_bound_inputs(factor); }).second, "'factor' needs --cohesion-kPa");
  BoundInputs height = paper_cliff(1);
  height.solve = BoundSolve::height;
  height.cohesion_kPa = 100.0;
  EXPECT_EQ(refusal([&] { check_bound_inputs(height); }).first, "height_m");
  BoundInputs cohesion = paper_cliff(1);
  cohesion.cohesion_kPa = 100.0;
  EXPECT_EQ(refusal([&] { check_bound_inputs(cohesion); }).first, "cohesion_kPa");
  EXPECT_EQ(refusal([] { check_bound_inputs(paper_cliff(3)); }).first, "");
}

TEST(BoundReport, SequenceAndItsRecordAreTheLimitAnalysisOfTheSameScene) {
  const BoundRun run = demla::compare::run_bound(paper_cliff(3));
  ASSERT_TRUE(run.ok()) << run.failure;
  ASSERT_TRUE(run.sequence);
  la::SequenceScene scene;
  scene.phi_deg = 34.0;
  scene.beta_deg = 90.0;
  scene.height_m = 40.0;
  scene.unit_weight_N_per_m3 = 20e3;
  scene.failures = 3;
  const la::SequenceResult direct = la::run_failure_sequence(scene);
  ASSERT_EQ(run.sequence->failures.size(), direct.failures.size());
  const json j = json::parse(demla::compare::bound_record_text(run));
  ASSERT_EQ(j["failures"].size(), 3u);
  for (std::size_t k = 0; k < direct.failures.size(); ++k) {
    const la::FailureRecord& f = direct.failures[k];
    EXPECT_EQ(run.sequence->failures[k].c_over_gammaH, f.c_over_gammaH);  // deterministic: the same search
    const json& fj = j["failures"][k];
    EXPECT_EQ(fj["c_over_gammaH"].get<double>(), f.c_over_gammaH);
    EXPECT_NEAR(fj["cohesion_kPa"].get<double>(), f.c_over_gammaH * 20.0 * 40.0, 1e-12 * 800.0);
    EXPECT_NEAR(fj["L_m"].get<double>(), f.L_over_H * 40.0, 1e-12 * 40.0);
    EXPECT_NEAR(fj["mechanism"]["r0_m"].get<double>(), fj["mechanism"]["r0_over_H"].get<double>() * 40.0, 1e-9);
    EXPECT_NEAR(fj["mechanism"]["theta0_deg"].get<double>(), f.mechanism.theta0_rad * 180.0 / std::numbers::pi, 1e-12);
  }
  EXPECT_EQ(j["command"], "bound");
  EXPECT_FALSE(j.contains("schema"));  // bound.json has none (no reader)
  EXPECT_EQ(j["inputs"]["failures_requested"], 3);
  EXPECT_EQ(j["stop_reason"], "completed");
  EXPECT_TRUE(j["unbounded_failure"].is_null());
  // The table: one row per failure, its c/(gamma H) as %11.6g.
  const std::string table = demla::compare::bound_table(run);
  char c1[32];
  std::snprintf(c1, sizeof c1, "%11.6g", direct.failures[0].c_over_gammaH);
  EXPECT_NE(table.find(std::string("    1  ") + c1), std::string::npos) << table;
  EXPECT_NE(table.find("H = 40 m, gamma = 20 kN/m3"), std::string::npos);
  EXPECT_EQ(demla::compare::bound_stop_note(run), "");  // completed
}

TEST(BoundReport, CsvHasOneRowPerFailureAndEveryColumnIsExplained) {
  const BoundRun run = demla::compare::run_bound(paper_cliff(2));
  ASSERT_TRUE(run.ok()) << run.failure;
  const std::vector<std::string> rows = lines(demla::compare::bound_csv(run));
  ASSERT_EQ(rows.size(), 3u);
  const std::vector<std::string> header = split(rows[0], ',');
  const std::string columns = demla::compare::bound_csv_columns();
  for (const std::string& h : header) EXPECT_NE(columns.find(h), std::string::npos) << "column " << h << " unexplained";
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::vector<std::string> cells = split(rows[k], ',');
    ASSERT_EQ(cells.size(), header.size()) << rows[k];
    const la::FailureRecord& f = run.sequence->failures[k - 1];
    EXPECT_EQ(std::stoi(cells[0]), f.index);
    EXPECT_NEAR(std::stod(cells[1]), f.c_over_gammaH, 1e-9 * f.c_over_gammaH);  // 10 significant digits
    EXPECT_NEAR(std::stod(cells[6]), f.cohesion_Pa / 1e3, 1e-9 * f.cohesion_Pa / 1e3);
    EXPECT_EQ(cells.back(), "finite");
  }
}

TEST(BoundReport, WithoutHeightTheRecordIsInUnitsOfH) {
  BoundInputs in;
  in.phi_deg = 20.0;
  const BoundRun run = demla::compare::run_bound(in);
  ASSERT_TRUE(run.ok()) << run.failure;
  EXPECT_EQ(run.scene.height_m, 1.0);
  const json j = json::parse(demla::compare::bound_record_text(run));
  EXPECT_TRUE(j["inputs"]["height_m"].is_null());
  EXPECT_FALSE(j["failures"][0].contains("cohesion_kPa"));
  EXPECT_FALSE(j["failures"][0]["mechanism"].contains("centre_m"));
  EXPECT_EQ(split(lines(demla::compare::bound_csv(run))[1], ',')[6], "");  // cohesion_kPa empty
}

TEST(BoundReport, FactorOfSafetyIsThePracticeLibrarysWithTheCohesionDrop) {
  BoundInputs in;
  in.phi_deg = 30.0;
  in.beta_deg = 60.0;
  in.cohesion_kPa = 20.0;
  in.height_m = 10.0;
  in.unit_weight_kN_m3 = 20.0;
  in.solve = BoundSolve::factor;
  const BoundRun run = demla::compare::run_bound(in);
  ASSERT_TRUE(run.ok()) << run.failure;
  la::SlopeInput slope;
  slope.phi_deg = 30.0;
  slope.beta_deg = 60.0;
  slope.height_m = 10.0;
  slope.unit_weight_N_per_m3 = 20e3;
  slope.cohesion_Pa = 20e3;
  const la::FactorOfSafetyResult direct = la::factor_of_safety(slope);
  ASSERT_TRUE(run.factor);
  EXPECT_EQ(run.factor->factor, direct.factor);
  const json j = json::parse(demla::compare::bound_record_text(run));
  EXPECT_EQ(j["factor_of_safety"].get<double>(), direct.factor);
  EXPECT_EQ(j["inputs"]["cohesion_kPa"].get<double>(), 20.0);
  const double crit_kPa = direct.critical_cohesion_Pa / 1e3;
  ASSERT_LT(crit_kPa, 20.0);  // it stands at its own cohesion
  EXPECT_NEAR(j["factor_of_safety_details"]["critical_cohesion_kPa"].get<double>(), crit_kPa, 1e-12);
  EXPECT_NEAR(j["factor_of_safety_details"]["cohesion_drop_to_first_failure_kPa"].get<double>(), 20.0 - crit_kPa, 1e-12);
  EXPECT_TRUE(j["factor_of_safety_details"]["cohesion_shortfall_kPa"].is_null());
  EXPECT_EQ(j["factor_of_safety_details"]["strengths"], direct.factor > 1.0 ? "reduced" : "increased");
  // The weathering sequence is computed (its first failure at the critical cohesion), shown
  // only when failures were asked for.
  ASSERT_TRUE(run.sequence);
  EXPECT_NEAR(run.sequence->failures[0].cohesion_Pa, direct.critical_cohesion_Pa, 1e-9 * direct.critical_cohesion_Pa);
  EXPECT_FALSE(run.shows_sequence());
  const std::string table = demla::compare::bound_table(run);
  char f[32];
  std::snprintf(f, sizeof f, "F = %.6f", direct.factor);
  EXPECT_NE(table.find(f), std::string::npos) << table;
  EXPECT_EQ(table.find("uniform weathering with strong erosion"), std::string::npos) << table;
  in.failures_given = true;
  EXPECT_NE(demla::compare::bound_table(demla::compare::run_bound(in)).find("uniform weathering with strong erosion"),
            std::string::npos);
}

TEST(BoundReport, FactorOfSafetyOfAFaceThatNeedsNoCohesionHasNoSequence) {
  BoundInputs in;
  in.phi_deg = 30.0;
  in.beta_deg = 25.0;
  in.cohesion_kPa = 10.0;
  in.height_m = 10.0;
  in.unit_weight_kN_m3 = 20.0;
  in.solve = BoundSolve::factor;
  const BoundRun run = demla::compare::run_bound(in);
  ASSERT_TRUE(run.ok()) << run.failure;
  EXPECT_FALSE(run.sequence);
  EXPECT_NE(run.no_sequence.find("stands at its own phi without cohesion"), std::string::npos);
  const json j = json::parse(demla::compare::bound_record_text(run));
  EXPECT_TRUE(j["failures"].empty());
  EXPECT_TRUE(j["stop_reason"].is_null());
  EXPECT_EQ(j["stop_message"], run.no_sequence);
  EXPECT_GT(j["factor_of_safety"].get<double>(), 1.0);
  EXPECT_TRUE(j["factor_of_safety_details"]["critical_cohesion_kPa"].is_null());
  EXPECT_EQ(lines(demla::compare::bound_csv(run)).size(), 1u);  // the header alone
  const fs::path dir = demla::test::scratch_dir("bound_report", "no_sequence");
  EXPECT_EQ(demla::compare::write_bound_outputs(dir, run, "{}\n"), "");
  EXPECT_TRUE(fs::exists(dir / "bound.csv"));
  EXPECT_FALSE(fs::exists(dir / "bound.gp"));
}

TEST(BoundReport, CriticalHeightIsCohesionOverGammaNAndTheSequenceRunsAtIt) {
  BoundInputs in;
  in.phi_deg = 30.0;
  in.beta_deg = 70.0;
  in.cohesion_kPa = 20.0;
  in.unit_weight_kN_m3 = 20.0;
  in.solve = BoundSolve::height;
  const BoundRun run = demla::compare::run_bound(in);
  ASSERT_TRUE(run.ok()) << run.failure;
  const la::FirstFailure first = la::first_failure(30.0, 70.0);
  ASSERT_TRUE(first.found);
  const double h_cr = 20e3 / (20e3 * first.c_over_gammaH);  // c / (gamma N)
  ASSERT_TRUE(run.height);
  EXPECT_NEAR(run.height->height_m, h_cr, 1e-9 * h_cr);
  EXPECT_EQ(*run.inputs.height_m, run.height->height_m);
  EXPECT_EQ(run.scene.height_m, run.height->height_m);
  const json j = json::parse(demla::compare::bound_record_text(run));
  EXPECT_EQ(j["critical_height_m"].get<double>(), run.height->height_m);
  EXPECT_EQ(j["inputs"]["height_m"].get<double>(), run.height->height_m);
  // At H_cr the first failure needs exactly the given cohesion.
  EXPECT_NEAR(j["failures"][0]["cohesion_kPa"].get<double>(), 20.0, 1e-6 * 20.0);
}

TEST(BoundReport, OutputsHoldTheRecordCsvAndTheFiguresProfilesAndSpirals) {
  const BoundRun run = demla::compare::run_bound(paper_cliff(3));
  ASSERT_TRUE(run.ok()) << run.failure;
  const fs::path dir = demla::test::scratch_dir("bound_report", "outputs");
  const std::string record = demla::compare::bound_record_text(run);
  EXPECT_EQ(demla::compare::write_bound_outputs(dir, run, record), "bound_render.gp");
  EXPECT_EQ(demla::test::slurp(dir / "bound.json"), record);
  EXPECT_EQ(demla::test::slurp(dir / "bound.csv"), demla::compare::bound_csv(run));
  EXPECT_EQ(demla::test::slurp(dir / "bound_columns.txt"), demla::compare::bound_csv_columns());
  // One block per profile (intact, then after each failure), one of 201 points per spiral.
  EXPECT_EQ(block_sizes(demla::test::slurp(dir / "bound_profiles.dat")).size(), run.sequence->profiles.size());
  EXPECT_EQ(block_sizes(demla::test::slurp(dir / "bound_spirals.dat")), (std::vector<std::size_t>{201, 201, 201}));
  const std::string gp = demla::test::slurp(dir / "bound.gp");
  EXPECT_NE(gp.find("'bound_profiles.dat' index 3 using"), std::string::npos) << gp;  // the final profile
  EXPECT_NE(gp.find("3 failures"), std::string::npos);
  // Every file written is one a new run removes first.
  std::vector<std::string> listed;
  for (const char* f : demla::compare::bound_output_files()) listed.emplace_back(f);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(std::find(listed.begin(), listed.end(), e.path().filename().string()), listed.end()) << e.path();
}

TEST(BoundReport, StderrLinesSayAnEarlyStopAndOptimaOnTheSearchBound) {
  BoundRun run;
  run.inputs.failures = 5;
  run.inputs.failures_given = true;
  run.sequence.emplace();
  run.sequence->stop = la::StopReason::block_too_small;
  run.sequence->stop_message = "the next block is too small";
  for (int k = 1; k <= 2; ++k) {
    la::FailureRecord f;
    f.index = k;
    f.at_search_bound = k == 2;
    run.sequence->failures.push_back(f);
  }
  EXPECT_EQ(demla::compare::bound_stop_note(run), "stopped after 2 of 5 failures: the next block is too small");
  EXPECT_EQ(demla::compare::bound_search_bound_warning(run),
            "warning: failure 2 lies on an outer bound of the largest search box: a mechanism outside it may need more "
            "cohesion");
  run.sequence->failures[0].at_search_bound = true;
  EXPECT_NE(demla::compare::bound_search_bound_warning(run).find("failures 1, 2 lie on"), std::string::npos);
  // A factor-of-safety run that does not show its sequence says nothing of its stop.
  run.factor.emplace();
  run.inputs.failures_given = false;
  EXPECT_EQ(demla::compare::bound_stop_note(run), "");
  run.sequence->failures[0].at_search_bound = false;
  run.sequence->failures[1].at_search_bound = false;
  EXPECT_EQ(demla::compare::bound_search_bound_warning(run), "");
}

TEST(BoundReport, ChartPointsAreFirstFailuresAndTheirFilesAndTableSayWhichHaveNone) {
  la::ChartGrid grid;
  grid.phi_deg = {0.0, 20.0};
  grid.beta_deg = {10.0, 60.0, 90.0};
  grid.threads = 1;
  const demla::compare::BoundChart chart = demla::compare::run_bound_chart(grid);
  ASSERT_EQ(chart.result.points.size(), 6u);
  EXPECT_EQ(chart.applicable, 5u);  // phi = 20 stands at beta = 10
  EXPECT_EQ(chart.computed, 5u);
  EXPECT_EQ(chart.unbounded, 0u);
  for (const la::ChartPoint& p : chart.result.points) {
    if (!p.applicable) continue;
    const la::FirstFailure f = la::first_failure(p.phi_deg, p.beta_deg);
    EXPECT_EQ(p.first.c_over_gammaH, f.c_over_gammaH) << p.phi_deg << " " << p.beta_deg;
  }
  const json j = json::parse(demla::compare::bound_chart_record_text(chart));
  EXPECT_EQ(j["mode"], "chart");
  EXPECT_EQ(j["points_computed"], 5);
  EXPECT_TRUE(j["points"][3]["gammaH_over_c"].is_null());  // phi 20, beta 10
  EXPECT_EQ(j["points"][3]["reason"], "beta <= phi: stands without cohesion");
  EXPECT_EQ(j["points"][0]["extent"], "infinite_size");  // phi 0, a gentle face: deep circles
  EXPECT_TRUE(j["points"][0]["mechanism"].is_null());
  const std::vector<std::string> rows = lines(demla::compare::bound_chart_csv(chart));
  ASSERT_EQ(rows.size(), 7u);
  EXPECT_EQ(rows[4], "20,10,,,,,,");
  const std::string table = demla::compare::bound_chart_table(chart);
  EXPECT_NE(table.find("^"), std::string::npos) << table;
  EXPECT_NE(table.find("approached by circles of unbounded depth"), std::string::npos);
  EXPECT_NE(table.find("6 points (5 needing cohesion)"), std::string::npos) << table;
  const fs::path dir = demla::test::scratch_dir("bound_report", "chart");
  EXPECT_EQ(demla::compare::write_bound_chart_outputs(dir, chart, "{}\n"), "chart_render.gp");
  // chart.dat: one block per phi, the points with a value.
  EXPECT_EQ(block_sizes(demla::test::slurp(dir / "chart.dat")), (std::vector<std::size_t>{3, 2}));
  EXPECT_NE(demla::test::slurp(dir / "chart.gp").find("title '20'"), std::string::npos);
}

TEST(BoundReport, ChartBeyondTanPhiIsUnboundedAndSaidSo) {
  la::ChartGrid grid;
  grid.phi_deg = {0.0};
  grid.beta_deg = {60.0};
  grid.threads = 1;
  grid.search.kh = 0.1;
  const demla::compare::BoundChart chart = demla::compare::run_bound_chart(grid);
  EXPECT_EQ(chart.unbounded, 1u);
  EXPECT_EQ(chart.computed, 0u);
  const json j = json::parse(demla::compare::bound_chart_record_text(chart));
  EXPECT_EQ(j["points"][0]["reason"], demla::compare::beyond_tan_phi(0.1, 0.0));
  EXPECT_NE(demla::compare::bound_chart_table(chart).find("unbounded: kh = 0.1 exceeds tan(phi)"), std::string::npos);
}

TEST(BoundReport, ChartTooBigForHalfTheMemoryIsRefused) {
  using demla::compare::chart_size_refusal;
  using demla::compare::kChartBytesPerPoint;
  EXPECT_EQ(chart_size_refusal(100, 100, 0.0), "");  // memory unknown
  EXPECT_EQ(chart_size_refusal(100, 100, 2.0 * 10000 * kChartBytesPerPoint), "");  // exactly half
  const std::string m = chart_size_refusal(100, 100, 2.0 * 10000 * kChartBytesPerPoint - 1.0);
  EXPECT_EQ(m.rfind("10000 points (100 phi x 100 beta) need about 0.1 GB (6.0 KB each)", 0), 0u) << m;
  EXPECT_GT(demla::compare::available_memory_bytes(), 0.0);  // Linux: /proc/meminfo
}

}  // namespace
