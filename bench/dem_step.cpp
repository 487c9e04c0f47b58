// Quick in-tree benchmark of the DEM step loop (not a test: it prints figures).
//
// 1. Builds a dense gravity-settled bed of N unbonded discs (default 20 000, radii uniform in
//    [r, 3r], three fixed walls), as the LAMMPS peer benchmark uses.
// 2. From that bed, runs the same number of steps with the same dt for: the base scene
//    (gravity + walls + friction), then bonds, local damping and free rotation switched on
//    one at a time, on 1 and 2 threads; prints ns per particle-step and the 2-thread speed-up;
//    then bonds and damping switched on but inert (no contact bonded; alpha = 0): the cost a
//    component has when a scene switches it on without needing it (left out, it is compiled
//    out of the loop: the base variant).
// 3. In a child process (its own peak RSS; started with posix_spawn, not fork, because the
//    OpenMP runtime does not survive a fork): the bed tiled to about 1e6 discs, run with
//    neighbour rebuilds and a re-sort; prints the peak resident memory per disc (VmHWM from
//    /proc/self/status, reset by /proc/self/clear_refs after set-up) and ns per particle-step.
// 4. The neighbour rebuild alone on the bed (1 thread, without and with a re-sort), then the
//    same with one more disc 300 m above the bed (far-flung debris: the rebuild must stay
//    O(n) whatever the spread): ms per rebuild.
// Each timing is the best of --repeat runs (the machine may be shared); the load average is
// printed before and after. --skin-over-rmin S sets the Verlet skin of every timed variant to
// S r_min (default: the scene's 0.3 r_min); a small skin makes a rebuild-heavy run.
//
// Usage: demla_bench_dem_step [--n N] [--steps S] [--repeat R] [--skin-over-rmin S] [--big N_BIG]
//                             [--no-big] [--no-rebuild]
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "demla/dem/monitors.hpp"
#include "demla/dem/neighbour.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"

using namespace demla::dem;

namespace {

using demla::bench::loadavg;
using demla::bench::now_s;
using demla::bench::read_bed_cache;
using demla::bench::status_kb;
using demla::bench::write_bed_cache;

bool reset_peak_rss() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  return static_cast<bool>(f);
}

std::size_t state_bytes(const State& s) {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  const ParticleStore& P = s.particles;
  const ContactStore& C = s.contacts;
  return b(P.x_m) + b(P.y_m) + b(P.vx_m_per_s) + b(P.vy_m_per_s) + b(P.fx_N) + b(P.fy_N) + b(P.radius_m) +
         b(P.inv_mass_per_kg) + b(P.omega_rad_per_s) + b(P.torque_N_m) + b(P.theta_rad) + b(P.id) +
         b(P.bonds_broken) + b(C.i) + b(C.j) + b(C.fs_N) + b(C.bond) + b(C.c_mu_N_per_m) + b(C.fn_N) + b(C.fx_N) +
         b(C.fy_N) + b(C.row_start) + b(s.wall_contacts.particle) +
         b(s.wall_contacts.wall) + b(s.neighbour.x_ref_m) + b(s.neighbour.y_ref_m);
}

struct Variant {
  const char* name;
  bool bonds, damping, rotation;
  bool inert = false;  // the component switched on but doing nothing: no contact bonded, alpha = 0
};

