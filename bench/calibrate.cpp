// The calibration sweep's cost against its targets (not a test), in one run:
//   1. one paper-sized biaxial test (0.2 m, r 1.5-4.5 mm, n 0.16, tan_phi_mu 0.2, p 100 kPa,
//      0.2 /s, the sweep's settings) to ed = 0.1: wall time per phase, steps, disc-steps/s;
//      target < 10 s. With it, the micromechanics of that specimen that bear on why our laws
//      differ from the paper's: porosity, coordination number, the Love-Weber stress
//      (1/A) sum_c f_c (x) l_c of the disc-disc contacts against the wall stresses, and the
//      branch-length density sum_c l_c / A (1/m), the natural scale of c / c_mu in 2D;
//   2. the disc count for the paper's box and n with other radius distributions (the paper
//      reports about 1220 discs, we get 1081 with radii uniform in 1.5-4.5 mm);
//   3. `demla calibrate --quick` in a fresh folder (nothing cached): wall time; target < 3 min;
//   4. with --full (or DEMLA_BENCH_FULL=1) the full 130-test sweep likewise; target < 10 min.
//      --full-out DIR keeps its results there (default: a fresh temporary folder), so that
//      `demla calibrate --out DIR --write-data data/calibration` afterwards reruns nothing.
//
//   demla_bench_calibrate [--full] [--full-out DIR] [--workers N] [--no-sweeps] [--demla PATH]
//                         [--tan T] [--p-kPa P] [--r-mm LO,HI]      (the one test of part 1)
// Targets are for 2 cores; the load average is printed beside the figures (a shared machine
// slows every figure).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "demla/compare/process.hpp"
#include "demla/experiments/biaxial.hpp"
#include "demla/dem/generate.hpp"

using namespace demla::dem;
namespace fs = std::filesystem;

