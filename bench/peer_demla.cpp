// demla side of the LAMMPS peer benchmark (bench/peer_lammps.sh drives it; not a test).
//
// Subcommands (DIR holds the cached bed, the LAMMPS data file and the LAMMPS parameters):
//   bed      --n N --out DIR           settle (or read the cached) bed of N unbonded discs,
//                                      radii uniform in [1, 3] mm, three fixed walls; write
//                                      DIR/bed.data (LAMMPS atom_style sphere data file) and
//                                      DIR/params.lmp (the matching LAMMPS values, same dt,
//                                      skin, kn, kt, friction, density per area)
//   time     --dir DIR --variant base|bonds|damping|rotation --threads T --steps S --repeat R
//                                      S steps from the bed's positions (at rest, no contact
//                                      history: exactly what LAMMPS reads), best of R; then
//                                      the aggregates LAMMPS prints too (physics cross-check)
//   memory   --dir DIR --n N --steps S the bed tiled to N discs, make_state, S steps with a
//                                      forced rebuild + re-sort; prints VmHWM of the WHOLE
//                                      process (no reset) and RSS at each stage
//   baseline                           prints VmHWM of this binary doing nothing
// Every result line the script reads starts with "RESULT " and holds key=value pairs.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/neighbour.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"

using namespace demla::dem;

