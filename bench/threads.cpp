// Thread wait policy of the DEM step (not a test: it prints figures).
//
// The same bed stepped on 1 and on 2 threads, first on an otherwise idle machine, then with a
// busy-loop process pinned to one core (another user's job on a shared laptop or cluster
// node), side by side in one run. Targets: the idle 2-thread speed-up on the peer bed >= 1.8;
// with one core busy, 2 threads take at most 1.2 x the time of 1 thread.
//
// Beds: the peer benchmark's settled bed (bench/peer_demla.cpp, bench/dem_step.cpp: 20 000
// unbonded discs, radii uniform in [1, 3] mm, three walls; a ~0.2 ms step on 2 threads) and a
// small one of the same spec (3 000 discs, about the small cliff's size: only the contact pass
// is cut in two, a ~50 us step). Both are cached next to the executable.
//
// The 2-thread timings run under several wait policies of the engine (demla/dem/threads.hpp):
// "default" (the library's: spin at most 20 us, then sleep; passes on one thread for a while
// after a thread was seen preempted), "N" (spin at most N us, then sleep, no back-off: 0 is
// OMP_WAIT_POLICY=passive), "Nb" (N us with the back-off) and "inf" (never sleep, no back-off:
// OMP_WAIT_POLICY=active; libgomp's default, which the engine used before it had its own
// threads, spins 300 000 times before it sleeps). Each round times 1 thread, then 2 threads under every policy; R rounds idle,
// then the busy loop starts on the last allowed core and R rounds again. A timing is S steps
// (the small bed: S n / n_small) after a warm-up, from make_state of the bed's positions; the
// table gives the median of the R rounds (all rounds in brackets), the idle speed-up also of
// the best rounds (the least disturbed by other users of the machine: the idle target is
// checked on it, the busy one on the medians) and the process CPU time per disc-step (a
// thread that spins shows as CPU time well above the 1-thread figure).
//
// Usage: demla_bench_threads [--steps S] [--repeat R] [--wait default,0,20,20b,inf] [--n N]
//                            [--small-n N]
// Last lines: the targets with the default wait policy (peer bed), then
// default_speedup_idle=X default_ratio_busy=Y.
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"
#include "demla/dem/threads.hpp"

extern char** environ;

using namespace demla::dem;

namespace {

using demla::bench::cpu_s;
using demla::bench::loadavg;
using demla::bench::now_s;

std::string exe_dir() {
  char exe[4096] = {0};
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  std::string dir = len > 0 ? std::string(exe, static_cast<std::size_t>(len)) : std::string("./x");
  return dir.substr(0, dir.find_last_of('/'));
}

// The settled bed of n discs (the peer spec), from the cache or settled now and cached; the
// peer benchmark's base scene and dt (half the smaller critical step, locked or free rotation).
Scene bed(std::uint32_t n) {
  const BedSpec spec = demla::bench::peer_bed_spec(n);
  const std::string path = demla::bench::bed_cache_path(exe_dir(), spec);
  Scene sc;
  if (!demla::bench::read_bed_cache(path, spec, sc)) {
    const double t0 = now_s();
    const Bed b = make_settled_bed(spec);
    std::printf("settled a bed of %u discs in %.1f s (%llu steps); cached in %s\n", n, now_s() - t0,
                static_cast<unsigned long long>(b.settle_steps), path.c_str());
    demla::bench::write_bed_cache(path, spec, b.scene);
    sc = b.scene;
  }
  sc.free_rotation = false;
  Scene rot = sc;
  rot.free_rotation = true;
  sc.time_step.dt_s = 0.5 * std::min(make_state(sc).dt_critical_s, make_state(rot).dt_critical_s);
  return sc;
}

// ---- The busy loop: another process keeping one core busy.
[[noreturn]] void busy_loop(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  sched_setaffinity(0, sizeof set, &set);
  volatile std::uint64_t x = 0;
  for (;;) x = x + 1;
}

// The busy loop as a child process pinned to the last core this process may use.
pid_t start_busy(const char* argv0, int* cpu_out) {
  cpu_set_t set;
  CPU_ZERO(&set);
  sched_getaffinity(0, sizeof set, &set);
  int cpu = 0;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) cpu = c;
  }
  std::string cpu_arg = std::to_string(cpu);
  char* args[] = {const_cast<char*>(argv0), const_cast<char*>("--busy"), cpu_arg.data(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, args, environ) != 0) {
    std::fprintf(stderr, "cannot start the busy loop\n");
    std::exit(1);
  }
  *cpu_out = cpu;
  usleep(200000);  // let it settle on its core
  return pid;
}

