// The fronts' comparison (fronts_compare.hpp): the LA scene of a fronts cliff, the wedges'
// pairing, the scratch retreat rate and the report's blocks.
#include "demla/compare/fronts_compare.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace demla::compare {

using nlohmann::json;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
json or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double rel(double a, double b) { return b != 0.0 ? a / b - 1.0 : kNaN; }
}  // namespace

la::FrontsScene la_fronts_scene(const dem::CliffSpec& spec, double phi_deg, int failures) {
  la::FrontsScene s;
  s.cliff.phi_deg = phi_deg;
  s.cliff.beta_deg = 90.0;
  s.cliff.height_m = spec.height_m;
  s.cliff.unit_weight_N_per_m3 = spec.unit_weight_N_per_m3;
  s.cliff.failures = failures;
  s.fronts.c_ini_Pa = spec.fronts.c_ini_Pa;
  s.fronts.vx_m_per_yr = spec.fronts.vx_m_per_yr;
  s.fronts.vy_m_per_yr = spec.fronts.vy_m_per_yr;
  s.fronts.vD_per_yr = spec.fronts.vD_per_yr;
  s.time.max_time_yr = spec.fronts.max_years;
  return s;
}

double wedge_crest_over_H(double bonded_L_over_H, double surface_L_over_H) {
  return std::isfinite(bonded_L_over_H) ? bonded_L_over_H : surface_L_over_H;
}

std::vector<FrontsPair> pair_fronts_wedges(const std::vector<dem::CliffFrontsEventEntry>& dem,
                                           const la::TimedSequenceResult& la) {
  // Every (DEM wedge, LA failure) whose retreat spans overlap, then one to one by the largest
  // overlap first (a small wedge inside a large LA span does not take it from the wedge that
  // moved the crest as far).
  struct Candidate {
    std::size_t d, k;
    double overlap;
  };
  std::vector<Candidate> c;
  double dem_before = 0.0;
  for (std::size_t d = 0; d < dem.size(); ++d) {
    const dem::CliffFrontsEventEntry& e = dem[d];
    const double L = wedge_crest_over_H(e.L_over_H, e.L_surface_over_H);
    const double lo = std::min(dem_before, L), hi = std::max(dem_before, L);
    dem_before = L;
    if (e.kind != "wedge") continue;
    double la_before = 0.0;
    for (std::size_t k = 0; k < la.failures.size(); ++k) {
      const double a = std::min(la_before, la.failures[k].L_over_H), b = std::max(la_before, la.failures[k].L_over_H);
      la_before = la.failures[k].L_over_H;
      const double overlap = std::min(hi, b) - std::max(lo, a);
      if (overlap > 0.0) c.push_back({d, k, overlap});
    }
  }
  std::stable_sort(c.begin(), c.end(), [](const Candidate& x, const Candidate& y) { return x.overlap > y.overlap; });
  std::vector<bool> dem_used(dem.size(), false), la_used(la.failures.size(), false);
  std::vector<FrontsPair> out;
  for (const Candidate& x : c) {
    if (dem_used[x.d] || la_used[x.k]) continue;
    dem_used[x.d] = la_used[x.k] = true;
    const dem::CliffFrontsEventEntry& e = dem[x.d];
    const la::TimedFailure& f = la.failures[x.k];
    const double L = wedge_crest_over_H(e.L_over_H, e.L_surface_over_H);
    out.push_back({e.index, f.index, e.time_yr, f.time_yr, rel(e.time_yr, f.time_yr), L, f.L_over_H, rel(L, f.L_over_H),
                   e.L_surface_over_H, rel(e.L_surface_over_H, f.L_over_H), x.overlap});
  }
  std::sort(out.begin(), out.end(), [](const FrontsPair& x, const FrontsPair& y) { return x.dem_index < y.dem_index; });
  return out;
}

FrontsRate dem_retreat_rate(const std::vector<dem::CliffFrontsEventEntry>& events,
                            const std::vector<dem::CliffRetreatPointEntry>& series, double height_m) {
  FrontsRate r;
  r.crest_m_per_yr = kNaN;
  if (events.empty()) return r;
  r.from_yr = events.front().time_yr;
  r.to_yr = events.back().time_yr;
  std::vector<double> t, x;
  for (const dem::CliffRetreatPointEntry& p : series) {
    if (p.time_yr < r.from_yr || p.time_yr > r.to_yr) continue;
    t.push_back(p.time_yr);
    x.push_back(p.L_surface_over_H * height_m);
  }
  r.points = static_cast<int>(t.size());
  if (t.size() < 2) return r;
  double mt = 0.0, mx = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    mt += t[k];
    mx += x[k];
  }
  mt /= static_cast<double>(t.size());
  mx /= static_cast<double>(t.size());
  double stt = 0.0, stx = 0.0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    stt += (t[k] - mt) * (t[k] - mt);
    stx += (t[k] - mt) * (x[k] - mx);
  }
  if (stt > 0.0) r.crest_m_per_yr = stx / stt;
  return r;
}

