// `demla bound --phi-deg PHI [--beta-deg 90] [--height-m H] [--unit-weight-kN-m3 G]
//              [--cohesion-kPa C] [--solve cohesion|factor|height] [--failures N] [--kh K]
//              [--L-window F] [--crack-depth-over-H D | --crack open] [--tension-cutoff-kPa T] [--chart] [--threads T] [--scene FILE] [--json] [--out DIR]`
//              [--fronts-c-ini-kPa C --fronts-vD-per-yr V [--fronts-vx-m-per-yr VX] [--fronts-vy-m-per-yr VY]]:
// the standalone log-spiral upper-bound calculator (compare/bound_report.hpp: what it computes
// and writes). The critical cohesion and, with --failures N, the successive failures under
// uniform weathering with strong erosion; --cohesion-kPa C gives the factor of safety F and the
// cohesion drop the first failure needs; --solve height the critical height H_cr; --chart with
// --phi-deg A:B:STEP and --beta-deg A:B:STEP the stability chart gamma H / c over the grid.
// Output: a table on stdout, or with --json the record; --out DIR writes the record's files and
// its figure (gnuplot; without it one line says so and the JSON/CSV stay). A factor-of-safety
// run prints the weathering table only with --failures. Bad input: one line naming the option
// (or the --scene file's line and key) and its range, exit 2. With the weathering fronts
// (--fronts-*, limit_analysis fronts_sequence.hpp) it prints per failure the time in years and
// L/H, and a cohesionless layer's onset and retreat rates when the run ends on one.
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "demla/compare/bound_report.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/experiments/cliff.hpp"
#include "demla/text/number.hpp"
#include "demla/la/fronts_sequence.hpp"

