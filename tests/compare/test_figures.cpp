// Figures of `demla compare` (figures.hpp): the Pareto set on hand-made points, the figures'
// inputs read from report.json, PNG + SVG made when gnuplot is present, and no stale figure
// but a note when it is missing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "demla/compare/figures.hpp"
#include "demla/compare/process.hpp"
#include "demla/compare/report.hpp"
#include "demla_test/files.hpp"
#include "demla_test/compare_report.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::compare;
using nlohmann::json;

using demla::test::slurp;

TEST(ParetoFront, HandMadeSet) {
  const double nan = std::nan("");
  const std::vector<TimeErrorPoint> pts = {
      {1.0, 0.50},  // 0: fastest: on the front
      {2.0, 0.30},  // 1: on
      {3.0, 0.35},  // 2: dominated by 1
      {4.0, 0.10},  // 3: on
      {2.0, 0.30},  // 4: equal to 1: kept too
      {5.0, 0.10},  // 5: same error as 3, slower: dominated
      {4.0, 0.20},  // 6: same time as 3, worse: dominated
      {nan, 0.01},  // 7: NaN: never on the front
      {9.0, 0.05},  // 8: slowest but most accurate: on
  };
  EXPECT_EQ(pareto_front(pts), (std::vector<std::size_t>{0, 1, 3, 4, 8}));
  EXPECT_TRUE(pareto_front({}).empty());
  EXPECT_EQ(pareto_front({{3.0, 0.2}}), (std::vector<std::size_t>{0}));
}

TEST(Figures, InputsFromReportJson) {
  const json r = demla::test::sample_report();
  const SequenceFigureInput in = sequence_figure_input(r);
  ASSERT_EQ(in.la.points.size(), 2u);
  EXPECT_DOUBLE_EQ(in.la.points[1].L_over_H, 0.733);
  EXPECT_DOUBLE_EQ(in.la.points[1].c_over_gammaH, 0.0701);
  ASSERT_EQ(in.la_on_dem_profile.points.size(), 1u);  // failure 2 not found: left out
  ASSERT_EQ(in.dem.size(), 1u);
  EXPECT_EQ(in.dem[0].label, "DEM lambda = 400, strong erosion");
  EXPECT_DOUBLE_EQ(in.dem[0].points[0].c_over_gammaH, 0.0896);
  const std::vector<LadderRungPoint> rungs = ladder_points(r);
  ASSERT_EQ(rungs.size(), 3u);
  EXPECT_EQ(rungs[1].name, "lambda-200");
  EXPECT_DOUBLE_EQ(rungs[1].wall_time_s, 155.0);
  EXPECT_DOUBLE_EQ(rungs[1].abs_error_c_first, 0.21);
  EXPECT_DOUBLE_EQ(rungs[1].abs_error_c_mean, 0.18);
  // error_c_first absent: the first of error_c_rel.
  json r2 = r;
  r2["ladder"]["rungs"][0].erase("error_c_first");
  EXPECT_DOUBLE_EQ(ladder_points(r2)[0].abs_error_c_first, 0.35);
  EXPECT_NE(paper_figure24_caption().find("prints no point"), std::string::npos);
}

bool png_and_svg(const fs::path& dir, const std::string& name) {
  const std::string png = slurp(dir / (name + ".png")), svg = slurp(dir / (name + ".svg"));
  return png.size() > 8 && png.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0 && svg.find("<svg") != std::string::npos;
}