void stop_busy(pid_t pid) {
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

struct Timing {
  double wall_ns = 0.0;  // ns per disc-step
  double cpu_ns = 0.0;   // process CPU ns per disc-step (all threads)
};

Timing time_steps(Scene sc, int threads, std::uint64_t steps) {
  sc.threads = threads;
  State st = make_state(sc);
  for (int k = 0; k < 20; ++k) step(sc, st);  // warm-up: threads started, caches, load balance
  const double c0 = cpu_s(), t0 = now_s();
  for (std::uint64_t k = 0; k < steps; ++k) step(sc, st);
  const double t1 = now_s(), c1 = cpu_s();
  const double per = 1e9 / (static_cast<double>(steps) * st.particles.size());
  return {(t1 - t0) * per, (c1 - c0) * per};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

struct Series {
  std::vector<double> wall, cpu;
  void add(const Timing& t) {
    wall.push_back(t.wall_ns);
    cpu.push_back(t.cpu_ns);
  }
  double med() const { return median(wall); }
  double best() const { return *std::min_element(wall.begin(), wall.end()); }
  double med_cpu() const { return median(cpu); }
  std::string rounds() const {
    std::string s;
    for (double v : wall) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s%.1f", s.empty() ? "" : " ", v);
      s += buf;
    }
    return s;
  }
};

// A wait policy of the 2-thread timings: "default" (the library's), "N" (spin at most N us,
// then sleep; no back-off), "Nb" (the same with the back-off after a preemption), "inf".
struct Spin {
  std::string name;
  ThreadWait wait;
};

Spin parse_spin(const std::string& w) {
  if (w == "default") return {"default", ThreadWait{}};
  ThreadWait t;
  t.back_off = !w.empty() && w.back() == 'b';
  const std::string num = t.back_off ? w.substr(0, w.size() - 1) : w;
  t.spin_us = num == "inf" ? INFINITY : std::atof(num.c_str());
  return {w, t};
}

std::string describe(const ThreadWait& w) {
  char buf[96];
  if (w.back_off) {
    std::snprintf(buf, sizeof buf, "spin %g us, back-off %g ms", w.spin_us, w.back_off_ms);
  } else {
    std::snprintf(buf, sizeof buf, "spin %g us, no back-off", w.spin_us);
  }
  return buf;
}

struct BedResult {
  double speedup_idle = 0.0;  // best of the rounds, 1 thread / 2 threads: the least disturbed
  double ratio_busy = 0.0;    // median of the rounds, 2 threads / 1 thread: the typical cost
};

// One bed: R rounds idle, then R rounds with the busy loop; the table rows, one per spin time.
BedResult time_bed(const char* argv0, const char* label, std::uint32_t n, std::uint64_t steps, int repeat,
                   const std::vector<Spin>& spins) {
  const Scene sc = bed(n);
  const ThreadWait wait0 = thread_wait();
  Series one[2];
  std::vector<Series> two[2] = {std::vector<Series>(spins.size()), std::vector<Series>(spins.size())};
  int cpu = -1;
  for (int phase = 0; phase < 2; ++phase) {
    const pid_t busy = phase == 1 ? start_busy(argv0, &cpu) : 0;
    for (int rep = 0; rep < repeat; ++rep) {
      one[phase].add(time_steps(sc, 1, steps));
      for (std::size_t k = 0; k < spins.size(); ++k) {
        set_thread_wait(spins[k].wait);
        two[phase][k].add(time_steps(sc, 2, steps));
      }
      set_thread_wait(wait0);
    }
    if (busy) stop_busy(busy);
  }
  std::printf("%s bed, %u discs, %llu steps per timing; busy loop on cpu %d; 1 thread: idle %.1f (best %.1f) [%s] cpu %.1f, "
              "busy %.1f [%s] cpu %.1f\n",
              label, n, static_cast<unsigned long long>(steps), cpu, one[0].med(), one[0].best(), one[0].rounds().c_str(),
              one[0].med_cpu(), one[1].med(), one[1].rounds().c_str(), one[1].med_cpu());
  std::printf("  %-8s %8s %8s %8s %6s | %8s %8s %6s | rounds: idle 2 thr; busy 2 thr\n", "wait", "idle 2", "speedup",
              "best-of", "cpu", "busy 2", "ratio", "cpu");
  BedResult out;
  for (std::size_t k = 0; k < spins.size(); ++k) {
    const double speedup = one[0].med() / two[0][k].med(), best = one[0].best() / two[0][k].best();
    const double ratio = two[1][k].med() / one[1].med();
    std::printf("  %-8s %8.1f %8.2f %8.2f %6.1f | %8.1f %8.2f %6.1f | [%s] [%s]\n", spins[k].name.c_str(),
                two[0][k].med(), speedup, best, two[0][k].med_cpu(), two[1][k].med(), ratio, two[1][k].med_cpu(),
                two[0][k].rounds().c_str(), two[1][k].rounds().c_str());
    if (spins[k].name == "default") out = {best, ratio};
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && !std::strcmp(argv[1], "--busy")) busy_loop(std::atoi(argv[2]));
  std::uint64_t steps = 1000;
  int repeat = 3;
  std::uint32_t n = 20000, small_n = 3000;
  std::string wanted = "default,0,20,inf";
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--steps") && a + 1 < argc) steps = std::strtoull(argv[++a], nullptr, 10);
    else if (!std::strcmp(argv[a], "--repeat") && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--wait") && a + 1 < argc) wanted = argv[++a];
    else if (!std::strcmp(argv[a], "--n") && a + 1 < argc) n = static_cast<std::uint32_t>(std::atol(argv[++a]));
    else if (!std::strcmp(argv[a], "--small-n") && a + 1 < argc) small_n = static_cast<std::uint32_t>(std::atol(argv[++a]));
    else {
      std::fprintf(stderr, "usage: %s [--steps S] [--repeat R] [--wait default,0,20,20b,inf] [--n N] [--small-n N]\n", argv[0]);
      return 2;
    }
  }
  std::vector<Spin> spins;
  for (std::size_t at = 0; at <= wanted.size();) {
    const std::size_t end = std::min(wanted.find(',', at), wanted.size());
    if (end > at) spins.push_back(parse_spin(wanted.substr(at, end - at)));
    at = end + 1;
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("load average at start: %s (%ld cores online); median of %d rounds; ns per disc-step; default wait: %s\n",
              loadavg().c_str(), sysconf(_SC_NPROCESSORS_ONLN), repeat, describe(ThreadWait{}).c_str());
  (void)bed(n);  // settle and cache both beds before any timing
  (void)bed(small_n);
  std::printf("speedup = idle 1 thread / idle 2 threads (medians; best-of: the best rounds, the least disturbed by other "
              "users); ratio = busy 2 threads / busy 1 thread (medians; one core kept busy by another process); cpu = process "
              "CPU ns per disc-step (median)\n");
  const BedResult peer = time_bed(argv[0], "peer", n, steps, repeat, spins);
  (void)time_bed(argv[0], "small", small_n, steps * n / small_n, repeat, spins);
  std::printf("load average at the end: %s\n", loadavg().c_str());
  std::printf("targets (default wait, peer bed): idle speed-up (best-of) %.2f (>= 1.8: %s); one core busy, 2 threads / 1 "
              "thread (median) %.2f (<= 1.2: %s)\n",
              peer.speedup_idle, peer.speedup_idle >= 1.8 ? "met" : "NOT met",
              peer.ratio_busy, peer.ratio_busy <= 1.2 ? "met" : "NOT met");
  std::printf("default_speedup_idle=%.3f default_ratio_busy=%.3f\n", peer.speedup_idle, peer.ratio_busy);
  return 0;
}
