// The verdict over packings (verdict.hpp): per failure, quantity and reference, the mean
// relative error with its 95 % interval and the verdict word.
#include "demla/compare/verdict.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include <boost/math/distributions/students_t.hpp>

#include "demla/compare/comparison.hpp"

namespace demla::compare {

using nlohmann::json;

namespace {

double num(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

// A profile search's entry that found its mechanism.
bool found(const json& e) { return e.is_object() && e.contains("found") && e["found"].is_boolean() && e["found"].get<bool>(); }

// One packing's figures for a row.
struct Sample {
  double dem = 0.0, ref = 0.0;
  double bracket_rel = 0.0;        // (c_stand - c_fail) / c_stand
  double phi_lo = 0.0, phi_hi = 0.0;  // the reference's relative phi band (pure LA, c and L)
  double resolution_rel = 0.0;     // r_max / H / reference (L)
  double window_lo = std::nan(""), window_hi = std::nan("");  // the LA's L window, relative (pure LA, L)
};

}  // namespace

json packing_verdicts(const std::vector<json>& reports, const VerdictOptions& o) {
  json out = {{"packings", reports.size()},
              {"targets", {{"c_over_gammaH", o.target_c_rel}, {"L_over_H", o.target_L_rel}}},
              {"method",
               "per packing the signed relative error (DEM - reference) / reference; the mean's 95 % interval adds in "
               "quadrature, side by side: the packing scatter (Student t), the calibration's band on c per c_mu (c) and "
               "on phi (the pure LA's and the LA on the DEM's profile, c and L), the onset bracket's width below the standing end (c), half a crest "
               "strip r_max / H (L); "
               "disagrees: 0 outside the interval; unresolved: half-width above the target; else agrees"}};
  json rows = json::array();
  int max_k = 0;
  for (const json& r : reports) {
    if (!r.contains("dem")) continue;
    for (const json& e : r["dem"]["failures"]) {
      if (e.contains("failure") && e["failure"].is_number_integer()) max_k = std::max(max_k, e["failure"].get<int>());
    }
  }
  for (int k = 1; k <= max_k; ++k) {
    for (const char* q : {"c_over_gammaH", "L_over_H"}) {
      const bool is_c = std::string(q) == "c_over_gammaH";
      for (const char* ref : {"la", "la_on_dem_profile", "la_tension_cutoff"}) {
        const bool pure = std::string(ref) == "la";
        const bool cutoff = std::string(ref) == "la_tension_cutoff";
        std::vector<Sample> s;
        double cal_lo = 0.0, cal_hi = 0.0;
        for (const json& r : reports) {
          const json* d = report_dem_failure(r, k);
          if (!d) continue;
          const json none;
          const json* lf = pure     ? report_failure(r, "la", (*d)["la_index"])
                           : cutoff ? report_failure(r, "la_tension_cutoff", d->contains("la_tension_cutoff_index")
                                                                                 ? (*d)["la_tension_cutoff_index"]
                                                                                 : none)
                                    : report_failure(r, "la_on_dem_profile", (*d)["index"]);
          if (!lf || (!pure && !cutoff && !found(*lf))) continue;
          Sample x;
          x.dem = num(*d, q);
          x.ref = num(*lf, q);
          if (!std::isfinite(x.dem) || !std::isfinite(x.ref) || x.ref == 0.0) continue;
          if (is_c && d->contains("c_bracket") && (*d)["c_bracket"].size() == 2) {
            const double lo = (*d)["c_bracket"][0].get<double>(), hi = (*d)["c_bracket"][1].get<double>();
            x.bracket_rel = hi > 0.0 ? (hi - lo) / hi : 0.0;
          }
          // The LA's value at the ends of the calibration's phi band, c or L/H (the pure LA's
          // and the LA on the DEM's profile).
          const char* phi_key = is_c ? "c_over_gammaH_phi_ci" : "L_over_H_phi_ci";
          if (!cutoff && lf->contains(phi_key)) {
            x.phi_lo = (*lf)[phi_key][0].get<double>() / x.ref - 1.0;
            x.phi_hi = (*lf)[phi_key][1].get<double>() / x.ref - 1.0;
          }
          if (!is_c && pure && lf->contains("L_over_H_window")) {
            x.window_lo = (*lf)["L_over_H_window"][0].get<double>() / x.ref - 1.0;
            x.window_hi = (*lf)["L_over_H_window"][1].get<double>() / x.ref - 1.0;
          }
          if (!is_c && r.contains("scene") && r["scene"].contains("r_max_m")) {
            x.resolution_rel = num(r["scene"], "r_max_m") / num(r["scene"], "height_m") / x.ref;
          }
          if (is_c && r.contains("calibration_band")) {
            cal_lo = r["calibration_band"]["c_rel_ci"][0].get<double>();
            cal_hi = r["calibration_band"]["c_rel_ci"][1].get<double>();
          }
          s.push_back(x);
        }
        if (s.empty()) continue;
        const double n = static_cast<double>(s.size());
        double me = 0.0, md = 0.0, mr = 0.0, mb = 0.0, mp_lo = 0.0, mp_hi = 0.0, mres = 0.0;
        for (const Sample& x : s) {
          me += (x.dem / x.ref - 1.0) / n;
          md += x.dem / n;
          mr += x.ref / n;
          mb += x.bracket_rel / n;
          mp_lo += x.phi_lo / n;
          mp_hi += x.phi_hi / n;
          mres += x.resolution_rel / n;
        }
        double ve = 0.0, vd = 0.0;
        for (const Sample& x : s) {
          ve += std::pow(x.dem / x.ref - 1.0 - me, 2);
          vd += std::pow(x.dem - md, 2);
        }
        const double sd_e = s.size() > 1 ? std::sqrt(ve / (n - 1.0)) : std::nan("");
        const double sd_d = s.size() > 1 ? std::sqrt(vd / (n - 1.0)) : std::nan("");
        // The parts, as half-widths of the error's interval below and above the mean.
        const double pack =
            s.size() > 1 ? boost::math::quantile(boost::math::students_t(n - 1.0), 0.975) * sd_e / std::sqrt(n) : 0.0;
        // e = D / R - 1: D scaled by (1 + b) moves e by b (1 + e); R by (1 + r), by -r (1 + e).
        const double g = 1.0 + me;
        const double cal_dn = std::hypot(std::abs(cal_lo) * g, std::max(0.0, mp_hi) * g);
        const double cal_up = std::hypot(std::max(0.0, cal_hi) * g, std::abs(std::min(0.0, mp_lo)) * g);
        const double br = mb * g;
        const double res = mres;
        const double lo_h = std::sqrt(pack * pack + cal_dn * cal_dn + br * br + res * res);
        const double hi_h = std::sqrt(pack * pack + cal_up * cal_up + res * res);
        const double e_lo = me - lo_h, e_hi = me + hi_h;
        const double target = is_c ? o.target_c_rel : o.target_L_rel;
        // Of several packings only one has this row: its scatter is unknown, nothing is decided.
        const bool scatter_unknown = reports.size() > 1 && s.size() < 2;
        const std::string verdict = scatter_unknown                ? "unresolved"
                                    : (e_lo > 0.0 || e_hi < 0.0)   ? "disagrees"
                                    : 0.5 * (e_hi - e_lo) > target ? "unresolved"
                                                                   : "agrees";
        auto or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
        // The LA's own L window (1 %), as errors: the retreats the LA cannot tell from its critical
        // one; the mean over the packings' paired failures.
        double wlo = 0.0, whi = 0.0;
        bool window = true;
        for (const Sample& x : s) {
          window = window && std::isfinite(x.window_lo);
          wlo += x.window_lo / n;
          whi += x.window_hi / n;
        }
        rows.push_back({{"failure", k},
                        {"quantity", q},
                        {"reference", ref},
                        {"packings", s.size()},
                        {"dem_mean", md},
                        {"dem_sd", or_null(sd_d)},
                        {"reference_mean", mr},
                        {"error", me},
                        {"error_sd", or_null(sd_e)},
                        {"error_ci", {e_lo, e_hi}},
                        {"ci_lo", mr * (1.0 + e_lo)},
                        {"ci_hi", mr * (1.0 + e_hi)},
                        {"parts",
                         {{"packing", {pack, pack}},
                          {"calibration", {cal_dn, cal_up}},
                          {"bracket", {br, 0.0}},
                          {"resolution", {res, res}}}},
                        {"verdict", verdict},
                        {"la_window_error", window ? json::array({wlo, whi}) : json(nullptr)},
                        {"error_within_la_window", window ? json(me >= wlo && me <= whi) : json(nullptr)},
                        {"note", scatter_unknown     ? json("one packing of " + std::to_string(reports.size()) +
                                                            " has it: the packing scatter is unknown")
                                 : reports.size() == 1 ? json("one packing: its interval holds no packing scatter")
                                                       : json("")}});
      }
    }
  }
  out["verdicts"] = rows;
  return out;
}

}  // namespace demla::compare