namespace {

using demla::bench::bed_cache_path;
using demla::bench::cpu_s;
using demla::bench::now_s;
using demla::bench::read_bed_cache;
using demla::bench::status_kb;
using demla::bench::write_bed_cache;

// ---- The bed: one spec for every subcommand (the cache records it and is refused if it differs).
BedSpec peer_spec(std::uint32_t n) { return demla::bench::peer_bed_spec(n); }

// The cached bed with rotation locked (the base scene); false if absent or of another spec.
bool read_cache(const std::string& path, const BedSpec& s, Scene& sc) {
  if (!read_bed_cache(path, s, sc)) return false;
  sc.free_rotation = false;
  return true;
}

Scene load_bed(const std::string& dir, std::uint32_t n) {
  Scene sc;
  const BedSpec spec = peer_spec(n);
  if (!read_cache(bed_cache_path(dir, spec), spec, sc)) {
    throw std::runtime_error("no settled bed of " + std::to_string(n) + " discs in " + dir +
                             " (run `demla_bench_peer bed --n N --out DIR` first)");
  }
  return sc;
}

// One dt for every variant and for LAMMPS: half the smallest critical time step of the bed
// (free rotation has the smaller one), so the variants differ only by the work per step.
struct DtChoice {
  double dt_s, crit_locked_s, crit_rot_s, skin_m;
};
DtChoice choose_dt(const Scene& bed) {
  Scene rot = bed;
  rot.free_rotation = true;
  const State a = make_state(bed);
  const State b = make_state(rot);
  return {0.5 * std::min(a.dt_critical_s, b.dt_critical_s), a.dt_critical_s, b.dt_critical_s, a.neighbour.skin_m};
}

int cmd_bed(std::uint32_t n, const std::string& dir) {
  const BedSpec spec = peer_spec(n);
  const std::string cache = bed_cache_path(dir, spec);
  Scene sc;
  if (read_cache(cache, spec, sc)) {
    std::printf("bed: %u discs read from %s\n", n, cache.c_str());
  } else {
    const double t0 = now_s();
    Bed bed = make_settled_bed(spec);
    sc = bed.scene;
    sc.free_rotation = false;
    std::printf("bed: %u discs settled in %llu steps, %.1f s (unbalanced-force ratio %.2g, %s); cached in %s\n", n,
                static_cast<unsigned long long>(bed.settle_steps), now_s() - t0, bed.settle_ratio_reached,
                to_string(bed.settle_status), cache.c_str());
    write_bed_cache(cache, spec, sc);
  }
  const DtChoice dt = choose_dt(sc);
  const double width = sc.walls[0].p1_m.x, top = sc.walls[1].p0_m.y;
  const auto& X = sc.particles.x_m;
  const auto& Y = sc.particles.y_m;
  const auto& R = sc.particles.radius_m;
  double ymax = 0.0, mass = 0.0, mmin = 1e300, mmax = 0.0;
  const double rho_area = spec.density_kg_per_m3 * 1.0;  // kg/m^2: per metre of thickness
  for (std::uint32_t p = 0; p < n; ++p) {
    ymax = std::max(ymax, Y[p] + R[p]);
    const double m = rho_area * std::numbers::pi * R[p] * R[p];
    mass += m;
    mmin = std::min(mmin, m);
    mmax = std::max(mmax, m);
  }
  // LAMMPS data file: atom_style sphere, "id type diameter density x y z". The density
  // column is demla's density (kg/m^3); LAMMPS 2021 turns it into a SPHERE's mass
  // (4/3 pi r^3 rho), so in.peer then sets `set group all density/disc rho_area` (mass =
  // pi r^2 rho_area, rho_area = rho * 1 m): demla's disc mass per metre of thickness.
  {
    const std::string path = dir + "/bed.data";
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    const double m = 2.0 * spec.r_max_m;
    std::fprintf(f, "LAMMPS data file: demla settled bed, %u discs (demla_bench_peer bed)\n\n", n);
    std::fprintf(f, "%u atoms\n1 atom types\n\n", n);
    std::fprintf(f, "%.17g %.17g xlo xhi\n", -m, width + m);
    std::fprintf(f, "%.17g %.17g ylo yhi\n", -m, std::max(top, 2.0 * ymax));
    std::fprintf(f, "%.17g %.17g zlo zhi\n\n", -spec.r_max_m, spec.r_max_m);
    std::fprintf(f, "Atoms # sphere\n\n");
    for (std::uint32_t p = 0; p < n; ++p) {
      std::fprintf(f, "%u 1 %.17g %.17g %.17g %.17g 0\n", p + 1, 2.0 * R[p], spec.density_kg_per_m3, X[p], Y[p]);
    }
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
  }
  // The matching LAMMPS values (string variables: substituted as text, no rounding).
  {
    const std::string path = dir + "/params.lmp";
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f) throw std::runtime_error("cannot write " + path);
    std::fprintf(f, "# written by demla_bench_peer bed: the values demla uses for this bed\n");
    std::fprintf(f, "variable n string %u\n", n);
    std::fprintf(f, "variable kn string %.17g\n", spec.k_normal_N_per_m);
    std::fprintf(f, "variable kt string %.17g\n", spec.k_shear_N_per_m);
    std::fprintf(f, "variable mu string %.17g\n", spec.tan_phi_mu);
    std::fprintf(f, "variable g string %.17g\n", spec.gravity_m_per_s2);
    std::fprintf(f, "variable rho_area string %.17g\n", rho_area);
    std::fprintf(f, "variable dt string %.17g\n", dt.dt_s);
    std::fprintf(f, "variable skin string %.17g\n", dt.skin_m);
    std::fprintf(f, "variable width string %.17g\n", width);
    std::fprintf(f, "# demla's disc masses (kg per m of thickness), for the mass check\n");
    std::fprintf(f, "variable demla_mass_total string %.17g\n", mass);
    std::fprintf(f, "variable demla_mass_min string %.17g\n", mmin);
    std::fprintf(f, "variable demla_mass_max string %.17g\n", mmax);
    if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
  }
  std::printf("bed: width %.6g m, bed top %.6g m, wall top %.6g m; dt %.6g s = 0.5 x min(critical %.6g s locked, "
              "%.6g s free rotation); skin %.6g m (demla default 0.3 r_min)\n",
              width, ymax, top, dt.dt_s, dt.crit_locked_s, dt.crit_rot_s, dt.skin_m);
  std::printf("RESULT n=%u dt=%.17g skin=%.17g width=%.17g mass_total=%.17g mass_min=%.17g mass_max=%.17g\n", n,
              dt.dt_s, dt.skin_m, width, mass, mmin, mmax);
  return 0;
}

// ---- Aggregates both codes print after the timed steps.
struct Aggregates {
  double ke_J = 0.0;       // translational kinetic energy, J per m
  double ke_rot_J = 0.0;   // rotational kinetic energy, J per m
  std::uint64_t touching = 0;  // disc-disc contacts with overlap > 0
  double fn_mean_N = 0.0;  // mean normal force over touching contacts
  double fs_mean_N = 0.0;  // mean |shear force| over touching contacts
  double fres_mean_N = 0.0;  // mean |resultant force| per disc (contacts + walls + gravity)
  double msd_m2 = 0.0;     // mean squared displacement from the start
  double max_disp_m = 0.0;
};