namespace demla::app {

namespace {

struct BoundOptions {
  std::string phi_text;           // --phi-deg: a number, or A:B:STEP with --chart
  std::string beta_text = "90";   // --beta-deg: likewise
  std::optional<double> cohesion_kPa;
  double kh = 0.0;                // pseudo-static seismic coefficient
  std::string solve;              // "", "cohesion", "factor", "height"
  bool chart = false;
  int threads = 0;
  std::string scene;              // --scene FILE (TOML): the same inputs as keys
  std::string cliff;              // --cliff FILE: a DEM cliff file's H, gamma, phi and [fronts]
  std::optional<double> height_m;
  std::optional<double> unit_weight_kN_m3;
  int failures = 1;
  bool failures_given = false;    // --failures (or its scene key) was given
  std::optional<double> L_window;  // --L-window F: each failure's L window within F of the critical c
  std::optional<double> crack_depth_over_H;  // --crack-depth-over-H D: a crack of that depth
  std::string crack;                         // --crack open: of the most critical depth
  std::optional<double> tension_cutoff_kPa;  // --tension-cutoff-kPa T: formed against a cut-off
  // Weathering fronts (limit_analysis fronts.hpp): with them, the failures in time.
  std::optional<double> fronts_c_ini_kPa;    // --fronts-c-ini-kPa: the intact cohesion
  std::optional<double> fronts_vx_m_per_yr;  // --fronts-vx-m-per-yr: the vertical front's speed (0 if left out)
  std::optional<double> fronts_vy_m_per_yr;  // --fronts-vy-m-per-yr: the horizontal front's speed (0 if left out)
  std::optional<double> fronts_vD_per_yr;    // --fronts-vD-per-yr: the damage rate
  bool fronts() const { return fronts_c_ini_kPa || fronts_vx_m_per_yr || fronts_vy_m_per_yr || fronts_vD_per_yr; }
  bool json = false;
  std::string out;
  // The keys a --scene file set (the command line did not override), each with where it
  // stands: "FILE:LINE:COL: key 'K': ", so a refused value names its line.
  std::map<std::string, std::string> scene_at;
};

// The inputs of `demla bound`, one row each: the option, the key of a --scene file, the
// validator both go through, and how a text value is stored. The options, the scene-file
// reader and the help text are all made from this one table.
struct BoundKey {
  const char* option;  // command-line option
  const char* key;     // TOML key in a --scene file
  const char* help;
  std::function<CLI::Option*(CLI::App&, BoundOptions&, const std::string& help)> add;  // registers the option
  std::function<void(BoundOptions&, const std::string&)> set;  // stores a (validated) text value
  std::optional<CLI::Validator> check;                        // none: any text
};

double to_double(const std::string& t) { return std::stod(t); }

const std::vector<BoundKey>& bound_keys() {
  const double inf = std::numeric_limits<double>::infinity();
  static const std::vector<BoundKey> keys = {
      {"--phi-deg", "phi_deg", "Friction angle (deg), in [0, 90); A:B:STEP with --chart",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--phi-deg", o.phi_text, h)->type_name("NUMBER in [0, 90)");
       },
       [](BoundOptions& o, const std::string& t) { o.phi_text = t; }, {}},
      {"--beta-deg", "beta_deg",
       "Face angle (deg), in (phi - atan(kh), 90] (any, for a factor of safety); A:B:STEP with --chart",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--beta-deg", o.beta_text, h)->capture_default_str()->type_name("NUMBER in (0, 90]");
       },
       [](BoundOptions& o, const std::string& t) { o.beta_text = t; }, {}},
      {"--height-m", "height_m", "Cliff height H (m): with the unit weight, gives c in kPa",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--height-m", o.height_m, h); },
       [](BoundOptions& o, const std::string& t) { o.height_m = to_double(t); }, finite_in(0, true, inf, true)},
      {"--unit-weight-kN-m3", "unit_weight_kN_m3", "Unit weight gamma (kN/m3)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--unit-weight-kN-m3", o.unit_weight_kN_m3, h);
       },
       [](BoundOptions& o, const std::string& t) { o.unit_weight_kN_m3 = to_double(t); }, finite_in(0, true, inf, true)},
      {"--cohesion-kPa", "cohesion_kPa",
       "Cohesion c (kPa) of the slope: gives its factor of safety (or, with --solve height, H_cr)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--cohesion-kPa", o.cohesion_kPa, h); },
       [](BoundOptions& o, const std::string& t) { o.cohesion_kPa = to_double(t); }, finite_in(0, false, inf, true)},
      {"--kh", "kh",
       "Pseudo-static seismic coefficient: horizontal body force kh gamma towards the face, in [0, 1); above "
       "tan(phi) the level ground fails (refused, but for a factor of safety)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--kh", o.kh, h)->capture_default_str();
       },
       [](BoundOptions& o, const std::string& t) { o.kh = to_double(t); }, finite_in(0, false, 1, true)},
      {"--solve", "solve",
       "What to compute: cohesion (the critical c, default), factor (of safety; default with --cohesion-kPa), "
       "height (H_cr)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--solve", o.solve, h); },
       [](BoundOptions& o, const std::string& t) { o.solve = t; }, CLI::IsMember({"cohesion", "factor", "height"})},
      {"--failures", "failures", "Number of successive failures",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--failures", o.failures, h)->capture_default_str();
       },
       [](BoundOptions& o, const std::string& t) { o.failures = std::stoi(t); }, integer_in(1, 1000)},
      {"--L-window", "L_window",
       "The L window of each failure: the range of L/H of the mechanisms within this fraction of the critical "
       "c/(gamma H), in (0, 1) (e.g. 0.01)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--L-window", o.L_window, h)->type_name("F in (0, 1)");
       },
       [](BoundOptions& o, const std::string& t) { o.L_window = to_double(t); }, finite_in(0, true, 1, true)},
      {"--crack-depth-over-H", "crack_depth_over_H",
       "A vertical open crack of this depth / H behind every mechanism (its position searched), in [0, 1)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--crack-depth-over-H", o.crack_depth_over_H, h)->type_name("D in [0, 1)");
       },
       [](BoundOptions& o, const std::string& t) { o.crack_depth_over_H = to_double(t); }, finite_in(0, false, 1, true)},
      {"--crack", "crack", "open: a vertical open crack of the most critical depth and position behind every mechanism",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--crack", o.crack, h); },
       [](BoundOptions& o, const std::string& t) { o.crack = t; }, CLI::IsMember({"open"})},
      {"--tension-cutoff-kPa", "tension_cutoff_kPa",
       "A crack formed in the failure against a tension cut-off T (kPa, >= 0; its depth searched unless "
       "--crack-depth-over-H): T / (gamma H) for a critical cohesion, T / c for a factor of safety or H_cr",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--tension-cutoff-kPa", o.tension_cutoff_kPa, h);
       },
       [](BoundOptions& o, const std::string& t) { o.tension_cutoff_kPa = to_double(t); }, finite_in(0, false, inf, true)},
      {"--fronts-c-ini-kPa", "fronts_c_ini_kPa",
       "Weathering fronts (the paper's section 5.4): the intact cohesion c_ini (kPa); with the fronts the failures "
       "come in time (years), needs --height-m and --unit-weight-kN-m3",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--fronts-c-ini-kPa", o.fronts_c_ini_kPa, h); },
       [](BoundOptions& o, const std::string& t) { o.fronts_c_ini_kPa = to_double(t); }, finite_in(0, true, inf, true)},
      {"--fronts-vx-m-per-yr", "fronts_vx_m_per_yr",
       "Weathering fronts: the vertical front's speed vx (m/yr) inwards from the original face (default 0)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--fronts-vx-m-per-yr", o.fronts_vx_m_per_yr, h);
       },
       [](BoundOptions& o, const std::string& t) { o.fronts_vx_m_per_yr = to_double(t); }, finite_in(0, false, inf, true)},
      {"--fronts-vy-m-per-yr", "fronts_vy_m_per_yr",
       "Weathering fronts: the horizontal front's speed vy (m/yr) down from the original top (default 0)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--fronts-vy-m-per-yr", o.fronts_vy_m_per_yr, h);
       },
       [](BoundOptions& o, const std::string& t) { o.fronts_vy_m_per_yr = to_double(t); }, finite_in(0, false, inf, true)},
      {"--fronts-vD-per-yr", "fronts_vD_per_yr",
       "Weathering fronts: the damage rate vD (1/yr); the ramps are vx / vD and vy / vD wide",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--fronts-vD-per-yr", o.fronts_vD_per_yr, h); },
       [](BoundOptions& o, const std::string& t) { o.fronts_vD_per_yr = to_double(t); }, finite_in(0, true, inf, true)},
      {"--chart", "chart", "Stability chart gamma H / c over --phi-deg A:B:STEP x --beta-deg A:B:STEP",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_flag("--chart", o.chart, h); },
       [](BoundOptions& o, const std::string& t) { o.chart = t == "true"; }, CLI::IsMember({"true", "false"})},
      {"--threads", "threads", "Worker threads for --chart (0 = every core)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) {
         return a.add_option("--threads", o.threads, h)->capture_default_str();
       },
       [](BoundOptions& o, const std::string& t) { o.threads = std::stoi(t); }, integer_in(0, 1024)},
      {"--out", "out", "Folder for the JSON, CSV and the figure (PNG, SVG)",
       [](CLI::App& a, BoundOptions& o, const std::string& h) { return a.add_option("--out", o.out, h)->type_name("DIR"); },
       [](BoundOptions& o, const std::string& t) { o.out = t; }, {}},
  };
  return keys;
}