TEST(Figures, SequenceAndErrorTimeMadeWithGnuplot) {
  if (!find_program("gnuplot")) GTEST_SKIP() << "gnuplot not installed (Debian gnuplot-nox)";
  const fs::path dir = demla::test::scratch_dir("figures", "made");
  const json r = demla::test::sample_report();
  std::string note;
  EXPECT_TRUE(sequence_figure(dir, "sequence", sequence_figure_input(r), &note)) << note;
  EXPECT_TRUE(png_and_svg(dir, "sequence"));
  // The paper's reading is drawn: the boxes and the 0.049 line are in the script.
  const std::string gp = slurp(dir / "gnuplot" / "sequence.gp");
  EXPECT_NE(gp.find("boxxyerror"), std::string::npos);
  EXPECT_NE(gp.find("0.049"), std::string::npos);
  EXPECT_TRUE(error_time_figure(dir, "error_time", "Error 'against' time", ladder_points(r), &note)) << note;
  EXPECT_TRUE(png_and_svg(dir, "error_time"));
  // The front file holds the front rungs (lambda-400 at 61 s, lambda-200 at 155 s) in time order.
  EXPECT_EQ(slurp(dir / "gnuplot" / "error_time_front_first.dat"),
            "# Pareto front (wall_time_s, |error|), sorted by time\n61 0.35\n155 0.21\n");
  // make_report_figures + write_report: both embedded, nothing missing.
  json with = r;
  with["figures"] = make_report_figures(dir, r);
  ASSERT_EQ(with["figures"].size(), 2u);
  EXPECT_FALSE(with["figures"][0].contains("note"));
  const ReportWritten w = write_report(dir, with);
  EXPECT_TRUE(w.missing_figures.empty());
}

// The first-failure error against lambda over packings: the means with their intervals and
// every packing of a lambda with two or more (a settings rung and a lambda with one run are
// left out), the trend's verdict in the title; a ladder without packings makes none.
TEST(Figures, ErrorLambdaOverThePackings) {
  if (!find_program("gnuplot")) GTEST_SKIP() << "gnuplot not installed (Debian gnuplot-nox)";
  const fs::path dir = demla::test::scratch_dir("figures", "error_lambda");
  const json ladder = json::parse(R"({
    "rungs": [
      {"name": "lambda-400", "lambda": 400, "settings": {}, "error_c_first": -0.3},
      {"name": "lambda-200", "lambda": 200, "settings": {}, "error_c_first": 0.1},
      {"name": "lambda-200-seed-2", "lambda": 200, "settings": {"cliff.seed": 2}, "error_c_first": -0.2},
      {"name": "lambda-200-settle-5", "lambda": 200, "settings": {"weathering.settle_crossings": 5}, "error_c_first": 0.9}],
    "by_lambda": [
      {"lambda": 400, "runs": 1, "mean_error_c_first": -0.3, "ci95_low_error_c_first": null, "ci95_high_error_c_first": null},
      {"lambda": 200, "runs": 2, "mean_error_c_first": -0.05, "ci95_low_error_c_first": -1.9, "ci95_high_error_c_first": 1.8}],
    "trend": {"verdict": "not resolved"}})");
  std::string note;
  EXPECT_TRUE(error_lambda_figure(dir, "error_lambda", ladder, &note)) << note;
  EXPECT_TRUE(png_and_svg(dir, "error_lambda"));
  EXPECT_EQ(slurp(dir / "gnuplot" / "error_lambda_means.dat"), "# lambda mean_error_c_first ci95_low ci95_high runs\n200 -0.05 -1.9 1.8 2\n");
  EXPECT_EQ(slurp(dir / "gnuplot" / "error_lambda_runs.dat"),
            "# lambda error_c_first name\n200 0.1 \"lambda-200\"\n200 -0.2 \"lambda-200-seed-2\"\n");
  EXPECT_NE(slurp(dir / "gnuplot" / "error_lambda.gp").find("error falling as lambda falls: not resolved"), std::string::npos);
  // make_report_figures adds it to a report whose ladder has packings.
  json r = demla::test::sample_report();
  r["ladder"] = ladder;
  const json figs = make_report_figures(dir, r);
  ASSERT_FALSE(figs.empty());
  EXPECT_EQ(figs.back()["file"], "error_lambda.png");
  // One run per lambda: no figure, a note.
  json single = ladder;
  single["by_lambda"][1]["runs"] = 1;
  EXPECT_FALSE(error_lambda_figure(dir, "error_lambda", single, &note));
  EXPECT_FALSE(fs::exists(dir / "error_lambda.png"));
  EXPECT_NE(note.find("two packings"), std::string::npos) << note;
}