Aggregates aggregates(const Scene& sc, const State& st, const std::vector<double>& x0, const std::vector<double>& y0) {
  Aggregates a;
  const Energies e = compute_energies(sc, st);
  a.ke_J = e.kinetic_J;
  a.ke_rot_J = e.rotational_J;
  const ParticleStore& P = st.particles;
  const ContactStore& C = st.contacts;
  double fn = 0.0, fs = 0.0;
  for (std::uint32_t c = 0; c < C.size(); ++c) {
    const std::uint32_t i = C.i[c], j = C.j[c];
    const double d = std::hypot(P.x_m[j] - P.x_m[i], P.y_m[j] - P.y_m[i]);
    if (d < P.radius_m[i] + P.radius_m[j]) {
      a.touching += 1;
      fn += sc.material.k_normal_N_per_m * (P.radius_m[i] + P.radius_m[j] - d);
      fs += std::abs(C.fs_N[c]);
    }
  }
  a.fn_mean_N = a.touching ? fn / static_cast<double>(a.touching) : 0.0;
  a.fs_mean_N = a.touching ? fs / static_cast<double>(a.touching) : 0.0;
  double fr = 0.0, d2 = 0.0;
  for (std::uint32_t p = 0; p < P.size(); ++p) {
    fr += std::hypot(P.fx_N[p], P.fy_N[p]);
    const double dx = P.x_m[p] - x0[P.id[p]], dy = P.y_m[p] - y0[P.id[p]];  // re-sort moves indices, not ids
    d2 += dx * dx + dy * dy;
    a.max_disp_m = std::max(a.max_disp_m, std::sqrt(dx * dx + dy * dy));
  }
  a.fres_mean_N = fr / P.size();
  a.msd_m2 = d2 / P.size();
  return a;
}

int cmd_time(const std::string& dir, std::uint32_t n, const std::string& variant, int threads, std::uint64_t steps,
             int repeat) {
  Scene sc = load_bed(dir, n);
  const DtChoice dt = choose_dt(sc);
  sc.time_step.dt_s = dt.dt_s;
  sc.threads = threads;
  // One component at a time on the base scene (gravity + three walls + friction, rotation
  // locked, no damping, no bonds).
  if (variant == "bonds") {
    sc.bonds = Bonds{BondModel::DF, 1.0e3, true};  // every initial contact bonded; strong: none break
  } else if (variant == "damping") {
    sc.damping = LocalDamping{0.05};
  } else if (variant == "rotation") {
    sc.free_rotation = true;
  } else if (variant != "base") {
    std::fprintf(stderr, "unknown variant '%s' (base, bonds, damping, rotation)\n", variant.c_str());
    return 2;
  }
  const std::vector<double> x0 = sc.particles.x_m, y0 = sc.particles.y_m;  // index = id at make_state
  double best = 1e300, best_cpu = 1e300, rebuild_ns = 1e300;
  std::vector<double> all;
  Aggregates agg;
  std::uint64_t rebuilds = 0, bonds0 = 0, broken = 0;
  std::uint32_t list_size = 0;
  for (int rep = 0; rep < repeat; ++rep) {
    State st = make_state(sc);  // positions only, at rest, no history: as LAMMPS reads the data file
    const std::uint64_t rb0 = st.neighbour.rebuilds;
    if (rep == 0 && sc.bonds) bonds0 = compute_monitors(sc, st).bonds_intact;
    const double c0 = cpu_s(), t0 = now_s();
    for (std::uint64_t k = 0; k < steps; ++k) step(sc, st);
    const double t1 = now_s(), c1 = cpu_s();
    const double per = 1e9 / (static_cast<double>(steps) * st.particles.size());
    const double ns = (t1 - t0) * per;
    all.push_back(ns);
    best = std::min(best, ns);
    best_cpu = std::min(best_cpu, (c1 - c0) * per);
    if (rep == 0) {
      agg = aggregates(sc, st, x0, y0);
      rebuilds = st.neighbour.rebuilds - rb0;
      broken = st.counters.bonds_broken_tension + st.counters.bonds_broken_shear;
      list_size = st.contacts.size();
      // Then the cost of one neighbour rebuild on this state (best of 3; a rebuild keeps the
      // history, and nothing is stepped after it): the variants differ in how often they
      // rebuild (a bonded bed barely moves), this separates that from the per-step cost.
      for (int k = 0; k < 3; ++k) {
        const double r0 = now_s();
        rebuild_neighbours(sc, st, Resort::never);
        rebuild_ns = std::min(rebuild_ns, (now_s() - r0) * 1e9 / st.particles.size());
      }
    }
  }
  std::string runs;
  for (double v : all) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.2f", runs.empty() ? "" : ",", v);
    runs.append(buf);
  }
  std::printf("RESULT variant=%s threads=%d steps=%llu n=%u ns_per_particle_step=%.3f cpu_ns_per_particle_step=%.3f runs=%s dt=%.9g ke=%.9g "
              "ke_rot=%.9g contacts=%llu fn_mean=%.9g fs_mean=%.9g fres_mean=%.9g msd=%.9g max_disp=%.9g "
              "rebuilds=%llu rebuild_ns_per_particle=%.1f list=%u bonds=%llu bonds_broken=%llu\n",
              variant.c_str(), threads, static_cast<unsigned long long>(steps), n, best, best_cpu, runs.c_str(), dt.dt_s,
              agg.ke_J, agg.ke_rot_J, static_cast<unsigned long long>(agg.touching), agg.fn_mean_N, agg.fs_mean_N,
              agg.fres_mean_N, agg.msd_m2, agg.max_disp_m, static_cast<unsigned long long>(rebuilds), rebuild_ns, list_size,
              static_cast<unsigned long long>(bonds0), static_cast<unsigned long long>(broken));
  return 0;
}

