#pragma once
// Figures of `demla compare` (sequence_figure, error_time_figure, error_lambda_figure), written
// as gnuplot scripts plus data files and rendered to NAME.png and NAME.svg by gnuplot through
// run_program (process.hpp: no shell). Each writes its scripts, data and gnuplot's log in
// dir/gnuplot and the figure as dir/NAME.png and dir/NAME.svg (beside the report's index.html
// only the figures), and returns true when both files were made. Before rendering, NAME.png
// and NAME.svg are removed, and again when gnuplot is missing or fails, so no stale figure of
// an earlier run survives; the reason goes to *note (when given) and the data and scripts stay
// for a rerun by hand (`gnuplot NAME_render.gp` in dir/gnuplot).
#include <array>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace demla::compare {

struct SequencePointLH {
  double L_over_H = 0.0;
  double c_over_gammaH = 0.0;
  int index = 0;                                          // the failure's number, drawn beside it
  double bracket_lo = std::numeric_limits<double>::quiet_NaN();  // the DEM's onset bracket of c/(gamma H)
  double bracket_hi = std::numeric_limits<double>::quiet_NaN();
  double band_lo = std::numeric_limits<double>::quiet_NaN();     // the calibration's 95 % band of it
  double band_hi = std::numeric_limits<double>::quiet_NaN();
  double L_lo = std::numeric_limits<double>::quiet_NaN();        // an interval of L/H (the packings' mean)
  double L_hi = std::numeric_limits<double>::quiet_NaN();
};
struct SequenceSeries {
  std::string label;                    // legend
  std::vector<SequencePointLH> points;  // failures in order
};
struct SequenceFigureInput {
  std::string title;
  SequenceSeries la;                 // pure limit-analysis sequence (the paper's boxes go round these)
  SequenceSeries la_on_dem_profile;  // LA on the DEM's profile before each DEM failure
  std::vector<SequenceSeries> dem;   // one or more DEM sequences (their failures)
  SequenceSeries dem_slips;          // DEM slips and remnants: drawn, not joined, not paired
  SequenceSeries dem_mean;           // the packings' mean per DEM failure with its 95 % intervals
                                     //   (in c: bracket_lo/hi; in L: L_lo/hi)
  bool paper_reading = true;         // draw the paper's statements (see sequence_figure)
};
// The figure's input from report.json: la.failures (with c_over_gammaH_phi_ci as the band),
// la_on_dem_profile.failures (found ones, before DEM failures), dem.failures of kind failure
// (c_bracket as the bracket, c_over_gammaH_calibration_ci as the band) and the others as slips;
// each point's index is the entry's "index" (else its position), a DEM failure's its number
// among the failures; the DEM label names lambda when scene.lambda is given; with verdicts over
// two or more packings the mean of each failure (against the pure LA) with its intervals.
SequenceFigureInput sequence_figure_input(const nlohmann::json& report);
// c/(gamma H) against L/H of the pure LA sequence, the LA on the DEM's own profile and the DEM
// (the paper's figure 24), each point numbered by its failure, with error bars: the DEM's onset
// bracket of c and its calibration band, the LA's c over the calibration's band of phi. The
// paper's text prints no point of figure 24 (only its axes and legend); what it states is
// drawn beside ours: DEM (lambda = 66.7) within 20 % of LA in c/(gamma H) and 14 % in L/H (a
// box around each LA point), and the second failure under strong erosion at c/(gamma H) =
// 0.049 (section 5.3.3; lambda not stated; a horizontal line). paper_figure24_caption() says so.
bool sequence_figure(const std::filesystem::path& dir, const std::string& name, const SequenceFigureInput& input,
                     std::string* note = nullptr);
// What the paper's text gives of figure 24, for the caption.
std::string paper_figure24_caption();