// gnuplot missing (PATH without it): false, a note, and no figure of an earlier run left.
TEST(Figures, NoGnuplotNoStaleFigureButANote) {
  const fs::path dir = demla::test::scratch_dir("figures", "no_gnuplot");
  demla::test::write_file(dir / "sequence.png", "stale");
  demla::test::write_file(dir / "sequence.svg", "stale");
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  const fs::path empty = demla::test::scratch_dir("figures", "empty_path");
  ::setenv("PATH", empty.c_str(), 1);
  std::string note;
  const json r = demla::test::sample_report();
  const bool made = sequence_figure(dir, "sequence", sequence_figure_input(r), &note);
  json figs = make_report_figures(dir, r);
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_FALSE(made);
  EXPECT_NE(note.find("gnuplot not found"), std::string::npos) << note;
  EXPECT_FALSE(fs::exists(dir / "sequence.png"));
  EXPECT_FALSE(fs::exists(dir / "sequence.svg"));
  EXPECT_TRUE(fs::exists(dir / "gnuplot" / "sequence.gp"));  // the script stays, for a run by hand
  ASSERT_EQ(figs.size(), 2u);
  EXPECT_NE(figs[0].value("note", "").find("gnuplot not found"), std::string::npos);
  json with = r;
  with["figures"] = figs;
  const ReportWritten w = write_report(dir, with);
  EXPECT_EQ(w.missing_figures, (std::vector<std::string>{"sequence.png", "error_time.png"}));
  EXPECT_NE(slurp(dir / "index.html").find("Figure missing: the file sequence.png is not in the report folder "
                                           "(gnuplot not found: figure sequence not made)."),
            std::string::npos);
}

// The sequence figure numbers its points (the failure's index) and draws, as error bars, the
// DEM's onset bracket of c, its calibration band and the LA's band over the calibration's phi
// band, read from report.json; each series' data file holds them as columns.
TEST(Figures, SequenceNumbersItsPointsAndDrawsBracketsAndBands) {
  json r = demla::test::sample_report();
  r["dem"]["failures"][0]["c_over_gammaH_calibration_ci"] = {0.0749, 0.1071};
  r["dem"]["failures"][1]["c_over_gammaH_calibration_ci"] = {0.0428, 0.0612};
  r["la"]["failures"][0]["c_over_gammaH_phi_ci"] = {0.1331, 0.1423};
  const SequenceFigureInput in = sequence_figure_input(r);
  ASSERT_EQ(in.dem.size(), 1u);
  ASSERT_EQ(in.dem[0].points.size(), 2u);
  const SequencePointLH& d1 = in.dem[0].points[0];
  EXPECT_EQ(d1.index, 1);
  EXPECT_EQ(in.dem[0].points[1].index, 2);
  EXPECT_DOUBLE_EQ(d1.bracket_lo, 0.0889);
  EXPECT_DOUBLE_EQ(d1.bracket_hi, 0.0896);
  EXPECT_DOUBLE_EQ(d1.band_lo, 0.0749);
  EXPECT_DOUBLE_EQ(d1.band_hi, 0.1071);
  ASSERT_EQ(in.la.points.size(), 2u);
  EXPECT_DOUBLE_EQ(in.la.points[0].band_lo, 0.1331);
  EXPECT_TRUE(std::isnan(in.la.points[1].band_lo));  // no band given for failure 2
  EXPECT_TRUE(std::isnan(in.la.points[0].bracket_lo));  // the LA has no bracket
  const fs::path dir = demla::test::scratch_dir("figures", "numbered");
  std::string note;
  sequence_figure(dir, "sequence", in, &note);
  // Columns: L/H, c/(gamma H), index, bracket low, high, band low, high, an L/H interval (full
  // precision).
  const std::string dem = slurp(dir / "gnuplot" / "sequence_dem0.dat");
  EXPECT_NE(dem.find("# L_over_H c_over_gammaH index c_bracket_lo c_bracket_hi c_band_lo c_band_hi"), std::string::npos) << dem;
  EXPECT_NE(dem.find("\n0.378 0.0896 1 0.0889 0.0896 0.0749 0.1071 NaN NaN\n"), std::string::npos) << dem;
  const std::string la = slurp(dir / "gnuplot" / "sequence_la.dat");
  EXPECT_NE(la.find("\n0.733 0.0701 2 NaN NaN NaN NaN NaN NaN\n"), std::string::npos) << la;
  const std::string gp = slurp(dir / "gnuplot" / "sequence.gp");
  EXPECT_NE(gp.find("'sequence_dem0.dat' using 1:2:4:5 with yerrorbars"), std::string::npos) << gp;
  EXPECT_NE(gp.find("'sequence_dem0.dat' using 1:2:6:7 with yerrorbars"), std::string::npos) << gp;
  EXPECT_NE(gp.find("'sequence_la.dat' using 1:2:6:7 with yerrorbars"), std::string::npos) << gp;
  EXPECT_NE(gp.find("'sequence_dem0.dat' using 1:2:(sprintf('%d', $3)) with labels"), std::string::npos) << gp;
  EXPECT_NE(gp.find("'sequence_la.dat' using 1:2:(sprintf('%d', $3)) with labels"), std::string::npos) << gp;
  EXPECT_NE(gp.find("onset bracket"), std::string::npos) << gp;
  EXPECT_NE(gp.find("calibration 95 % band"), std::string::npos) << gp;
  if (!find_program("gnuplot")) GTEST_SKIP() << "gnuplot not installed (Debian gnuplot-nox)";
  EXPECT_TRUE(png_and_svg(dir, "sequence")) << note;
}