// Bytes the State's arrays hold: used (size) and allocated (capacity), to show where the
// resident memory goes. Named groups so that the DEM core sees which arrays carry slack.
struct ArrayBytes {
  std::string name;
  double used = 0.0, allocated = 0.0;
};
std::vector<ArrayBytes> state_arrays(const State& s) {
  std::vector<ArrayBytes> out;
  auto add = [&out](const char* name, const auto&... v) {
    ArrayBytes a{name};
    ((a.used += static_cast<double>(v.size() * sizeof(v[0])), a.allocated += static_cast<double>(v.capacity() * sizeof(v[0]))), ...);
    out.push_back(a);
  };
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  add("discs x,y,v,f,r,1/m", P.x_m, P.y_m, P.vx_m_per_s, P.vy_m_per_s, P.fx_N, P.fy_N, P.radius_m, P.inv_mass_per_kg);
  add("discs id, rotation, bonds", P.id, P.omega_rad_per_s, P.torque_N_m, P.theta_rad, P.bonds_broken);
  add("skin references x,y", s.neighbour.x_ref_m, s.neighbour.y_ref_m);
  add("contacts i,j,fs", C.i, C.j, C.fs_N);
  add("contacts fn,fx,fy (derived)", C.fn_N, C.fx_N, C.fy_N);
  add("contacts bond,cohesion", C.bond, C.c_mu_N_per_m);
  add("contact rows row_start", C.row_start);
  add("wall candidates", s.wall_contacts.particle, s.wall_contacts.wall);
  return out;
}