// ns per particle-step of `steps` steps of `scene` started from the bed's discs (positions
// only, no contact history: as a peer code reading the same data file), best of `repeat`.
double time_variant(const Scene& scene, std::uint64_t steps, int repeat, std::uint32_t* contacts_out,
                    std::uint64_t* rebuilds_out) {
  double best = 1e300;
  for (int rep = 0; rep < repeat; ++rep) {
    State st = make_state(scene);
    if (scene.bonds && scene.bonds->c_mu_N_per_m > 0.0) bond_contacts(scene, st, scene.bonds->c_mu_N_per_m);
    const RunResult warm = run(scene, st, after_steps(st, std::max<std::uint64_t>(steps / 10, 10)));
    if (is_trouble(warm.status)) {
      std::fprintf(stderr, "warm-up failed: %s\n", warm.message.c_str());
      std::exit(1);
    }
    const std::uint64_t r0 = st.neighbour.rebuilds;
    const double t0 = now_s();
    for (std::uint64_t k = 0; k < steps; ++k) step(scene, st);
    const double t1 = now_s();
    if (rebuilds_out) *rebuilds_out = st.neighbour.rebuilds - r0;
    best = std::min(best, (t1 - t0) * 1e9 / (static_cast<double>(steps) * st.particles.size()));
    if (contacts_out) *contacts_out = compute_monitors(scene, st).contacts_active;
  }
  return best;
}

// ms per rebuild_neighbours() of `scene` (1 thread), best of `repeat` (at least 5).
double time_rebuild(Scene scene, Resort resort, int repeat) {
  scene.threads = 1;
  State st = make_state(scene);
  double best = 1e300;
  for (int rep = 0; rep < std::max(repeat, 5); ++rep) {
    const double t0 = now_s();
    rebuild_neighbours(scene, st, resort);
    best = std::min(best, (now_s() - t0) * 1e3);
  }
  return best;
}

// The bed's spec (radii, material; settled WITH free rotation so that every variant, rotation
// locked or free, starts from a configuration in equilibrium); the parent and the 1e6 child
// read the same cache file format (bench_util.hpp) with it.
BedSpec step_bench_spec(std::uint32_t n) {
  BedSpec spec;
  spec.count = n;
  spec.threads = 1;  // settling is a one-off (cached); one thread is robust on a shared machine
  spec.free_rotation = true;
  spec.settle_ratio = 3.0e-3;  // a bed with free rotation creeps on: 1e-3 is reached very late
  return spec;
}

// The cached bed: its scene and make_state() of it (positions only, no contact history);
// false if absent or of another spec.
bool read_bed(const std::string& path, const BedSpec& spec, Bed& bed) {
  if (!read_bed_cache(path, spec, bed.scene)) return false;
  bed.state = make_state(bed.scene);
  return true;
}