// The figures' gnuplot scripts, data and logs go to the report's gnuplot/ folder; beside
// index.html only the PNG and SVG.
TEST(Figures, IntermediatesGoInAGnuplotSubfolder) {
  const fs::path dir = demla::test::scratch_dir("figures", "subfolder");
  fs::remove_all(dir);
  json r = demla::test::sample_report();
  r["figures"] = make_report_figures(dir, r);
  write_report(dir, r);
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    EXPECT_TRUE(ext != ".gp" && ext != ".dat" && ext != ".log") << e.path();
  }
  for (const char* f : {"sequence.gp", "sequence_render.gp", "sequence_la.dat", "sequence_dem0.dat", "error_time.gp",
                        "error_time_rungs.dat"}) {
    EXPECT_TRUE(fs::exists(dir / "gnuplot" / f)) << f;
  }
  if (!find_program("gnuplot")) GTEST_SKIP() << "gnuplot not installed (Debian gnuplot-nox)";
  EXPECT_TRUE(fs::exists(dir / "gnuplot" / "sequence_gnuplot.log"));
  EXPECT_TRUE(png_and_svg(dir, "sequence"));
  EXPECT_TRUE(png_and_svg(dir, "error_time"));
}

TEST(Figures, NothingToPlotIsNotAFigure) {
  const fs::path dir = demla::test::scratch_dir("figures", "nothing");
  demla::test::write_file(dir / "sequence.png", "stale");
  std::string note;
  EXPECT_FALSE(sequence_figure(dir, "sequence", SequenceFigureInput{}, &note));
  EXPECT_FALSE(fs::exists(dir / "sequence.png"));
  EXPECT_FALSE(note.empty());
  EXPECT_FALSE(error_time_figure(dir, "error_time", "t", {}, &note));
  EXPECT_TRUE(make_report_figures(dir, json::object()).empty());
}

}  // namespace