int cmd_memory(const std::string& dir, std::uint32_t n_small, std::uint32_t n_big, std::uint64_t steps) {
  const long base_kb = status_kb("VmRSS:");
  // The settled bed tiled side by side to n_big discs (each copy keeps its own width, so
  // copies do not overlap); the run then keeps only the State.
  std::uint32_t copies = 0;
  double dt_s = 0.0;
  Scene sc;
  {
    const Scene bed = load_bed(dir, n_small);
    dt_s = choose_dt(bed).dt_s;
    const double width = bed.walls[0].p1_m.x, top = bed.walls[1].p0_m.y;
    const double pitch = width * 1.001;
    copies = (n_big + n_small - 1) / n_small;
    sc = bed_scene(peer_spec(n_small), pitch * copies, top);
    sc.free_rotation = false;
    for (auto* v : {&sc.particles.x_m, &sc.particles.y_m, &sc.particles.radius_m}) v->reserve(n_big);
    for (std::uint32_t k = 0; k < copies; ++k) {
      for (std::uint32_t p = 0; p < n_small && sc.particles.x_m.size() < n_big; ++p) {
        sc.particles.x_m.push_back(bed.particles.x_m[p] + k * pitch);
        sc.particles.y_m.push_back(bed.particles.y_m[p]);
        sc.particles.radius_m.push_back(bed.particles.radius_m[p]);
      }
    }
    sc.guards.domain = Box{-width, -width, pitch * copies + width, 2.0 * top};
  }
  sc.time_step.dt_s = dt_s;
  sc.threads = 1;
  const long scene_kb = status_kb("VmRSS:");
  State st = make_state(sc);
  const long state_kb = status_kb("VmRSS:");
  const long hwm_make_kb = status_kb("VmHWM:");
  // The run keeps only the State: drop the scene's copy of the initial discs.
  for (auto* v : {&sc.particles.x_m, &sc.particles.y_m, &sc.particles.radius_m}) std::vector<double>().swap(*v);
  const std::uint32_t n = st.particles.size();
  const std::uint64_t rb0 = st.neighbour.rebuilds;
  const double t0 = now_s();
  for (std::uint64_t k = 0; k < steps; ++k) {
    if (k == steps / 2) rebuild_neighbours(sc, st, Resort::now);  // a rebuild WITH a re-sort inside the run
    step(sc, st);
  }
  const double t1 = now_s();
  const long end_kb = status_kb("VmRSS:");
  const long hwm_kb = status_kb("VmHWM:");  // peak of the whole process since exec
  const auto per = [n](long kb) { return kb * 1024.0 / n; };
  std::printf("memory: %u discs (%u copies of the %u-disc bed), %u contacts in the list (%.2f per disc), %llu "
              "rebuilds in %llu steps (one forced, with re-sort), %.1f ns/particle-step (1 thread)\n",
              n, copies, n_small, st.contacts.size(), static_cast<double>(st.contacts.size()) / n,
              static_cast<unsigned long long>(st.neighbour.rebuilds - rb0), static_cast<unsigned long long>(steps),
              (t1 - t0) * 1e9 / (static_cast<double>(steps) * n));
  std::printf("memory: VmRSS at start %.1f MB; after tiling the scene arrays %.1f MB; after make_state %.1f MB; at "
              "the end %.1f MB; VmHWM after make_state %.1f MB, at exit %.1f MB\n",
              base_kb / 1024.0, scene_kb / 1024.0, state_kb / 1024.0, end_kb / 1024.0, hwm_make_kb / 1024.0,
              hwm_kb / 1024.0);
  std::printf("memory: per disc: peak (VmHWM at exit, whole process) %.1f B, peak minus start RSS %.1f B, RSS at "
              "the end %.1f B, peak during make_state %.1f B\n",
              per(hwm_kb), per(hwm_kb - base_kb), per(end_kb), per(hwm_make_kb));
  double used = 0.0, allocated = 0.0;
  std::printf("memory: State arrays per disc (used = size, allocated = capacity):");
  for (const ArrayBytes& a : state_arrays(st)) {
    std::printf(" %s %.1f/%.1f B;", a.name.c_str(), a.used / n, a.allocated / n);
    used += a.used;
    allocated += a.allocated;
  }
  std::printf(" total %.1f/%.1f B\n", used / n, allocated / n);
  std::printf("RESULT n=%u hwm_kb=%ld start_rss_kb=%ld end_rss_kb=%ld hwm_make_state_kb=%ld bytes_per_disc=%.1f\n", n,
              hwm_kb, base_kb, end_kb, hwm_make_kb, per(hwm_kb));
  return 0;
}

void usage() {
  std::fprintf(stderr,
               "usage: demla_bench_peer bed --n N --out DIR\n"
               "       demla_bench_peer time --dir DIR [--n N] --variant base|bonds|damping|rotation --threads T "
               "--steps S [--repeat R]\n"
               "       demla_bench_peer memory --dir DIR [--bed-n N] --n N_BIG --steps S\n"
               "       demla_bench_peer baseline\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  if (argc < 2) {
    usage();
    return 2;
  }
  const std::string cmd = argv[1];
  std::uint32_t n = 20000, n_bed = 20000;
  std::string dir, variant = "base";
  int threads = 1, repeat = 3;
  std::uint64_t steps = 2000;
  for (int a = 2; a < argc; ++a) {
    const std::string k = argv[a];
    if (a + 1 >= argc) {
      usage();
      return 2;
    }
    const char* v = argv[++a];
    if (k == "--n") n = static_cast<std::uint32_t>(std::atol(v));
    else if (k == "--bed-n") n_bed = static_cast<std::uint32_t>(std::atol(v));
    else if (k == "--out" || k == "--dir") dir = v;
    else if (k == "--variant") variant = v;
    else if (k == "--threads") threads = std::max(1, std::atoi(v));
    else if (k == "--steps") steps = static_cast<std::uint64_t>(std::atoll(v));
    else if (k == "--repeat") repeat = std::max(1, std::atoi(v));
    else {
      usage();
      return 2;
    }
  }
  try {
    if (cmd == "baseline") {
      std::printf("RESULT hwm_kb=%ld rss_kb=%ld\n", status_kb("VmHWM:"), status_kb("VmRSS:"));
      return 0;
    }
    if (dir.empty() || n == 0 || steps == 0) {
      usage();
      return 2;
    }
    if (cmd == "bed") return cmd_bed(n, dir);
    if (cmd == "time") return cmd_time(dir, n, variant, threads, steps, repeat);
    if (cmd == "memory") return cmd_memory(dir, n_bed, n, steps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "demla_bench_peer %s: %s\n", cmd.c_str(), e.what());
    return 1;
  }
  usage();
  return 2;
}