int big_child(const std::string& path, std::uint32_t n0, std::uint32_t n_big, double dt) {
  // Read the settled bed, tile it side by side (copies do not overlap: each keeps its width).
  Scene base;
  if (!read_bed_cache(path, step_bench_spec(n0), base)) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    return 1;
  }
  base.free_rotation = false;  // the base scene locks rotation (the paper's choice)
  std::vector<double> bx, by, br;
  bx.swap(base.particles.x_m);
  by.swap(base.particles.y_m);
  br.swap(base.particles.radius_m);
  const double width = base.walls[0].p1_m.x;
  const std::uint32_t copies = (n_big + n0 - 1) / n0;
  Scene sc = base;
  sc.particles = ParticleInit{};
  sc.particles.x_m.reserve(static_cast<std::size_t>(copies) * n0);
  sc.particles.y_m.reserve(static_cast<std::size_t>(copies) * n0);
  sc.particles.radius_m.reserve(static_cast<std::size_t>(copies) * n0);
  double ymax = 0.0;
  for (std::uint32_t k = 0; k < copies; ++k) {
    for (std::uint32_t p = 0; p < n0; ++p) {
      sc.particles.x_m.push_back(bx[p] + k * width * 1.001);
      sc.particles.y_m.push_back(by[p]);
      sc.particles.radius_m.push_back(br[p]);
      ymax = std::max(ymax, by[p]);
    }
  }
  std::vector<double>().swap(bx);
  std::vector<double>().swap(by);
  std::vector<double>().swap(br);
  const double total_w = copies * width * 1.001;
  sc.walls[0].p1_m.x = total_w;
  sc.walls[2].p0_m.x = total_w;
  sc.walls[2].p1_m.x = total_w;
  sc.guards.domain = Box{-width, -width, total_w + width, 4.0 * ymax + width};
  sc.time_step.dt_s = dt;
  State st = make_state(sc);
  const std::uint32_t n = st.particles.size();
  // The run keeps only the State: drop the scene's copy of the initial arrays.
  ParticleInit().x_m.swap(sc.particles.x_m);
  sc.particles = ParticleInit{};
  sc.particles.x_m = {0.0};  // keep the scene valid-looking (not used after make_state)
  sc.particles.y_m = {0.0};
  sc.particles.radius_m = {1.0};
  const long hwm_setup_kb = status_kb("VmHWM:");
  const bool reset = reset_peak_rss();
  const long rss_before_kb = status_kb("VmRSS:");
  std::uint64_t rebuilds0 = st.neighbour.rebuilds;
  const std::uint64_t steps = 100;
  const double t0 = now_s();
  for (std::uint64_t k = 0; k < steps; ++k) {
    if (k == 50) st.neighbour.rebuild_requested = true;
    step(sc, st);
  }
  const double t1 = now_s();
  rebuild_neighbours(sc, st, Resort::now);  // include a re-sort in the peak
  const long hwm_kb = status_kb("VmHWM:");
  std::printf("big bed: %u discs (%u copies of the settled bed), %u contacts in the list (%.2f per disc), "
              "%llu rebuilds during the timed steps\n",
              n, copies, st.contacts.size(), static_cast<double>(st.contacts.size()) / n,
              static_cast<unsigned long long>(st.neighbour.rebuilds - rebuilds0));
  std::printf("big bed: %.1f ns/particle-step (1 thread, %llu steps incl. one forced rebuild)\n",
              (t1 - t0) * 1e9 / (static_cast<double>(steps) * n), static_cast<unsigned long long>(steps));
  std::printf("big bed: State arrays %.1f bytes/disc; RSS before stepping %.1f bytes/disc\n",
              static_cast<double>(state_bytes(st)) / n, rss_before_kb * 1024.0 / n);
  std::printf("big bed: peak RSS during stepping + rebuild + re-sort (VmHWM after reset%s) %.1f bytes/disc; "
              "peak RSS including set-up (tiling, scene arrays, generation) %.1f bytes/disc\n",
              reset ? "" : " FAILED: includes set-up", hwm_kb * 1024.0 / n, hwm_setup_kb * 1024.0 / n);
  std::printf("bytes_per_particle_1e6=%.1f\n", hwm_kb * 1024.0 / n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint32_t n = 20000, n_big = 1000000;
  std::uint64_t steps = 2000;
  int repeat = 3;
  double skin_over_rmin = 0.0;  // 0 = the scene's default skin
  bool big = true, rebuild = true;
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--big-child") && a + 4 < argc) {  // internal: the 1e6 child
      return big_child(argv[a + 1], static_cast<std::uint32_t>(std::atol(argv[a + 2])),
                       static_cast<std::uint32_t>(std::atol(argv[a + 3])), std::atof(argv[a + 4]));
    }
    if (!std::strcmp(argv[a], "--n") && a + 1 < argc) n = static_cast<std::uint32_t>(std::atol(argv[++a]));
    else if (!std::strcmp(argv[a], "--steps") && a + 1 < argc) steps = static_cast<std::uint64_t>(std::atoll(argv[++a]));
    else if (!std::strcmp(argv[a], "--repeat") && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--big") && a + 1 < argc) n_big = static_cast<std::uint32_t>(std::atol(argv[++a]));
    else if (!std::strcmp(argv[a], "--skin-over-rmin") && a + 1 < argc) skin_over_rmin = std::atof(argv[++a]);
    else if (!std::strcmp(argv[a], "--no-big")) big = false;
    else if (!std::strcmp(argv[a], "--no-rebuild")) rebuild = false;
    else {
      std::fprintf(stderr,
                   "usage: %s [--n N] [--steps S] [--repeat R] [--skin-over-rmin S] [--big N_BIG] [--no-big] "
                   "[--no-rebuild]\n",
                   argv[0]);
      return 2;
    }
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // progress shows when piped
  std::printf("load average at start: %s (2 cores; figures are best of %d runs)\n", loadavg().c_str(), repeat);
  // The bed is cached next to the executable.
  const BedSpec spec = step_bench_spec(n);
  char exe[4096] = {0};
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  std::string dir = len > 0 ? std::string(exe, static_cast<std::size_t>(len)) : std::string("./x");
  dir = dir.substr(0, dir.find_last_of('/'));
  const std::string cache = dir + "/dem_step_bed_n" + std::to_string(n) + "_seed" + std::to_string(spec.seed) + ".bin";
  Bed bed;
  const double t0 = now_s();
  if (!read_bed(cache, spec, bed)) {
    bed = make_settled_bed(spec);
    std::printf("settled bed: %u discs, radii [%g, %g] m, kn = ks = %g N/m, tan_phi_mu = %g, free rotation; settled "
                "in %llu steps (%.1f s, unbalanced-force ratio %.2g, %s); cached in %s\n",
                bed.state.particles.size(), spec.r_min_m, spec.r_max_m, spec.k_normal_N_per_m, spec.tan_phi_mu,
                static_cast<unsigned long long>(bed.settle_steps), now_s() - t0, bed.settle_ratio_reached,
                to_string(bed.settle_status), cache.c_str());
    write_bed_cache(cache, spec, bed.scene);
  } else {
    std::printf("settled bed: %u discs, radii [%g, %g] m, kn = ks = %g N/m, tan_phi_mu = %g, free rotation; read from "
                "%s\n",
                bed.state.particles.size(), spec.r_min_m, spec.r_max_m, spec.k_normal_N_per_m, spec.tan_phi_mu,
                cache.c_str());
  }
  bed.scene.free_rotation = false;  // the base scene locks rotation (the paper's choice)
  conform_state(bed.scene, bed.state);

  // One dt for every variant: half the smallest critical step over the variants (rotation
  // has the smallest), so the variants differ only by the work per step.
  Scene rot = bed.scene;
  rot.free_rotation = true;
  const State srot = make_state(rot);
  const double dt = 0.5 * std::min(bed.state.dt_critical_s, srot.dt_critical_s);
  std::printf("dt = %.4g s (critical: %.4g s locked rotation, %.4g s free rotation); %llu timed steps per run\n", dt,
              bed.state.dt_critical_s, srot.dt_critical_s, static_cast<unsigned long long>(steps));

  const Variant variants[] = {
      {"base (gravity+walls+friction)", false, false, false},
      {"+ bonds (DF)", true, false, false},
      {"+ local damping", false, true, false},
      {"+ free rotation", false, false, true},
      // What a scene leaves out is compiled out of its loop (step.cpp): the base scene is the
      // loop without the component. The same components switched on but doing nothing show
      // what that saves (the cliff's expansion stages run with the bond law on, no bond yet).
      {"+ bonds on, none bonded (inert)", true, false, false, true},
      {"+ damping on, alpha = 0 (inert)", false, true, false, true},
      {"base again (drift check)", false, false, false},
  };
  double base1 = 0.0, base2 = 0.0;
  std::printf("(contacts: touching or bonded at the end; rebuilds: neighbour rebuilds in the timed steps)\n");
  std::printf("%-32s %12s %12s %10s %10s %10s\n", "variant", "1 thr ns/ps", "2 thr ns/ps", "speed-up", "contacts",
              "rebuilds");
  for (const Variant& v : variants) {
    Scene sc = bed.scene;
    sc.time_step.dt_s = dt;
    if (skin_over_rmin > 0.0) sc.neighbour.skin_m = skin_over_rmin * spec.r_min_m;
    if (v.bonds) sc.bonds = Bonds{BondModel::DF, v.inert ? 0.0 : 1.0e3, false};  // strong: none break
    if (v.damping) sc.damping = LocalDamping{v.inert ? 0.0 : 0.05};
    sc.free_rotation = v.rotation;
    std::uint32_t nc = 0;
    std::uint64_t nr = 0;
    sc.threads = 1;
    const double t_1 = time_variant(sc, steps, repeat, &nc, &nr);
    sc.threads = 2;
    const double t_2 = time_variant(sc, steps, repeat, nullptr, nullptr);
    if (&v == &variants[0]) {
      base1 = t_1;
      base2 = t_2;
    }
    std::printf("%-32s %12.2f %12.2f %10.2f %10u %10llu\n", v.name, t_1, t_2, t_1 / t_2, nc,
                static_cast<unsigned long long>(nr));
    std::fflush(stdout);
  }
  std::printf("demla_ns_per_particle_step_1thread=%.2f demla_ns_per_particle_step_2threads=%.2f speedup_2threads=%.2f\n",
              base1, base2, base1 / base2);
  std::printf("load average after the timings: %s\n", loadavg().c_str());

  if (rebuild) {
    // The rebuild alone, then with one disc 300 m above the bed (outside every wall's span).
    Scene far = bed.scene;
    const double width = far.walls[0].p1_m.x;
    far.particles.x_m.push_back(0.5 * width);
    far.particles.y_m.push_back(300.0);
    far.particles.radius_m.push_back(spec.r_min_m);
    if (!far.particles.vx_m_per_s.empty()) far.particles.vx_m_per_s.push_back(0.0);
    if (!far.particles.vy_m_per_s.empty()) far.particles.vy_m_per_s.push_back(0.0);
    if (!far.particles.fixed.empty()) far.particles.fixed.push_back(0);
    if (far.guards.domain) far.guards.domain->y_max_m = std::max(far.guards.domain->y_max_m, 301.0);
    const double r_never = time_rebuild(bed.scene, Resort::never, repeat);
    const double r_now = time_rebuild(bed.scene, Resort::now, repeat);
    const double f_never = time_rebuild(far, Resort::never, repeat);
    const double f_now = time_rebuild(far, Resort::now, repeat);
    std::printf("rebuild (1 thread): %u discs %.3f ms (%.1f ns/disc), with re-sort %.3f ms; plus one disc 300 m "
                "above the bed: %.3f ms, with re-sort %.3f ms\n",
                bed.state.particles.size(), r_never, r_never * 1e6 / bed.state.particles.size(), r_now, f_never,
                f_now);
    std::printf("rebuild_ms=%.3f rebuild_far_disc_ms=%.3f\n", r_never, f_never);
  }

  if (big) {
    char tmpl[] = "/tmp/demla_bench_bed_XXXXXX";
    const int fd = mkstemp(tmpl);
    if (fd < 0) {
      std::fprintf(stderr, "mkstemp failed\n");
      return 1;
    }
    close(fd);
    write_bed_cache(tmpl, spec, bed.scene);
    std::fflush(stdout);
    const std::string n0 = std::to_string(n), nb = std::to_string(n_big);
    std::ostringstream dts;
    dts.precision(17);
    dts << dt;
    const std::string dt_s = dts.str();
    char* args[] = {argv[0], const_cast<char*>("--big-child"), tmpl, const_cast<char*>(n0.c_str()), const_cast<char*>(nb.c_str()),
                    const_cast<char*>(dt_s.c_str()), nullptr};
    pid_t pid = 0;
    extern char** environ;
    const int rc = posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, args, environ);
    int status = 0;
    if (rc == 0) waitpid(pid, &status, 0);
    std::remove(tmpl);
    if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::fprintf(stderr, "big-bed child failed\n");
      return 1;
    }
  }
  return 0;
}
