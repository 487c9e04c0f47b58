// The biaxial test's cost and figures (not a test): one specimen (the paper's by default:
// 0.2 m box, r 1.5-4.5 mm, n 0.16, k 5e4 kN/m, 5 % damping), isotropic compression to p, then
// the biaxial loading to ed_max at each of a few axial strain rates, every one from the same
// isotropic state. Prints per phase the wall time and steps, and per rate the peak t, s, phi =
// asin(t / s) (the macro friction angle if c = 0), the flags and the quasi-static check.
//
//   demla_bench_biaxial [--side M] [--p-kPa P] [--tan T] [--ed-max E] [--threads N]
//                       [--seed S] [--record N] [--rates R1,R2,...] [--curve]
// --curve prints the t-ed / ev-ed series of each rate (every record).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "demla/experiments/biaxial.hpp"

using namespace demla::dem;

int main(int argc, char** argv) {
  BiaxialSpec spec;
  std::vector<double> rates = {2.0, 1.0, 0.5};
  bool curve = false;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    auto val = [&]() -> const char* {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (k == "--side") spec.box_side_m = std::atof(val());
    else if (k == "--p-kPa") spec.confining_pressure_Pa = 1e3 * std::atof(val());
    else if (k == "--tan") spec.tan_phi_mu = std::atof(val());
    else if (k == "--ed-max") spec.ed_max = std::atof(val());
    else if (k == "--threads") spec.threads = std::atoi(val());
    else if (k == "--seed") spec.seed = std::strtoull(val(), nullptr, 10);
    else if (k == "--record") spec.record_every_steps = std::strtoull(val(), nullptr, 10);
    else if (k == "--curve") curve = true;
    else if (k == "--rates") {
      rates.clear();
      std::stringstream ss(val());
      std::string item;
      while (std::getline(ss, item, ',')) rates.push_back(std::atof(item.c_str()));
    } else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  std::printf("load average %s; box %.3g m, p %.4g kPa, tan_phi_mu %.3g, ed_max %.3g, threads %d\n",
              demla::bench::loadavg().c_str(), spec.box_side_m, spec.confining_pressure_Pa / 1e3, spec.tan_phi_mu,
              spec.ed_max, spec.threads);
  Specimen sp = build_biaxial_specimen(spec);
  const ExpansionReport& g = sp.report;
  std::printf("specimen: %u discs, porosity %.4f, %llu steps, %.2f s, mean wall stress %.4g kPa, dt %.3g s\n", g.discs,
              g.porosity, static_cast<unsigned long long>(g.steps), g.seconds, g.mean_wall_stress_Pa / 1e3,
              sp.state.dt_s);
  const IsotropicResult iso = compress_isotropically(sp.scene, sp.state, spec);
  std::printf("isotropic: %s, %llu steps, %.2f s; sigma top %.5g right %.5g bottom %.5g left %.5g kPa, "
              "unbalanced-force ratio %.2e, H0 %.5f m W0 %.5f m, d_mean %.3f mm %s\n",
              iso.reached ? "reached" : "NOT reached", static_cast<unsigned long long>(iso.steps), iso.seconds,
              iso.final.sigma_top_Pa / 1e3, iso.final.sigma_right_Pa / 1e3, iso.final.sigma_bottom_Pa / 1e3,
              iso.final.sigma_left_Pa / 1e3, iso.final.unbalanced_force_ratio, iso.reference.height_m,
              iso.reference.width_m, iso.reference.mean_diameter_m * 1e3, iso.message.c_str());
  if (!iso.reached) return 1;
  for (double rate : rates) {
    Scene sc = sp.scene;
    State st = sp.state;
    BiaxialSpec s2 = spec;
    s2.axial_strain_rate_per_s = rate;
    const BiaxialResult r = load_biaxially(sc, st, iso.reference, s2);
    std::printf("rate %.3g /s: %s, %llu steps, %.2f s (%.0f ns/disc-step); peak t %.4g kPa at ed %.4f (s %.4g kPa, "
                "phi %.2f deg)%s, drop after peak %.3f; at the end t %.4g kPa, ev %.4f; max overlap/d %.4f\n  %s\n",
                rate, r.reached_ed_max ? "ed_max reached" : r.message.c_str(),
                static_cast<unsigned long long>(r.steps), r.seconds,
                1e9 * r.seconds / (static_cast<double>(r.steps) * g.discs), r.peak.t_Pa / 1e3, r.peak.ed,
                r.peak.s_Pa / 1e3, r.phi_deg, r.peak_at_end ? " [no clear peak: t at ed_max]" : "",
                r.drop_after_peak_rel, r.series.back().t_Pa / 1e3, r.series.back().ev,
                r.series.back().max_overlap_over_diameter, r.quasi_static.summary.c_str());
    if (curve) {
      for (const BiaxialReadout& q : r.series) {
        std::printf("    ed %.5f ev %.5f t %.4g s %.4g kPa sx %.4g sy %.4g ufr %.2e dsy %.3f\n", q.ed, q.ev,
                    q.t_Pa / 1e3, q.s_Pa / 1e3, q.sx_Pa / 1e3, q.sy_Pa / 1e3, q.unbalanced_force_ratio,
                    q.sy_difference_rel);
      }
    }
  }
  return 0;
}
