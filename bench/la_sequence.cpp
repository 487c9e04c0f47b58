// Limit-analysis benchmark: the 10-failure sequence of the paper's cliff (vertical, phi = 34
// deg) under several optimiser settings. For each setting it prints the error of every
// failure (c/(gamma H) and L/H) against a tight-tolerance reference run, the evaluation
// counts and the wall times (first failure alone, whole sequence; median of repeats), and
// whether the targets are met: sequence < 0.1 s, first failure < 5 ms, c error < 1e-4.
// A robustness block repeats the error check on a dozen other cliffs (phi, beta).
// Everything is measured in one run of this program.
//
// Usage: demla_bench_la [--repeats N] (default 7)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "demla/la/critical.hpp"
#include "demla/la/sequence.hpp"

namespace {

using namespace demla::la;
using Clock = std::chrono::steady_clock;

constexpr double target_sequence_s = 0.1;
constexpr double target_first_s = 5e-3;
constexpr double target_rel_c = 1e-4;

struct Setting {
  std::string name;
  SearchOptions search;
};

Setting make(const std::string& name, const std::string& global, int toe_evals, int evals, const std::string& local,
             double xtol, int local_evals = 300) {
  Setting s;
  s.name = name;
  s.search.optimizer.global_algorithm = global;
  s.search.toe_global_evaluations = toe_evals;
  s.search.optimizer.global_max_evaluations = evals;
  s.search.optimizer.local_algorithm = local;
  s.search.optimizer.local_xtol_rel = xtol;
  s.search.optimizer.local_max_evaluations = local_evals;
  return s;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

SequenceScene scene_for(double phi_deg, const SearchOptions& search) {
  SequenceScene s;
  s.phi_deg = phi_deg;
  s.beta_deg = 90.0;
  s.height_m = 40.0;
  s.unit_weight_N_per_m3 = 20e3;
  s.failures = 10;
  s.search = search;
  return s;
}

struct Measured {
  SequenceResult run;
  double sequence_s = 0.0;
  double first_s = 0.0;
  int first_evals = 0;
  std::vector<double> err_c, err_l;
  double max_c = 0.0, max_l = 0.0;
  bool complete = false;
};

Measured measure(const Setting& st, const SequenceResult& ref, int repeats) {
  Measured m;
  const SequenceScene scene = scene_for(34.0, st.search);
  std::vector<double> seq_t, first_t;
  const Profile intact = initial_profile(scene);
  const double tan_phi = std::tan(34.0 * 3.14159265358979323846 / 180.0);
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    m.run = run_failure_sequence(scene);
    seq_t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    const auto t1 = Clock::now();
    const CriticalResult cr = find_critical_mechanism(intact, tan_phi, scene.height_m, st.search);
    first_t.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
    m.first_evals = cr.evaluations;
  }
  m.sequence_s = median(seq_t);
  m.first_s = median(first_t);
  m.complete = m.run.failures.size() == ref.failures.size();
  for (std::size_t k = 0; k < ref.failures.size(); ++k) {
    double ec = 1.0;
    double el = 1.0;
    if (k < m.run.failures.size()) {
      ec = std::abs(m.run.failures[k].c_over_gammaH / ref.failures[k].c_over_gammaH - 1.0);
      el = std::abs(m.run.failures[k].L_over_H / ref.failures[k].L_over_H - 1.0);
    }
    m.err_c.push_back(ec);
    m.err_l.push_back(el);
    m.max_c = std::max(m.max_c, ec);
    m.max_l = std::max(m.max_l, el);
  }
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 7;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
  }

  // Tight reference: a long global pass and a polish to the limit of double precision. A
  // second tight run with a different global algorithm checks the reference itself.
  Setting tight = make("reference DIRECT_L 3000/6000 + BOBYQA 1e-12", "GN_DIRECT_L", 3000, 6000, "LN_BOBYQA", 1e-12, 4000);
  tight.search.optimizer.local_ftol_rel = 0.0;
  Setting tight2 = make("check DIRECT 3000/6000 + SBPLX 1e-12", "GN_DIRECT", 3000, 6000, "LN_SBPLX", 1e-12, 6000);
  tight2.search.optimizer.local_ftol_rel = 0.0;
  const auto tr0 = Clock::now();
  const SequenceResult ref = run_failure_sequence(scene_for(34.0, tight.search));
  const double ref_s = std::chrono::duration<double>(Clock::now() - tr0).count();
  const SequenceResult ref2 = run_failure_sequence(scene_for(34.0, tight2.search));