// Runs f; a refused input (exit 2) names where it came from: its line and key in the --scene
// file when it was taken from there, else the command-line option.
template <class F>
auto refusing(const BoundOptions& o, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const compare::BoundInputError& e) {
    if (const auto it = o.scene_at.find(e.key); it != o.scene_at.end()) throw InputError(it->second + e.what());
    for (const BoundKey& k : bound_keys())
      if (e.key == k.key) throw CLI::ValidationError(k.option, e.what());
    throw InputError(e.key + ": " + e.what());
  }
}

// Reads a --scene file through the key table (cli_util.hpp: read_option_file); an option
// given on the command line wins over the file.
void apply_scene_file(BoundOptions& o, const CLI::App& sub) {
  std::vector<OptionFileKey> keys;
  for (const BoundKey& k : bound_keys()) keys.push_back({k.key, k.check});
  for (const OptionFileEntry& e : read_option_file(o.scene, keys)) {
    for (const BoundKey& k : bound_keys()) {
      if (e.key != k.key || sub.count(k.option) > 0) continue;
      k.set(o, e.text);
      o.scene_at[e.key] = e.where;
    }
  }
}

// Reads a DEM cliff file (`demla cliff`, dem::load_cliff_spec): the LA of the same cliff, its
// H, gamma and phi (a vertical face) and, under weathering.policy = "fronts", its fronts
// (c_ini, vx, vy, vD); an option given on the command line wins over the file.
void apply_cliff_file(BoundOptions& o, const CLI::App& sub) {
  dem::CliffSpec c;
  try {
    c = dem::load_cliff_spec(o.cliff);
  } catch (const dem::SceneFileError& e) {
    throw InputError(std::string("--cliff: ") + e.what());
  }
  const auto given = [&](const char* option) { return sub.count(option) > 0; };
  if (!given("--phi-deg")) o.phi_text = text::significant(c.phi_deg, 17);
  if (!given("--height-m")) o.height_m = c.height_m;
  if (!given("--unit-weight-kN-m3")) o.unit_weight_kN_m3 = c.unit_weight_N_per_m3 / 1e3;
  if (c.policy != dem::WeatheringPolicy::fronts) return;
  if (!given("--fronts-c-ini-kPa")) o.fronts_c_ini_kPa = c.fronts.c_ini_Pa / 1e3;
  if (!given("--fronts-vx-m-per-yr")) o.fronts_vx_m_per_yr = c.fronts.vx_m_per_yr;
  if (!given("--fronts-vy-m-per-yr")) o.fronts_vy_m_per_yr = c.fronts.vy_m_per_yr;
  if (!given("--fronts-vD-per-yr")) o.fronts_vD_per_yr = c.fronts.vD_per_yr;
}

