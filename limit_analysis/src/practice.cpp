// Factor of safety, critical height and stability charts (see practice.hpp).
#include "demla/la/practice.hpp"

#include <boost/math/tools/roots.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <numbers>
#include <thread>

#include "validate.hpp"

namespace demla::la {

namespace {

constexpr double deg = std::numbers::pi / 180.0;

}  // namespace

void SlopeInput::validate() const {
  if (!(phi_deg >= 0.0 && phi_deg < 90.0)) detail::throw_invalid("phi_deg", phi_deg, "in [0, 90)");
  if (!(beta_deg > 0.0 && beta_deg <= 90.0)) detail::throw_invalid("beta_deg", beta_deg, "in (0, 90]");
  if (!(height_m > 0.0) || !std::isfinite(height_m)) detail::throw_invalid("height_m", height_m, "finite and > 0");
  if (!(unit_weight_N_per_m3 > 0.0) || !std::isfinite(unit_weight_N_per_m3))
    detail::throw_invalid("unit_weight_N_per_m3", unit_weight_N_per_m3, "finite and > 0");
  if (!(cohesion_Pa >= 0.0) || !std::isfinite(cohesion_Pa))
    detail::throw_invalid("cohesion_Pa", cohesion_Pa, "finite and >= 0");
  // The answers are ratios of c and gamma H: both must be normal numbers and so must c / (gamma H).
  const double gamma_h = unit_weight_N_per_m3 * height_m;
  if (!std::isfinite(gamma_h) || !(gamma_h >= std::numeric_limits<double>::min()))
    detail::throw_invalid("unit_weight_N_per_m3 * height_m", gamma_h,
                          "a normal number in Pa (gamma H overflows or underflows)");
  const double c_over = cohesion_Pa / gamma_h;
  if (cohesion_Pa > 0.0 && (!std::isfinite(c_over) || !(c_over >= std::numeric_limits<double>::min())))
    detail::throw_invalid("cohesion_Pa / (unit_weight_N_per_m3 * height_m)", c_over,
                          "a normal number (c / (gamma H) overflows or underflows)");
  search.validate();
}

FirstFailure first_failure(double phi_deg, double beta_deg, const SearchOptions& search) {
  SequenceScene s;
  s.phi_deg = phi_deg;
  s.beta_deg = beta_deg;
  s.height_m = 1.0;  // in units of H: N does not depend on H
  s.unit_weight_N_per_m3 = 1.0;
  s.failures = 1;
  s.search = search;
  const SequenceResult r = run_failure_sequence(s);
  FirstFailure f;
  f.stop = r.stop;
  f.evaluations = r.evaluations;
  f.message = r.stop_message;
  if (r.unbounded_failure && r.failures.empty()) {
    f.found = true;
    f.extent = Extent::infinite_size;
    f.c_over_gammaH = r.unbounded_failure->c_over_gammaH;
    f.pass = "deep_circle";
    return f;
  }
  if (r.failures.empty()) {
    if (r.stop == StopReason::unbounded_cohesion) f.extent = Extent::unbounded;
    return f;
  }
  const FailureRecord& rec = r.failures.front();
  f.found = true;
  f.c_over_gammaH = rec.c_over_gammaH;
  f.L_over_H = rec.L_over_H;
  f.mechanism = rec.mechanism;
  f.pass = rec.search.pass;
  f.at_search_bound = rec.at_search_bound;
  return f;
}

FactorOfSafetyResult factor_of_safety(const SlopeInput& in) {
  in.validate();
  FactorOfSafetyResult res;
  const double tan_phi = std::tan(in.phi_deg * deg);
  const double gamma_h = in.unit_weight_N_per_m3 * in.height_m;
  const double kh = in.search.kh;
  // The resultant body force is turned by psi: the face fails like one psi steeper.
  const double psi = std::atan(kh);
  const double beta_eff = in.beta_deg * deg + psi;

  // N at the slope's own phi: the first failure of uniform weathering.
  if (face_needs_cohesion(in.phi_deg, in.beta_deg, kh)) {
    res.at_own_strength = first_failure(in.phi_deg, in.beta_deg, in.search);
    res.evaluations += res.at_own_strength.evaluations;
    ++res.iterations;
    if (res.at_own_strength.found) res.critical_cohesion_Pa = res.at_own_strength.c_over_gammaH * gamma_h;
  }

  // F lies in (f_min, f_max]: f_min where phi_F reaches the face's effective angle (the infinite
  // slope), f_max where tan(phi_F) falls to kh (the level ground fails beyond).
  const double f_min = beta_eff < 0.5 * std::numbers::pi ? tan_phi / std::tan(beta_eff) : 0.0;
  const double f_max = kh > 0.0 ? tan_phi / kh : std::numeric_limits<double>::infinity();
  auto finish = [&](double f, FactorLimit limit, const FirstFailure& crit, std::string msg) {
    res.found = true;
    res.factor = f;
    res.limit = limit;
    res.phi_factored_deg = f > 0.0 ? std::atan(tan_phi / f) / deg : 90.0;
    res.cohesion_factored_Pa = f > 0.0 ? in.cohesion_Pa / f : 0.0;
    res.critical = crit;
    res.message = std::move(msg);
    return res;
  };
  const std::string level_ground =
      "the level ground fails at F = tan(phi) / kh, whatever its cohesion (tan(phi_F) < kh: mechanisms of "
      "unbounded size)";
  if (tan_phi == 0.0 && kh > 0.0) {
    res = finish(0.0, FactorLimit::level_ground, FirstFailure{},
                 "phi = 0 with kh > 0: " + level_ground + ": F = 0");
    res.phi_factored_deg = 0.0;
    return res;
  }
  if (in.cohesion_Pa == 0.0) {
    if (!(f_min > 0.0)) {  // a face at beta + psi >= 90 deg without cohesion: no strength reduction helps
      res = finish(0.0, FactorLimit::infinite_slope, FirstFailure{},
                   kh > 0.0 ? "no cohesion: a face at beta + atan(kh) >= 90 deg cannot stand (F = 0)"
                            : "no cohesion: a vertical face cannot stand (F = 0)");
      res.phi_factored_deg = in.phi_deg;
      return res;
    }
    return finish(f_min, FactorLimit::infinite_slope, FirstFailure{},
                  kh > 0.0 ? "cohesionless: F = tan(phi) / tan(beta + atan(kh)) (infinite slope, pseudo-static)"
                           : "cohesionless: F = tan(phi) / tan(beta) (infinite slope)");
  }

  // g(u) = ln(c / (gamma H)) - u - ln N(phi_F, beta) with F = e^u: falls monotonically in u,
  // its root is ln F. Each evaluation is one first-failure search at the factored friction.
  const double log_c = std::log(in.cohesion_Pa / gamma_h);
  const double u_min = f_min > 0.0 ? std::log(f_min) : -std::numeric_limits<double>::infinity();
  const double u_max = std::log(f_max);  // +inf without kh
  FirstFailure last;
  bool failed = false;
  std::string fail_message;
  auto g = [&](double u) {
    const double phi_f = std::atan(tan_phi * std::exp(-u)) / deg;
    // At (or, by rounding, past) phi_F = beta + atan(kh) the face stands without cohesion:
    // N = 0, g = +inf.
    if (!face_needs_cohesion(phi_f, in.beta_deg, kh)) return std::numeric_limits<double>::max();
    FirstFailure ff = first_failure(phi_f, in.beta_deg, in.search);
    ++res.iterations;
    res.evaluations += ff.evaluations;
    if (!ff.found) {
      failed = true;
      fail_message = "no critical mechanism at phi_F = " + text::significant(phi_f) + " deg: " + ff.message;
      return std::numeric_limits<double>::quiet_NaN();
    }
    last = ff;
    return log_c - u - std::log(ff.c_over_gammaH);
  };

  // The first point: F = 1, where a check usually sits (when c is the critical cohesion itself,
  // to rounding, F = 1 exactly), unless F = 1 is outside (f_min, f_max).
  double u0 = 0.0;
  double g0 = 0.0;
  if (u_max <= 0.0) {
    u0 = std::isfinite(u_min) ? 0.5 * (u_min + u_max) : u_max - 0.5;
    g0 = g(u0);
  } else if (u_min >= 0.0) {
    u0 = std::isfinite(u_max) ? 0.5 * (u_min + u_max) : u_min + 0.5;
    g0 = g(u0);
  } else {
    g0 = res.at_own_strength.found ? log_c - std::log(res.at_own_strength.c_over_gammaH) : g(0.0);
  }
  if (failed) {
    res.message = fail_message;
    return res;
  }
  if (u0 == 0.0 && std::abs(g0) <= 1e-12)
    return finish(1.0, FactorLimit::root, res.at_own_strength, "c is the critical cohesion: F = 1");

  // Bracket the root: upwards by doubling steps in u (towards u_max by halving the distance
  // to it; no root before it: F = f_max); downwards towards u_min (phi_F -> beta + psi, where
  // N -> 0 and g -> +inf) by halving the distance to it.
  double ua = u0, ga = g0, ub = u0, gb = g0;
  double step = 0.5;
  for (int k = 0; k < 200; ++k) {
    if (g0 > 0.0) {
      ua = ub;
      ga = gb;
      if (std::isfinite(u_max)) {
        if (u_max - ua <= 1e-10 * std::max(1.0, std::abs(u_max)))
          return finish(f_max, FactorLimit::level_ground, FirstFailure{}, level_ground);
        ub = ua + 0.5 * (u_max - ua);
      } else {
        ub = ua + step;
        step *= 2.0;
      }
      gb = g(ub);
      if (failed || gb <= 0.0) break;
    } else {
      ub = ua;
      gb = ga;
      ua = std::isfinite(u_min) ? u_min + 0.5 * (ub - u_min) : ub - step;
      step *= 2.0;
      ga = g(ua);
      if (failed || ga >= 0.0) break;
    }
  }
  if (failed) {
    res.message = fail_message;
    return res;
  }
  if (!(ga >= 0.0 && gb <= 0.0)) {
    res.message = "the factor of safety could not be bracketed";
    return res;
  }
  if (ga == 0.0) return finish(std::exp(ua), FactorLimit::root, last, "root found while bracketing");
  if (gb == 0.0) return finish(std::exp(ub), FactorLimit::root, last, "root found while bracketing");

  // TOMS 748 on the bracket, to 1e-10 in ln F (N itself is known to the optimiser's
  // tolerance, about 1e-7 relative: F is as good as that).
  std::uintmax_t max_iter = 100;
  const auto tol = [](double a, double b) { return std::abs(b - a) <= 1e-10; };
  const auto [lo, hi] = boost::math::tools::toms748_solve(g, ua, ub, ga, gb, tol, max_iter);
  if (failed) {
    res.message = fail_message;
    return res;
  }
  const double u = 0.5 * (lo + hi);
  g(u);  // the mechanism at the root itself
  if (failed) {
    res.message = fail_message;
    return res;
  }
  return finish(std::exp(u), FactorLimit::root, last,
                "strength reduction root, " + std::to_string(res.iterations) + " searches");
}

CriticalHeightResult critical_height(const SlopeInput& in) {
  in.validate();
  CriticalHeightResult res;
  if (!face_needs_cohesion(in.phi_deg, in.beta_deg, in.search.kh)) {
    res.message = in.search.kh > 0.0 ? "beta + atan(kh) <= phi: the slope stands at any height without cohesion"
                                     : "beta <= phi: the slope stands at any height without cohesion";
    return res;
  }
  res.first = first_failure(in.phi_deg, in.beta_deg, in.search);
  if (!res.first.found) {
    res.message = res.first.message;
    return res;
  }
  res.found = true;
  res.gammaH_over_c = 1.0 / res.first.c_over_gammaH;
  res.height_m = in.cohesion_Pa / (in.unit_weight_N_per_m3 * res.first.c_over_gammaH);
  res.message = "H_cr = c / (gamma N)";
  return res;
}

void ChartGrid::validate() const {
  if (phi_deg.empty()) throw std::invalid_argument("phi_deg: must hold at least one value");
  if (beta_deg.empty()) throw std::invalid_argument("beta_deg: must hold at least one value");
  for (double p : phi_deg)
    if (!(p >= 0.0 && p < 90.0)) detail::throw_invalid("phi_deg", p, "in [0, 90)");
  for (double b : beta_deg)
    if (!(b > 0.0 && b <= 90.0)) detail::throw_invalid("beta_deg", b, "in (0, 90]");
  if (threads < 0 || threads > 1024) detail::throw_invalid("threads", threads, "in [0, 1024]");
  search.validate();
}

ChartResult stability_chart(const ChartGrid& grid) {
  grid.validate();
  const auto t0 = std::chrono::steady_clock::now();
  ChartResult res;
  const std::size_t nb = grid.beta_deg.size();
  res.points.resize(grid.phi_deg.size() * nb);
  for (std::size_t i = 0; i < grid.phi_deg.size(); ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      ChartPoint& p = res.points[i * nb + j];
      p.phi_deg = grid.phi_deg[i];
      p.beta_deg = grid.beta_deg[j];
      p.applicable = face_needs_cohesion(p.phi_deg, p.beta_deg, grid.search.kh);
    }
  // A pool of workers takes points in turn; each point is independent and deterministic.
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int threads = static_cast<int>(std::min<std::size_t>(grid.threads > 0 ? grid.threads : hw, res.points.size()));
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex progress_mutex;
  auto work = [&]() {
    for (std::size_t k = next++; k < res.points.size(); k = next++) {
      ChartPoint& p = res.points[k];
      if (p.applicable) p.first = first_failure(p.phi_deg, p.beta_deg, grid.search);
      if (grid.progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        grid.progress(++done, res.points.size());
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const ChartPoint& p : res.points) res.evaluations += p.first.evaluations;
  res.threads_used = std::max(threads, 1);
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace demla::la