json fronts_comparison_json(const dem::CliffSpec& spec, const dem::CliffFrontsEntry& dem, const la::FrontsScene& scene,
                            const la::TimedSequenceResult& la) {
  const double H = spec.height_m;
  json out;
  out["fronts"] = {{"c_ini_kPa", dem.c_ini_kPa},     {"vx_m_per_yr", dem.vx_m_per_yr},
                   {"vy_m_per_yr", dem.vy_m_per_yr}, {"vD_per_yr", dem.vD_per_yr},
                   {"delta_x_m", dem.delta_x_m},     {"delta_y_m", dem.delta_y_m},
                   {"time_scale_C", dem.time_scale_C}, {"max_years", dem.max_years}};
  json events = json::array();
  std::size_t wedges = 0, scratches = 0;
  for (const dem::CliffFrontsEventEntry& e : dem.events) {
    wedges += e.kind == "wedge";
    scratches += e.kind == "scratch";
    events.push_back({{"index", e.index},
                      {"time_yr", e.time_yr},
                      {"kind", e.kind},
                      {"L_over_H", or_null(e.L_over_H)},  // null: no bonded top disc left
                      {"L_surface_over_H", e.L_surface_over_H},
                      {"detached_area_over_H2", e.detached_area_over_H2},
                      {"bonded_fraction", e.bonded_fraction},
                      {"largest_cluster_area_over_H2", e.largest_cluster_area_over_H2}});
  }
  // The retreat series (the paper's figure 31): (t yr, surface L/H, bonded L/H or null).
  json series = json::array();
  for (const dem::CliffRetreatPointEntry& p : dem.series) series.push_back({p.time_yr, p.L_surface_over_H, or_null(p.L_over_H)});
  out["dem_fronts"] = {{"events", events},
                       {"series", series},
                       {"wedges", wedges},
                       {"scratches", scratches},
                       {"time_yr", dem.time_yr},
                       {"stop", dem.stop},
                       {"stop_message", dem.stop_message}};
  json lf = json::array();
  for (const la::TimedFailure& f : la.failures)
    lf.push_back({{"index", f.index},
                  {"time_yr", f.time_yr},
                  {"L_over_H", f.L_over_H},
                  {"cascade", f.cascade},
                  {"block_area_over_H2", f.block_area_over_H2},
                  {"mean_relative_cohesion", f.mean_relative_cohesion}});
  json layer = nullptr;
  if (la.cohesionless_layer) {
    const la::CohesionlessLayer& c = *la.cohesionless_layer;
    layer = {{"onset_time_yr", c.onset_time_yr},
             {"L_over_H", c.L_over_H},
             {"face_retreat_rate_m_per_yr", c.face_retreat_rate_m_per_yr},
             {"crest_retreat_rate_m_per_yr", c.crest_retreat_rate_m_per_yr}};
  }
  out["la_fronts"] = {{"phi_deg", scene.cliff.phi_deg},
                      {"max_time_yr", scene.time.max_time_yr},
                      {"failures", lf},
                      {"cohesionless_layer", layer},
                      {"stop", la.stop_message},
                      {"wall_time_s", la.wall_time_s}};
  json pairs = json::array();
  for (const FrontsPair& p : pair_fronts_wedges(dem.events, la))
    pairs.push_back({{"dem_index", p.dem_index},
                     {"la_index", p.la_index},
                     {"dem_time_yr", p.dem_time_yr},
                     {"la_time_yr", p.la_time_yr},
                     {"time_error_rel", or_null(p.time_error_rel)},
                     {"dem_L_over_H", p.dem_L_over_H},
                     {"la_L_over_H", p.la_L_over_H},
                     {"L_error_rel", or_null(p.L_error_rel)},
                     {"dem_L_surface_over_H", p.dem_L_surface_over_H},
                     {"L_surface_error_rel", or_null(p.L_surface_error_rel)},
                     {"overlap_over_H", p.overlap_over_H}});
  out["fronts_pairs"] = pairs;
  const FrontsRate rate = dem_retreat_rate(dem.events, dem.series, H);
  const double la_crest = la.cohesionless_layer ? la.cohesionless_layer->crest_retreat_rate_m_per_yr : kNaN;
  out["fronts_rates"] = {{"dem_crest_retreat_m_per_yr", or_null(rate.crest_m_per_yr)},
                         {"from_yr", rate.from_yr},
                         {"to_yr", rate.to_yr},
                         {"points", rate.points},
                         {"vx_m_per_yr", dem.vx_m_per_yr},
                         {"vy_m_per_yr", dem.vy_m_per_yr},
                         {"la_crest_retreat_m_per_yr", or_null(la_crest)},
                         {"dem_over_vx", or_null(dem.vx_m_per_yr > 0.0 ? rate.crest_m_per_yr / dem.vx_m_per_yr : kNaN)},
                         {"dem_over_vy", or_null(dem.vy_m_per_yr > 0.0 ? rate.crest_m_per_yr / dem.vy_m_per_yr : kNaN)},
                         {"dem_over_la", or_null(la_crest > 0.0 ? rate.crest_m_per_yr / la_crest : kNaN)}};
  return out;
}

}  // namespace demla::compare