// Pareto set of (time, error) points, both minimised: the indices (ascending) of the points no
// other point dominates (another is no worse in both and better in one). Equal points are all
// kept. Points with a NaN coordinate are never on the front.
struct TimeErrorPoint {
  double wall_time_s = 0.0;
  double error = 0.0;
};
std::vector<std::size_t> pareto_front(const std::vector<TimeErrorPoint>& points);

struct LadderRungPoint {
  std::string name;
  double wall_time_s = 0.0;
  double abs_error_c_first = 0.0;  // |relative error| of c/(gamma H), first failure
  double abs_error_c_mean = 0.0;   // mean |relative error| over the failures paired
};
// The rungs of report["ladder"]["rungs"] that have a wall time and errors: error_c_first
// (or error_c_rel[0]) and the mean of |error_c_rel|.
std::vector<LadderRungPoint> ladder_points(const nlohmann::json& report);
// For the ladder: each rung's |relative error| of c/(gamma H) (first failure, and the mean over
// failures) against its wall time (log x), the Pareto front of each marked (pareto_front) and
// joined as a staircase.
bool error_time_figure(const std::filesystem::path& dir, const std::string& name, const std::string& title,
                       const std::vector<LadderRungPoint>& rungs, std::string* note = nullptr);

// For a ladder with packings (--ladder-seeds): each packing's signed relative error of the
// first failure's c/(gamma H) against lambda (log x, finer to the right), each lambda's mean
// with its 95 % interval (ladder_by_lambda), zero marked, and the trend's verdict
// (ladder_trend) in the title. ladder: report["ladder"] ({"rungs", "by_lambda", "trend"}).
// False (and a note) when no lambda has two packings or more.
bool error_lambda_figure(const std::filesystem::path& dir, const std::string& name, const nlohmann::json& ladder,
                         std::string* note = nullptr);

// Under the weathering fronts: the crest retreat against time of the DEM (its series: the
// surface's crest and the bonded crest, NaN where it has none; its events by kind, a wedge at
// its bonded crest as it is paired) against the LA's failures in time (a staircase from the
// original crest) and, when the bound ends on a cohesionless layer, its ravelling from the
// layer's onset at the crest's rate (the paper's figure 31, with the bound beside it).
struct FrontsEventPoint {
  double time_yr = 0.0, L_over_H = 0.0;
  int index = 0;
  std::string kind;  // DEM: "scratch", "wedge", "none"; LA: "wedge" or "cascade"
};
struct FrontsFigureInput {
  std::string title;
  std::vector<std::array<double, 3>> dem_series;  // (t yr, surface L/H, bonded L/H or NaN)
  std::vector<FrontsEventPoint> dem_events, la_failures;
  double layer_onset_yr = std::numeric_limits<double>::quiet_NaN();  // the LA's cohesionless layer
  double layer_L_over_H = std::numeric_limits<double>::quiet_NaN();
  double layer_crest_rate_over_H_per_yr = std::numeric_limits<double>::quiet_NaN();
  double max_time_yr = 0.0;  // the horizon (the DEM's time reached, or the LA's)
};
// From report.json's dem_fronts (events, series, time_yr), la_fronts (failures,
// cohesionless_layer, max_time_yr) and scene.height_m; empty series and events without them.
FrontsFigureInput fronts_figure_input(const nlohmann::json& report);
bool fronts_retreat_figure(const std::filesystem::path& dir, const std::string& name, const FrontsFigureInput& input,
                           std::string* note = nullptr);

// Makes the figures report.json has the data for (sequence.png/svg when LA or DEM failures
// are present, error_time.png/svg when the ladder is, error_lambda.png/svg when its by_lambda
// has a lambda with two packings or more, fronts_retreat.png/svg under the weathering fronts)
// in dir, and returns the entries for
// report["figures"]: {"file", "svg", "title", "caption"} and, when a figure could not be made,
// "note" with the reason (write_report then says the file is missing and why).
nlohmann::json make_report_figures(const std::filesystem::path& dir, const nlohmann::json& report);

}  // namespace demla::compare