// Writes the files of --out and renders the figure; says so on stdout unless --json or --quiet.
void write_out(const BoundOptions& o, const std::string& what, const std::function<std::string()>& write) {
  const std::string script = write();
  const bool fig = !script.empty() && render_gnuplot(o.out, script, what + "_gnuplot.log");
  const std::string wrote = what == "bound" ? "bound.json, bound.csv (columns: bound_columns.txt)" : "chart.json, chart.csv";
  if (!script.empty() && !fig)
    std::fprintf(stderr, "demla bound: gnuplot not found; wrote %s.json and %s.csv, no figure\n", what.c_str(), what.c_str());
  if (!o.json && !global_options().quiet)
    std::printf("  wrote %s/%s%s\n", o.out.c_str(), wrote.c_str(),
                !fig ? "" : what == "bound" ? ", bound.png, bound.svg (bound.gp)" : ", chart.png, chart.svg");
}

void run_chart(const BoundOptions& o) {
  la::ChartGrid grid;
  refusing(o, [&] {
    grid.phi_deg = compare::parse_bound_angles(o.phi_text, "phi_deg", true);
    grid.beta_deg = compare::parse_bound_angles(o.beta_text, "beta_deg", true);
    compare::check_bound_angles(grid.phi_deg, "phi_deg");
    compare::check_bound_angles(grid.beta_deg, "beta_deg");
  });
  if (o.cohesion_kPa || o.height_m || o.unit_weight_kN_m3 || !o.solve.empty() || o.failures_given || o.L_window ||
      o.tension_cutoff_kPa)
    throw CLI::ValidationError("--chart", "takes --phi-deg, --beta-deg, --kh, --crack-depth-over-H or --crack, --threads, "
                                          "--json and --out only");
  if (o.crack_depth_over_H && !o.crack.empty())
    throw CLI::ValidationError("--crack", "'open' searches the crack's depth: leave out --crack-depth-over-H");
  // A grid that cannot fit in memory is refused before anything is allocated.
  const std::string too_big =
      compare::chart_size_refusal(grid.phi_deg.size(), grid.beta_deg.size(), compare::available_memory_bytes());
  if (!too_big.empty()) throw CLI::ValidationError("--chart", too_big);
  if (!o.out.empty()) prepare_out_dir(o.out, compare::bound_chart_output_files());
  grid.threads = o.threads;
  grid.search.kh = o.kh;
  if (o.crack_depth_over_H) {
    grid.search.crack.mode = la::CrackMode::given_depth;
    grid.search.crack.depth_over_H = *o.crack_depth_over_H;
  } else if (o.crack == "open") {
    grid.search.crack.mode = la::CrackMode::free_depth;
  }
  compare::ChartProgress progress(grid.phi_deg.size() * grid.beta_deg.size(), global_options().quiet);
  grid.progress = std::ref(progress);
  const compare::BoundChart chart = compare::run_bound_chart(grid);
  const std::string record = compare::bound_chart_record_text(chart);
  std::printf("%s", (o.json ? record : compare::bound_chart_table(chart)).c_str());
  if (chart.computed + chart.unbounded < chart.applicable)
    std::fprintf(stderr, "demla bound: %zu of %zu points found no admissible mechanism (see the JSON)\n",
                 chart.applicable - chart.computed - chart.unbounded, chart.applicable);
  if (!o.out.empty())
    write_out(o, "chart", [&] { return compare::write_bound_chart_outputs(o.out, chart, record); });
}