// Under the weathering fronts (the full scene b-dy80's figures, rounded): the DEM's series
// with a bonded crest that is none (null) at the end, a wedge drawn at its bonded crest and a
// scratch at the surface's; the LA's staircase from the original crest held to its
// cohesionless layer's onset, then the layer's ravelling at the crest's rate (m/yr / H) to
// the horizon. make_report_figures draws it for a report with dem_fronts.
TEST(Figures, FrontsRetreatAgainstTimeWithTheBoundsFailuresAndRavelling) {
  json r = json::object();
  r["scene"] = {{"name", "b-dy80"}, {"height_m", 40.0}};
  r["dem_fronts"] = {{"time_yr", 15000.0},
                     {"series", json::array({json::array({0.0, 0.0, 0.0}), json::array({4205.0, 0.237, 0.394}),
                                             json::array({12000.0, 0.59, nullptr})})},
                     {"events", json::array({json{{"index", 1}, {"time_yr", 4205.0}, {"kind", "wedge"}, {"L_over_H", 0.394}, {"L_surface_over_H", 0.237}},
                                             json{{"index", 2}, {"time_yr", 7882.0}, {"kind", "scratch"}, {"L_over_H", nullptr}, {"L_surface_over_H", 0.391}}})}};
  r["la_fronts"] = {{"max_time_yr", 15000.0},
                    {"failures", json::array({json{{"index", 1}, {"time_yr", 4479.0}, {"L_over_H", 0.434}, {"cascade", false}},
                                              json{{"index", 2}, {"time_yr", 8914.0}, {"L_over_H", 0.669}, {"cascade", false}}})},
                    {"cohesionless_layer", {{"onset_time_yr", 10542.0}, {"L_over_H", 0.669}, {"crest_retreat_rate_m_per_yr", 0.04}}}};
  const FrontsFigureInput in = fronts_figure_input(r);
  ASSERT_EQ(in.dem_series.size(), 3u);
  EXPECT_TRUE(std::isnan(in.dem_series[2][2]));
  ASSERT_EQ(in.dem_events.size(), 2u);
  EXPECT_DOUBLE_EQ(in.dem_events[0].L_over_H, 0.394);  // the wedge at its bonded crest
  EXPECT_DOUBLE_EQ(in.dem_events[1].L_over_H, 0.391);  // the scratch at the surface's
  ASSERT_EQ(in.la_failures.size(), 2u);
  EXPECT_DOUBLE_EQ(in.layer_crest_rate_over_H_per_yr, 0.001);
  EXPECT_DOUBLE_EQ(in.max_time_yr, 15000.0);
  const fs::path dir = demla::test::scratch_dir("figures", "fronts");
  std::string note;
  fronts_retreat_figure(dir, "fronts_retreat", in, &note);
  const std::string dem = slurp(dir / "gnuplot" / "fronts_retreat_dem.dat");
  EXPECT_NE(dem.find("\n12000 0.59 NaN\n"), std::string::npos) << dem;
  const std::string ev = slurp(dir / "gnuplot" / "fronts_retreat_dem_events.dat");
  EXPECT_NE(ev.find("\n4205 0.394 1 1\n7882 0.391 2 0\n"), std::string::npos) << ev;
  const std::string la = slurp(dir / "gnuplot" / "fronts_retreat_la.dat");
  EXPECT_NE(la.find("\n0 0 0\n4479 0.434 1\n8914 0.669 2\n10542 0.669 0\n"), std::string::npos) << la;
  const std::string rv = slurp(dir / "gnuplot" / "fronts_retreat_la_ravelling.dat");
  const std::size_t end = rv.find("\n10542 0.669\n15000 ");
  ASSERT_NE(end, std::string::npos) << rv;
  EXPECT_NEAR(std::stod(rv.substr(end + 19)), 0.669 + 0.001 * 4458.0, 1e-12) << rv;
  const json figs = make_report_figures(dir, r);
  ASSERT_EQ(figs.size(), 1u);
  EXPECT_EQ(figs[0]["file"], "fronts_retreat.png");
  if (!find_program("gnuplot")) GTEST_SKIP() << "gnuplot not installed (Debian gnuplot-nox)";
  EXPECT_TRUE(png_and_svg(dir, "fronts_retreat")) << note;
}