  std::printf("demla limit-analysis benchmark: paper's cliff (beta = 90 deg, phi = 34 deg, H = 40 m, gamma = 20 kN/m3),\n"
              "10 successive failures; times are medians of %d repeats on this machine.\n\n", repeats);
  std::printf("Reference (%s, %.2f s, %d evaluations):\n", tight.name.c_str(), ref_s, ref.evaluations);
  std::printf("  %3s  %14s  %12s  %12s  %7s  %s\n", "#", "c/(gamma H)", "gamma H/c", "L/H", "cascade", "|rel diff| vs check run (c, L)");
  for (std::size_t k = 0; k < ref.failures.size(); ++k) {
    const auto& f = ref.failures[k];
    double dc = 1.0;
    double dl = 1.0;
    if (k < ref2.failures.size()) {
      dc = std::abs(ref2.failures[k].c_over_gammaH / f.c_over_gammaH - 1.0);
      dl = std::abs(ref2.failures[k].L_over_H / f.L_over_H - 1.0);
    }
    std::printf("  %3d  %14.10f  %12.5f  %12.8f  %7s  %.1e, %.1e\n", f.index, f.c_over_gammaH, f.gammaH_over_c,
                f.L_over_H, f.cascade ? "yes" : "no", dc, dl);
  }
  std::printf("  stop: %s\n\n", ref.stop_message.c_str());

  std::vector<Setting> settings{
      make("DIRECT_L 150/300 + BOBYQA 1e-7", "GN_DIRECT_L", 150, 300, "LN_BOBYQA", 1e-7),
      make("DIRECT_L 60/120 + BOBYQA 1e-7", "GN_DIRECT_L", 60, 120, "LN_BOBYQA", 1e-7),
      make("DIRECT_L 100/200 + BOBYQA 1e-6", "GN_DIRECT_L", 100, 200, "LN_BOBYQA", 1e-6),
      make("DIRECT_L 300/600 + BOBYQA 1e-8", "GN_DIRECT_L", 300, 600, "LN_BOBYQA", 1e-8),
      make("DIRECT 150/300 + BOBYQA 1e-7", "GN_DIRECT", 150, 300, "LN_BOBYQA", 1e-7),
      make("ORIG_DIRECT_L 150/300 + BOBYQA 1e-7", "GN_ORIG_DIRECT_L", 150, 300, "LN_BOBYQA", 1e-7),
      make("GRID 144/343 + BOBYQA 1e-7", "GRID", 144, 343, "LN_BOBYQA", 1e-7),
      make("CRS2_LM 150/300 + BOBYQA 1e-7", "GN_CRS2_LM", 150, 300, "LN_BOBYQA", 1e-7),
      make("DIRECT_L 150/300 + COBYLA 1e-7", "GN_DIRECT_L", 150, 300, "LN_COBYLA", 1e-7),
      make("DIRECT_L 150/300 + NELDERMEAD 1e-7", "GN_DIRECT_L", 150, 300, "LN_NELDERMEAD", 1e-7),
      make("DIRECT_L 150/300, no local pass", "GN_DIRECT_L", 150, 300, "none", 1e-7),
  };
  const SearchOptions defaults;

  std::vector<Measured> results;
  for (const Setting& s : settings) results.push_back(measure(s, ref, repeats));