// `demla bound` with weathering fronts: the failures in time (limit_analysis fronts_sequence.hpp).
void run_fronts(const BoundOptions& o) {
  if (o.chart || o.cohesion_kPa || !o.solve.empty() || o.L_window || o.crack_depth_over_H || !o.crack.empty() ||
      o.tension_cutoff_kPa || !o.out.empty())
    throw CLI::ValidationError("--fronts-c-ini-kPa", "the fronts take --phi-deg, --beta-deg, --height-m, "
                                                     "--unit-weight-kN-m3, --failures, --kh and --json only");
  if (!o.fronts_c_ini_kPa) throw CLI::ValidationError("--fronts-c-ini-kPa", "is required with the weathering fronts");
  if (!o.fronts_vD_per_yr) throw CLI::ValidationError("--fronts-vD-per-yr", "is required with the weathering fronts");
  if (!o.height_m) throw CLI::ValidationError("--height-m", "is required with the weathering fronts");
  if (!o.unit_weight_kN_m3) throw CLI::ValidationError("--unit-weight-kN-m3", "is required with the weathering fronts");
  la::FrontsScene scene;
  compare::BoundInputs in;  // the angles through the same checks as a single bound
  refusing(o, [&] {
    in.phi_deg = compare::parse_bound_angles(o.phi_text, "phi_deg", false).front();
    in.beta_deg = compare::parse_bound_angles(o.beta_text, "beta_deg", false).front();
    compare::check_bound_angles({in.phi_deg}, "phi_deg");
    compare::check_bound_angles({in.beta_deg}, "beta_deg");
  });
  if (!(in.phi_deg > 0.0)) throw CLI::ValidationError("--phi-deg", "must be > 0 with the weathering fronts");
  scene.cliff.phi_deg = in.phi_deg;
  scene.cliff.beta_deg = in.beta_deg;
  scene.cliff.height_m = *o.height_m;
  scene.cliff.unit_weight_N_per_m3 = *o.unit_weight_kN_m3 * 1e3;
  scene.cliff.failures = o.failures;
  scene.cliff.search.kh = o.kh;
  scene.fronts.c_ini_Pa = *o.fronts_c_ini_kPa * 1e3;
  scene.fronts.vx_m_per_yr = o.fronts_vx_m_per_yr.value_or(0.0);
  scene.fronts.vy_m_per_yr = o.fronts_vy_m_per_yr.value_or(0.0);
  scene.fronts.vD_per_yr = *o.fronts_vD_per_yr;
  try {
    scene.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const la::TimedSequenceResult r = la::run_fronts_sequence(scene);
  if (r.computed_nothing() && r.stop != la::StopReason::no_failure_by_horizon) throw CommandError(r.stop_message);
  std::printf("%s", (o.json ? compare::bound_fronts_record_text(scene, r) : compare::bound_fronts_table(scene, r)).c_str());
}

void run_bound(const BoundOptions& o) {
  if (o.fronts()) return run_fronts(o);
  if (o.chart) return run_chart(o);
  compare::BoundInputs in;
  in.cohesion_kPa = o.cohesion_kPa;
  in.height_m = o.height_m;
  in.unit_weight_kN_m3 = o.unit_weight_kN_m3;
  in.kh = o.kh;
  in.failures = o.failures;
  in.failures_given = o.failures_given;
  in.L_window = o.L_window;
  in.crack_depth_over_H = o.crack_depth_over_H;
  in.crack_open = o.crack == "open";
  in.tension_cutoff_kPa = o.tension_cutoff_kPa;
  const std::string solve = !o.solve.empty() ? o.solve : o.cohesion_kPa ? "factor" : "cohesion";
  in.solve = solve == "factor" ? compare::BoundSolve::factor
             : solve == "height" ? compare::BoundSolve::height
                                 : compare::BoundSolve::cohesion;
  refusing(o, [&] {
    in.phi_deg = compare::parse_bound_angles(o.phi_text, "phi_deg", false).front();
    in.beta_deg = compare::parse_bound_angles(o.beta_text, "beta_deg", false).front();
    compare::check_bound_angles({in.phi_deg}, "phi_deg");
    compare::check_bound_angles({in.beta_deg}, "beta_deg");
    compare::check_bound_inputs(in);
  });
  if (!o.out.empty()) prepare_out_dir(o.out, compare::bound_output_files());
  if (solve == "cohesion" && o.height_m.has_value() != o.unit_weight_kN_m3.has_value() && !global_options().quiet)
    std::fprintf(stderr, "demla bound: note: the kPa column needs both --height-m and --unit-weight-kN-m3; "
                         "it is left out\n");
  const compare::BoundRun run = compare::run_bound(in);
  if (!run.ok()) throw CommandError(run.failure);
  const std::string record = compare::bound_record_text(run);
  std::printf("%s", (o.json ? record : compare::bound_table(run)).c_str());
  if (!o.out.empty()) write_out(o, "bound", [&] { return compare::write_bound_outputs(o.out, run, record); });
  if (const std::string note = compare::bound_stop_note(run); !note.empty() && !o.json)
    std::fprintf(stderr, "demla bound: %s\n", note.c_str());
  if (const std::string warning = compare::bound_search_bound_warning(run); !warning.empty())
    std::fprintf(stderr, "demla bound: %s\n", warning.c_str());
}

}  // namespace

