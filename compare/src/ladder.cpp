// Error against run time: the ladder's rungs, rows and Pareto front (ladder.hpp).
#include "demla/compare/ladder.hpp"

#include "demla/compare/figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include <boost/math/statistics/univariate_statistics.hpp>

namespace demla::compare {

using nlohmann::json;

namespace {

std::string short_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

std::vector<Rung> ladder_rungs(const RunSpec& base, const LadderOptions& options) {
  if (options.seeds < 1) throw std::invalid_argument("ladder seeds must be >= 1, got " + std::to_string(options.seeds));
  std::vector<Rung> rungs;
  for (double lambda : options.lambdas) {
    if (!(lambda > 0.0) || !std::isfinite(lambda)) throw std::invalid_argument("ladder lambda " + short_num(lambda) + " must be > 0");
    for (int k = 0; k < options.seeds; ++k) {
      Rung r;
      r.lambda = lambda;
      r.name = "lambda-" + short_num(lambda);
      r.run = base;
      r.run.set.push_back("cliff.lambda=" + short_num(lambda));
      if (k > 0) {
        const std::uint64_t seed = options.first_seed + static_cast<std::uint64_t>(k);
        r.name += "-seed-" + std::to_string(seed);
        r.run.set.push_back("cliff.seed=" + std::to_string(seed));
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
      r.name = "lambda-" + short_num(lambda) + "-" + v.label + "-" + short_num(v.value);
      r.run = base;
      r.run.set.push_back("cliff.lambda=" + short_num(lambda));
      r.run.set.push_back(std::string(v.key) + "=" + short_num(v.value));
      r.settings[v.key] = v.value;
      rungs.push_back(r);
    }
  }
  return rungs;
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

json ladder_by_lambda(const json& rows) {
  // Groups in the rows' order of first appearance; each a list of (error c, error L, time).
  std::vector<double> order;
  std::map<double, std::vector<std::array<double, 3>>> groups;
  for (const json& r : rows) {
    const json& st = r.contains("settings") ? r["settings"] : json::object();
    const bool resolution = st.empty() || (st.size() == 1 && st.contains("cliff.seed"));
    if (!resolution || !r.contains("error_c_first") || !r["error_c_first"].is_number()) continue;
    const double lambda = r.value("lambda", 0.0);
    if (!groups.count(lambda)) order.push_back(lambda);
    const json& el = r.contains("error_L_rel") ? r["error_L_rel"] : json::array();
    const double e_l = el.is_array() && !el.empty() && el[0].is_number() ? el[0].get<double>() : std::nan("");
    groups[lambda].push_back({r["error_c_first"].get<double>(), e_l, r.value("wall_time_s", 0.0)});
  }
  json out = json::array();
  for (double lambda : order) {
    const auto& g = groups[lambda];
    std::vector<double> ec, el;
    double t = 0.0;
    for (const auto& v : g) {
      ec.push_back(v[0]);
      if (std::isfinite(v[1])) el.push_back(v[1]);
      t += v[2];
    }
    json row = {{"lambda", lambda}, {"runs", g.size()}};
    if (ec.size() >= 2) {
      const auto [mean, var] = boost::math::statistics::mean_and_sample_variance(ec);
      row["mean_error_c_first"] = mean;
      row["sd_error_c_first"] = std::sqrt(var);
    } else {
      row["mean_error_c_first"] = ec[0];
      row["sd_error_c_first"] = nullptr;
    }
    row["min_error_c_first"] = *std::min_element(ec.begin(), ec.end());
    row["max_error_c_first"] = *std::max_element(ec.begin(), ec.end());
    row["mean_error_L_first"] = el.empty() ? json(nullptr) : json(boost::math::statistics::mean(el));
    row["mean_wall_time_s"] = t / static_cast<double>(g.size());
    out.push_back(row);
  }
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
