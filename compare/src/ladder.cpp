// Error against run time: the ladder's rungs, rows and Pareto front (ladder.hpp).
#include "demla/compare/ladder.hpp"

#include "demla/compare/figures.hpp"
#include "demla/text/number.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>

#include <boost/math/distributions/students_t.hpp>
#include <boost/math/statistics/univariate_statistics.hpp>

namespace demla::compare {

using nlohmann::json;

std::vector<Rung> ladder_rungs(const RunSpec& base, const LadderOptions& options) {
  if (options.seeds < 1) throw std::invalid_argument("ladder seeds must be >= 1, got " + std::to_string(options.seeds));
  std::vector<Rung> rungs;
  for (double lambda : options.lambdas) {
    if (!(lambda > 0.0) || !std::isfinite(lambda)) throw std::invalid_argument("ladder lambda " + text::significant(lambda) + " must be > 0");
    for (int k = 0; k < options.seeds; ++k) {
      Rung r;
      r.lambda = lambda;
      r.name = "lambda-" + text::significant(lambda);
      r.run = base;
      const std::string lambda_set = "cliff.lambda=" + text::significant(lambda);
      if (options.lambda_override) {
        r.run.set.push_back(lambda_set);
      } else {
        r.legacy_set = base.set;  // before 2026-12-25 a packing's rung named its lambda too
        r.legacy_set->push_back(lambda_set);
      }
      if (k > 0) {
        const std::uint64_t seed = options.first_seed + static_cast<std::uint64_t>(k);
        r.name += "-seed-" + std::to_string(seed);
        r.run.set.push_back("cliff.seed=" + std::to_string(seed));
        if (r.legacy_set) r.legacy_set->push_back("cliff.seed=" + std::to_string(seed));
        r.settings["cliff.seed"] = seed;
      }
      rungs.push_back(r);
    }
  }
  if (options.settings_rungs && !options.lambdas.empty()) {
    // The settings that trade time for accuracy, each varied alone at the coarsest lambda.
    struct Variant {
      const char* key;
      const char* label;
      double value;
    };
    static const Variant variants[] = {
        {"weathering.tolerance_rel", "tolerance", 0.05},      {"weathering.tolerance_rel", "tolerance", 0.0025},
        {"weathering.settle_crossings", "settle", 5.0},       {"weathering.settle_crossings", "settle", 20.0},
        {"preparation.time_step_safety", "safety", 0.15},     {"preparation.time_step_safety", "safety", 0.5},
    };
    const double lambda = options.lambdas.front();
    for (const Variant& v : variants) {
      Rung r;
      r.lambda = lambda;
      r.name = "lambda-" + text::significant(lambda) + "-" + v.label + "-" + text::significant(v.value);
      r.run = base;
      r.run.set.push_back("cliff.lambda=" + text::significant(lambda));
      r.run.set.push_back(std::string(v.key) + "=" + text::significant(v.value));
      r.settings[v.key] = v.value;
      rungs.push_back(r);
    }
  }
  return rungs;
}

Rung added_rung(const json& report) {
  const json scene = report.is_object() && report.contains("scene") ? report["scene"] : json();
  if (!scene.is_object() || !scene.contains("lambda") || !scene["lambda"].is_number()) {
    throw std::invalid_argument("not a demla compare report: no scene.lambda");
  }
  Rung r;
  r.lambda = scene["lambda"].get<double>();
  r.name = "lambda-" + text::significant(r.lambda);
  for (const json& o : scene.value("overrides", json::array())) {
    const std::string kv = o.is_string() ? o.get<std::string>() : std::string();
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) throw std::invalid_argument("override '" + kv + "' is not KEY=VALUE");
    const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
    if (key == "cliff.lambda") continue;
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    const bool number = !value.empty() && end && *end == '\0';
    if (key == "cliff.seed" && number) {
      r.settings[key] = static_cast<std::uint64_t>(v);
      r.name += "-seed-" + value;
    } else {
      r.settings[key] = number ? json(v) : json(value);
      r.name += "-" + key + "-" + value;
    }
  }
  return r;
}

json rung_row(const Rung& rung, const json& report) {
  json row = {{"name", rung.name}, {"lambda", rung.lambda}, {"settings", rung.settings}};
  row["particles"] = report["scene"].value("particles", 0);
  row["wall_time_s"] = report["dem"].value("wall_time_s", 0.0);
  row["failures"] = report["dem"]["failures"].size();
  json ec = json::array(), el = json::array();
  double sum = 0.0;
  int n = 0;
  for (const json& p : report["pairs"]) {
    const json& e = p["errors"];
    const bool has_c = e.contains("c_over_gammaH_vs_la") && e["c_over_gammaH_vs_la"].is_number();
    ec.push_back(has_c ? e["c_over_gammaH_vs_la"] : json(nullptr));
    el.push_back(e.contains("L_over_H_vs_la") ? e["L_over_H_vs_la"] : json(nullptr));
    if (has_c) {
      sum += std::abs(e["c_over_gammaH_vs_la"].get<double>());
      ++n;
    }
  }
  row["error_c_rel"] = ec;
  row["error_L_rel"] = el;
  row["error_c_first"] = ec.empty() ? json(nullptr) : ec[0];
  row["mean_abs_error_c"] = n > 0 ? json(sum / n) : json(nullptr);
  return row;
}

bool is_resolution_row(const json& row) {
  if (!row.is_object()) return false;
  const json st = row.contains("settings") ? row["settings"] : json::object();
  const bool resolution = !st.is_object() || st.empty() || (st.size() == 1 && st.contains("cliff.seed"));
  return resolution && row.contains("error_c_first") && row["error_c_first"].is_number();
}