namespace {

// Love-Weber stress of the disc-disc contacts, compression positive:
// sigma = (1/A) sum_c f_c (x) (x_j - x_i), f_c the force on j. A = the box's area.
struct Micro {
  double sxx = 0, syy = 0, sxy = 0;   // Pa
  double z_all = 0, z_mech = 0;       // contacts per disc (all discs; discs with >= 2 contacts)
  double branch_density_per_m = 0;    // sum_c |x_j - x_i| / A over force-carrying contacts
  std::uint32_t contacts = 0, rattlers = 0;
};

Micro micromechanics(const State& st, double area_m2) {
  Micro m;
  const ParticleStore& p = st.particles;
  const ContactStore& c = st.contacts;
  std::vector<int> per_disc(p.size(), 0);
  for (std::uint32_t k = 0; k < c.size(); ++k) {
    const double fx = c.fx_N[k], fy = c.fy_N[k];
    if (fx == 0.0 && fy == 0.0) continue;  // within the skin but not touching
    const std::uint32_t i = c.i[k], j = c.j[k];
    const double lx = p.x_m[j] - p.x_m[i], ly = p.y_m[j] - p.y_m[i];
    m.sxx += fx * lx;
    m.syy += fy * ly;
    m.sxy += 0.5 * (fx * ly + fy * lx);
    m.branch_density_per_m += std::hypot(lx, ly);
    ++m.contacts;
    ++per_disc[i];
    ++per_disc[j];
  }
  m.sxx /= area_m2;
  m.syy /= area_m2;
  m.sxy /= area_m2;
  m.branch_density_per_m /= area_m2;
  std::uint64_t mech_contacts = 0, mech_discs = 0;
  for (int n : per_disc) {
    if (n >= 2) {
      mech_contacts += static_cast<std::uint64_t>(n);
      ++mech_discs;
    } else {
      ++m.rattlers;
    }
  }
  m.z_all = 2.0 * m.contacts / std::max<double>(1.0, p.size());
  m.z_mech = mech_discs ? static_cast<double>(mech_contacts) / static_cast<double>(mech_discs) : 0.0;
  return m;
}

void print_micro(const char* when, const Micro& m, const BiaxialReadout& r) {
  const double s_lw = 0.5 * (m.sxx + m.syy), t_lw = 0.5 * (m.syy - m.sxx);
  std::printf("  %s: Love-Weber (disc-disc contacts / box area) sx %.4g sy %.4g sxy %.3g kPa, s %.4g t %.4g kPa "
              "| walls sx %.4g sy %.4g, s %.4g t %.4g kPa | ratio s %.4f t %.4f\n",
              when, m.sxx / 1e3, m.syy / 1e3, m.sxy / 1e3, s_lw / 1e3, t_lw / 1e3, r.sx_Pa / 1e3, r.sy_Pa / 1e3,
              r.s_Pa / 1e3, r.t_Pa / 1e3, s_lw / r.s_Pa, r.t_Pa != 0 ? t_lw / r.t_Pa : 0.0);
  std::printf("  %s: %u contacts, coordination Z %.3f (all discs), %.3f (without the %u rattlers), "
              "branch-length density sum l / A = %.1f 1/m\n",
              when, m.contacts, m.z_all, m.z_mech, m.rattlers, m.branch_density_per_m);
}

// Runs argv with its stdout to `out_file`, returns the wall time (s), or -1 when it failed.
double timed_run(const std::vector<std::string>& argv, const fs::path& out_file) {
  demla::compare::ProcessOptions po;
  po.stdout_file = out_file;
  po.stderr_file = out_file.string() + ".err";
  const double t0 = demla::bench::now_s();
  const auto r = demla::compare::run_program(argv, po);
  const double wall = demla::bench::now_s() - t0;
  if (!r.ok()) {
    std::printf("  FAILED (%s, exit %d); see %s.err\n", r.error.c_str(), r.exit_code, out_file.string().c_str());
    return -1.0;
  }
  return wall;
}

// The K and c_lim lines of a `demla calibrate` table (for the record).
void print_law_lines(const fs::path& out_file) {
  std::ifstream in(out_file);
  std::string line;
  while (std::getline(in, line))
    if (line.find("K1 =") != std::string::npos || line.find("K3 =") != std::string::npos ||
        line.find("c_lim") == 2 || line.find("tests (") != std::string::npos)
      std::printf("  |%s\n", line.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  bool full = std::getenv("DEMLA_BENCH_FULL") != nullptr && std::string(std::getenv("DEMLA_BENCH_FULL")) == "1";
  bool sweeps = true;
  std::string full_out, demla_exe = DEMLA_BINARY;
  int workers = 2;
  BiaxialSpec spec;
  spec.tan_phi_mu = 0.2;
  spec.confining_pressure_Pa = 100e3;
  spec.axial_strain_rate_per_s = 0.2;
  spec.ed_max = 0.1;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    auto val = [&]() -> const char* {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (k == "--full") full = true;
    else if (k == "--full-out") full_out = val();
    else if (k == "--workers") workers = std::atoi(val());
    else if (k == "--no-sweeps") sweeps = false;
    else if (k == "--demla") demla_exe = val();
    else if (k == "--tan") spec.tan_phi_mu = std::atof(val());
    else if (k == "--p-kPa") spec.confining_pressure_Pa = 1e3 * std::atof(val());
    else if (k == "--r-mm") {
      const std::string v = val();
      const auto comma = v.find(',');
      if (comma == std::string::npos) {
        std::fprintf(stderr, "--r-mm needs LO,HI\n");
        return 2;
      }
      spec.r_min_m = 1e-3 * std::atof(v.substr(0, comma).c_str());
      spec.r_max_m = 1e-3 * std::atof(v.substr(comma + 1).c_str());
    }
    else {
      std::fprintf(stderr, "unknown option %s\n", k.c_str());
      return 2;
    }
  }
  std::printf("demla_bench_calibrate: load average %s, %ld cores online, sweeps on %d workers\n",
              demla::bench::loadavg().c_str(), sysconf(_SC_NPROCESSORS_ONLN), workers);

  // 1. One paper-sized test, the sweep's settings.
  const double t0 = demla::bench::now_s();
  Specimen sp = build_biaxial_specimen(spec);
  const IsotropicResult iso = compress_isotropically(sp.scene, sp.state, spec);
  if (!iso.reached) {
    std::printf("isotropic phase did not reach equilibrium: %s\n", iso.message.c_str());
    return 1;
  }
  const double area = iso.reference.height_m * iso.reference.width_m;
  const Micro m_iso = micromechanics(sp.state, area);
  const BiaxialResult r = load_biaxially(sp.scene, sp.state, iso.reference, spec);
  const double wall = demla::bench::now_s() - t0;
  const std::uint64_t steps = sp.report.steps + iso.steps + r.steps;
  const std::uint32_t n = sp.report.discs;
  std::printf("\n1. one biaxial test (box %.2f m, r %.1f-%.1f mm, n %.2f, tan_phi_mu %.2f, p %.0f kPa, %.2f /s, "
              "ed to %.2f, 1 thread)\n",
              spec.box_side_m, spec.r_min_m * 1e3, spec.r_max_m * 1e3, spec.porosity, spec.tan_phi_mu,
              spec.confining_pressure_Pa / 1e3, spec.axial_strain_rate_per_s, spec.ed_max);
  std::printf("  %u discs, porosity %.4f; generation %llu steps %.2f s, isotropic %llu steps %.2f s, loading %llu steps "
              "%.2f s\n",
              n, sp.report.porosity, static_cast<unsigned long long>(sp.report.steps), sp.report.seconds,
              static_cast<unsigned long long>(iso.steps), iso.seconds, static_cast<unsigned long long>(r.steps),
              r.seconds);
  std::printf("  one_test_wall_s=%.2f steps=%llu disc_steps_per_s=%.3g (target < 10 s: %s); peak phi %.2f deg at ed "
              "%.4f%s; %s\n",
              wall, static_cast<unsigned long long>(steps), static_cast<double>(steps) * n / wall,
              wall < 10.0 ? "met" : "NOT met", r.phi_deg, r.peak.ed, r.peak_at_end ? " (peak at end)" : "",
              r.quasi_static.ok() ? "quasi-static" : "NOT quasi-static");
  print_micro("end of isotropic phase", m_iso, iso.final);
  const Micro m_end = micromechanics(sp.state, r.series.back().height_m * r.series.back().width_m);
  print_micro("end of loading (ed 0.1)", m_end, r.series.back());
  std::printf("  mean diameter %.3f mm: c_mu / d_mean = %.0f 1/m x c_mu; paper's c / c_mu at tan 0.2 = 775 / 0.2^0.6 = "
              "%.0f 1/m = %.1f sum l / A\n",
              iso.reference.mean_diameter_m * 1e3, 1.0 / iso.reference.mean_diameter_m, 775.0 / std::pow(0.2, 0.6),
              775.0 / std::pow(0.2, 0.6) / m_iso.branch_density_per_m);

  // 2. Disc counts of the paper's box and porosity for other radius distributions.
  std::printf("\n2. disc count for the 0.2 m box at n 0.16 (the paper: about 1220)\n");
  const double target = 0.84 * 0.04 / (std::numbers::pi * 1220.0);
  std::printf("  1220 discs need E[r^2] = %.3f mm^2; uniform 1.5-4.5 mm has %.3f mm^2 (expected count %.0f)\n",
              target * 1e6, (1.5 * 1.5 + 1.5 * 4.5 + 4.5 * 4.5) / 3.0,
              0.84 * 0.04 / (std::numbers::pi * 9.75e-6));
  const double a = std::sqrt(3.0 * target / 13.0);  // uniform on [a, 3a]: E[r^2] = 13 a^2 / 3
  struct Case {
    const char* what;
    double lo, hi;
  };
  for (const Case& c : {Case{"uniform 1.5-4.5 mm (ours)", 1.5e-3, 4.5e-3}, Case{"uniform [a, 3a] for 1220", a, 3 * a}}) {
    BiaxialSpec g;
    g.r_min_m = c.lo;
    g.r_max_m = c.hi;
    const Specimen s2 = build_biaxial_specimen(g);
    std::printf("  %-28s r %.3f-%.3f mm: %u discs, porosity %.4f (generation %.2f s)\n", c.what, c.lo * 1e3, c.hi * 1e3,
                s2.report.discs, s2.report.porosity, s2.report.seconds);
  }
  std::printf("  1220 discs of uniform 1.5-4.5 mm radii in 0.04 m^2 would leave an area porosity of %.3f\n",
              1.0 - 1220.0 * std::numbers::pi * 9.75e-6 / 0.04);

  if (!sweeps) return 0;
  // 3. The quick sweep, nothing cached.
  const fs::path tmp = fs::temp_directory_path() / ("demla_bench_calibrate_" + std::to_string(::getpid()));
  std::printf("\n3. demla calibrate --quick (27 tests) in %s, %d workers\n", (tmp / "quick").string().c_str(), workers);
  std::fflush(stdout);
  const double wq = timed_run({demla_exe, "calibrate", "--quick", "--workers", std::to_string(workers), "--out",
                               (tmp / "quick").string()},
                              tmp.string() + "_quick.txt");
  if (wq >= 0) {
    std::printf("  quick_sweep_wall_s=%.1f (target < 180 s: %s), load average %s\n", wq, wq < 180 ? "met" : "NOT met",
                demla::bench::loadavg().c_str());
    print_law_lines(tmp.string() + "_quick.txt");
  }
  // 4. The full sweep.
  if (full) {
    const fs::path out = full_out.empty() ? tmp / "full" : fs::path(full_out);
    std::printf("\n4. demla calibrate (the full 130 tests) in %s, %d workers\n", out.string().c_str(), workers);
    std::fflush(stdout);
    const double wf = timed_run({demla_exe, "calibrate", "--workers", std::to_string(workers), "--out", out.string()},
                                tmp.string() + "_full.txt");
    if (wf >= 0) {
      std::printf("  full_sweep_wall_s=%.1f (target < 600 s: %s), load average %s\n", wf, wf < 600 ? "met" : "NOT met",
                  demla::bench::loadavg().c_str());
      print_law_lines(tmp.string() + "_full.txt");
    }
  } else {
    std::printf("\n4. full sweep skipped (--full or DEMLA_BENCH_FULL=1 runs it: about 10 min on 2 cores)\n");
  }
  std::error_code ec;
  fs::remove_all(tmp, ec);
  return 0;
}