void add_bound_command(CLI::App& app) {
  auto opts = std::make_shared<BoundOptions>();
  CLI::App* sub = app.add_subcommand("bound", "Log-spiral upper bound of a slope: critical cohesion and successive "
                                              "failures, factor of safety, critical height, stability charts");
  for (const BoundKey& k : bound_keys()) {
    CLI::Option* opt = k.add(*sub, *opts, std::string(k.help) + " [scene key " + k.key + "]");
    if (k.check) opt->check(*k.check);
  }
  CLI::Option* scene = sub->add_option("--scene", opts->scene, "TOML file with any of the inputs above (keys in brackets); options win")
      ->check(CLI::ExistingFile);
  sub->add_option("--cliff", opts->cliff, "A DEM cliff file (demla cliff): the LA of the same cliff, its H, gamma, phi "
                                          "(vertical) and, with weathering.policy = \"fronts\", its fronts; options win")
      ->check(CLI::ExistingFile)
      ->type_name("FILE")
      ->excludes(scene);
  sub->add_flag("--json", opts->json, "Print one JSON object instead of the table");
  sub->callback([opts, sub]() {
    BoundOptions o = *opts;
    if (!o.scene.empty()) apply_scene_file(o, *sub);
    if (!o.cliff.empty()) apply_cliff_file(o, *sub);
    o.failures_given = sub->count("--failures") > 0 || o.scene_at.count("failures") > 0;
    if (o.phi_text.empty())
      throw CLI::ValidationError("--phi-deg", "is required (or phi_deg in a --scene file, or a --cliff file)");
    run_bound(o);
  });
}

}  // namespace demla::app