namespace {

// One resolution rung's figures: a row whose settings are empty or only a seed, with a
// first-failure error. L is NaN when the row has no first L/H error.
struct ResolutionPoint {
  double lambda, error_c_first, error_L_first, wall_time_s;
};

std::vector<ResolutionPoint> resolution_points(const json& rows) {
  std::vector<ResolutionPoint> pts;
  for (const json& r : rows) {
    if (!is_resolution_row(r)) continue;
    const json& el = r.contains("error_L_rel") ? r["error_L_rel"] : json::array();
    const double e_l = el.is_array() && !el.empty() && el[0].is_number() ? el[0].get<double>() : std::nan("");
    pts.push_back({r.value("lambda", 0.0), r["error_c_first"].get<double>(), e_l, r.value("wall_time_s", 0.0)});
  }
  return pts;
}

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom.
double t975(double dof) { return boost::math::quantile(boost::math::students_t(dof), 0.975); }

}  // namespace

json ladder_by_lambda(const json& rows) {
  // Groups in the rows' order of first appearance.
  std::vector<double> order;
  std::map<double, std::vector<ResolutionPoint>> groups;
  for (const ResolutionPoint& p : resolution_points(rows)) {
    if (!groups.count(p.lambda)) order.push_back(p.lambda);
    groups[p.lambda].push_back(p);
  }
  json out = json::array();
  for (double lambda : order) {
    const auto& g = groups[lambda];
    std::vector<double> ec, el;
    double t = 0.0, sq = 0.0;
    for (const ResolutionPoint& v : g) {
      ec.push_back(v.error_c_first);
      sq += v.error_c_first * v.error_c_first;
      if (std::isfinite(v.error_L_first)) el.push_back(v.error_L_first);
      t += v.wall_time_s;
    }
    const double n = static_cast<double>(ec.size());
    json row = {{"lambda", lambda}, {"runs", g.size()}};
    if (ec.size() >= 2) {
      const auto [mean, var] = boost::math::statistics::mean_and_sample_variance(ec);
      const double half = t975(n - 1.0) * std::sqrt(var / n);
      row["mean_error_c_first"] = mean;
      row["sd_error_c_first"] = std::sqrt(var);
      row["ci95_low_error_c_first"] = mean - half;
      row["ci95_high_error_c_first"] = mean + half;
    } else {
      row["mean_error_c_first"] = ec[0];
      row["sd_error_c_first"] = nullptr;
      row["ci95_low_error_c_first"] = nullptr;
      row["ci95_high_error_c_first"] = nullptr;
    }
    row["min_error_c_first"] = *std::min_element(ec.begin(), ec.end());
    row["max_error_c_first"] = *std::max_element(ec.begin(), ec.end());
    row["rms_error_c_first"] = std::sqrt(sq / n);
    row["mean_error_L_first"] = el.empty() ? json(nullptr) : json(boost::math::statistics::mean(el));
    row["mean_wall_time_s"] = t / static_cast<double>(g.size());
    out.push_back(row);
  }
  return out;
}

json ladder_trend(const json& rows) {
  // Ordinary least squares y = a + b x, x = log10(lambda), y = |error|; the slope's standard
  // error s / sqrt(Sxx) with s^2 the residual variance on n - 2 degrees of freedom.
  const std::vector<ResolutionPoint> pts = resolution_points(rows);
  std::vector<double> lambdas;
  for (const ResolutionPoint& p : pts) {
    if (std::find(lambdas.begin(), lambdas.end(), p.lambda) == lambdas.end()) lambdas.push_back(p.lambda);
  }
  json out = {{"points", pts.size()}, {"lambdas", lambdas.size()}, {"slope_per_decade", nullptr},
              {"slope_ci95_low", nullptr}, {"slope_ci95_high", nullptr}, {"verdict", "too few runs"}};
  if (pts.size() < 3 || lambdas.size() < 2) return out;
  const double n = static_cast<double>(pts.size());
  double mx = 0.0, my = 0.0;
  for (const ResolutionPoint& p : pts) {
    mx += std::log10(p.lambda) / n;
    my += std::abs(p.error_c_first) / n;
  }
  double sxx = 0.0, sxy = 0.0;
  for (const ResolutionPoint& p : pts) {
    const double dx = std::log10(p.lambda) - mx;
    sxx += dx * dx;
    sxy += dx * (std::abs(p.error_c_first) - my);
  }
  const double b = sxy / sxx, a = my - b * mx;
  double sse = 0.0;
  for (const ResolutionPoint& p : pts) {
    const double r = std::abs(p.error_c_first) - (a + b * std::log10(p.lambda));
    sse += r * r;
  }
  const double half = t975(n - 2.0) * std::sqrt(sse / (n - 2.0) / sxx);
  out["slope_per_decade"] = b;
  out["slope_ci95_low"] = b - half;
  out["slope_ci95_high"] = b + half;
  out["verdict"] = b - half > 0.0 ? "falling" : (b + half < 0.0 ? "rising" : "not resolved");
  return out;
}

void mark_pareto(json& rows) {
  // figures.hpp's pareto_front over (wall time, |error of the first failure's c/(gamma H)|);
  // a row without an error is NaN there, never on the front.
  std::vector<TimeErrorPoint> pts;
  for (const json& r : rows) {
    const bool has = r.contains("error_c_first") && r["error_c_first"].is_number();
    pts.push_back({r.value("wall_time_s", 0.0), has ? std::abs(r["error_c_first"].get<double>()) : std::nan("")});
  }
  for (json& r : rows) r["pareto"] = false;
  for (std::size_t i : pareto_front(pts)) rows[i]["pareto"] = true;
}

}  // namespace demla::compare