  std::printf("Summary (targets: sequence < %.0f ms, first failure < %.0f ms, max |rel err c| < %.0e):\n",
              target_sequence_s * 1e3, target_first_s * 1e3, target_rel_c);
  std::printf("  %-38s  %8s  %8s  %8s  %9s  %9s  %9s  %s\n", "setting (toe/3-param global evals)", "evals", "first", "sequence",
              "first", "max err c", "max err L", "targets");
  std::printf("  %-38s  %8s  %8s  %8s  %9s  %9s  %9s\n", "", "(seq)", "evals", "ms", "ms", "", "");
  for (std::size_t i = 0; i < settings.size(); ++i) {
    const Measured& m = results[i];
    const bool ok = m.complete && m.sequence_s < target_sequence_s && m.first_s < target_first_s && m.max_c < target_rel_c;
    const bool is_default = settings[i].search.optimizer.global_algorithm == defaults.optimizer.global_algorithm &&
                            settings[i].search.toe_global_evaluations == defaults.toe_global_evaluations &&
                            settings[i].search.optimizer.global_max_evaluations ==
                                defaults.optimizer.global_max_evaluations &&
                            settings[i].search.optimizer.local_algorithm == defaults.optimizer.local_algorithm &&
                            settings[i].search.optimizer.local_xtol_rel == defaults.optimizer.local_xtol_rel;
    std::printf("  %-38s  %8d  %8d  %8.2f  %9.3f  %9.1e  %9.1e  %s%s\n", settings[i].name.c_str(), m.run.evaluations,
                m.first_evals, m.sequence_s * 1e3, m.first_s * 1e3, m.max_c, m.max_l, ok ? "met" : "NOT met",
                is_default ? "  <- library default" : "");
  }

  std::printf("\nPer-failure |relative error| of c/(gamma H) against the reference:\n  %-38s", "setting");
  for (std::size_t k = 0; k < ref.failures.size(); ++k) std::printf("  %7zu", k + 1);
  std::printf("\n");
  for (std::size_t i = 0; i < settings.size(); ++i) {
    std::printf("  %-38s", settings[i].name.c_str());
    for (double e : results[i].err_c) std::printf("  %7.1e", e);
    std::printf("\n");
  }
  std::printf("\nPer-failure |relative error| of L/H against the reference:\n  %-38s", "setting");
  for (std::size_t k = 0; k < ref.failures.size(); ++k) std::printf("  %7zu", k + 1);
  std::printf("\n");
  for (std::size_t i = 0; i < settings.size(); ++i) {
    std::printf("  %-38s", settings[i].name.c_str());
    for (double e : results[i].err_l) std::printf("  %7.1e", e);
    std::printf("\n");
  }

  // Robustness of the settings on other cliffs (10 failures each): a setting that lands in
  // the wrong basin shows up as an error far above the 1e-8 noise of the optimum.
  struct Case {
    double phi, beta;
  };
  const std::vector<Case> cases{{0, 90}, {10, 90}, {20, 90}, {30, 90}, {40, 90}, {45, 90},
                                {10, 70}, {20, 70}, {30, 70}, {20, 50}, {30, 50}, {5, 30}};
  std::printf("\nRobustness over %zu other cliffs (phi/beta deg: ", cases.size());
  for (const Case& c : cases) std::printf("%g/%g ", c.phi, c.beta);
  std::printf("), 10 failures each, against tight references:\n");
  std::printf("  %-38s  %12s  %22s  %10s\n", "setting", "worst err c", "failures err c > 1e-4", "total ms");
  std::vector<SequenceResult> refs;
  for (const Case& c : cases) {
    SequenceScene sc = scene_for(c.phi, tight.search);
    sc.beta_deg = c.beta;
    refs.push_back(run_failure_sequence(sc));
  }
  for (const Setting& s : settings) {
    double worst = 0.0;
    int bad = 0;
    int total = 0;
    double ms = 0.0;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      SequenceScene sc = scene_for(cases[i].phi, s.search);
      sc.beta_deg = cases[i].beta;
      const auto t0 = Clock::now();
      const SequenceResult r = run_failure_sequence(sc);
      ms += 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
      const SequenceResult& rf = refs[i];
      for (std::size_t k = 0; k < rf.failures.size(); ++k) {
        ++total;
        const double e = k < r.failures.size()
                             ? std::abs(r.failures[k].c_over_gammaH / rf.failures[k].c_over_gammaH - 1.0)
                             : 1.0;
        worst = std::max(worst, e);
        bad += e > target_rel_c ? 1 : 0;
      }
    }
    char frac[32];
    std::snprintf(frac, sizeof frac, "%d of %d", bad, total);
    std::printf("  %-38s  %12.1e  %22s  %10.1f\n", s.name.c_str(), worst, frac, ms);
  }
  return 0;
}
