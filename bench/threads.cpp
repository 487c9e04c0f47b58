// Thread wait policy of the DEM step (not a test: it prints figures).
//
// The same bed stepped on 1 and on 2 threads, first on an otherwise idle machine, then with a
// busy-loop process pinned to one core (another user's job on a shared laptop or cluster
// node), side by side in one run. Targets: the idle 2-thread speed-up on the peer bed >= 1.8;
// with one core busy, 2 threads take at most 1.2 x the time of 1 thread.
//
// Beds: the peer benchmark's settled bed (bench/peer_demla.cpp, bench/dem_step.cpp: 20 000
// unbonded discs, radii uniform in [1, 3] mm, three walls; a ~0.2 ms step on 2 threads) and a
// small one of the same spec (2 000 discs, the size of the small cliff: only the contact pass
// forks, a ~30 us step). Both are cached next to the executable (settling takes ~30 s).
//
// Every policy runs in its own child process, because the OpenMP runtime reads its wait
// policy once, at program start:
//   default   the environment without OMP_WAIT_POLICY / GOMP_SPINCOUNT: what a user gets
//   active    OMP_WAIT_POLICY=active (threads spin while they wait)
//   passive   OMP_WAIT_POLICY=passive (threads sleep at once)
//   spin10k   GOMP_SPINCOUNT=10000 (spin a little, then sleep)
// In each child, for each bed: R rounds of (1 thread, 2 threads) idle, then the busy loop
// starts on the last allowed core and R rounds of (1 thread, 2 threads) again. A timing is S
// steps (the small bed: S x 10) after a warm-up, from make_state of the bed's positions; the
// table gives the median of the R rounds (all rounds in brackets) and the process CPU time
// per disc-step (with one core busy, a spinning thread shows as CPU time well above 1 x).
//
// Usage: demla_bench_threads [--steps S] [--repeat R] [--policies default,active,...]
//                            [--n N] [--small-n N]
// Last line: default_speedup_idle=X default_ratio_busy=Y (peer bed), the targets' figures.
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_util.hpp"
#include "demla/dem/protocols.hpp"
#include "demla/dem/step.hpp"

extern char** environ;

using namespace demla::dem;

namespace {

using demla::bench::cpu_s;
using demla::bench::loadavg;
using demla::bench::now_s;

struct Policy {
  const char* name;
  std::vector<std::string> env;  // added to the environment (after removing the OpenMP wait keys)
};

const std::vector<Policy>& policies() {
  static const std::vector<Policy> p = {
      {"default", {}},
      {"active", {"OMP_WAIT_POLICY=active"}},
      {"passive", {"OMP_WAIT_POLICY=passive"}},
      {"spin10k", {"GOMP_SPINCOUNT=10000"}},
  };
  return p;
}

std::string exe_dir() {
  char exe[4096] = {0};
  const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
  std::string dir = len > 0 ? std::string(exe, static_cast<std::size_t>(len)) : std::string("./x");
  return dir.substr(0, dir.find_last_of('/'));
}

// The settled bed of n discs (the peer spec), from the cache or settled now and cached.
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
  sc.free_rotation = false;  // the peer benchmark's base scene
  // The peer benchmark's dt: half the smaller critical step (locked or free rotation).
  Scene rot = sc;
  rot.free_rotation = true;
  sc.time_step.dt_s = 0.5 * std::min(make_state(sc).dt_critical_s, make_state(rot).dt_critical_s);
  return sc;
}

// ---- The busy loop: another process keeping one core busy.
[[noreturn]] void busy_loop() {
  volatile std::uint64_t x = 0;
  for (;;) x = x + 1;
}

// The busy loop started as a child process pinned to the last core this process may use.
pid_t start_busy(const char* argv0, int* cpu_out) {
  cpu_set_t set;
  CPU_ZERO(&set);
  sched_getaffinity(0, sizeof set, &set);
  int cpu = -1;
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
  for (int k = 0; k < 20; ++k) step(sc, st);  // warm-up: thread pool, caches, load balance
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
  double med() const { return median(wall); }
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

// One policy (this process's environment) on one bed: the four series, then a RESULT line.
void child_bed(const char* argv0, const char* policy, const char* label, std::uint32_t n, std::uint64_t steps,
               int repeat) {
  const Scene sc = bed(n);
  Series s[4];  // idle 1, idle 2, busy 1, busy 2
  for (int phase = 0; phase < 2; ++phase) {
    int cpu = -1;
    const pid_t busy = phase == 1 ? start_busy(argv0, &cpu) : 0;
    for (int rep = 0; rep < repeat; ++rep) {
      for (int t = 1; t <= 2; ++t) {
        const Timing tm = time_steps(sc, t, steps);
        s[2 * phase + t - 1].wall.push_back(tm.wall_ns);
        s[2 * phase + t - 1].cpu.push_back(tm.cpu_ns);
      }
    }
    if (busy) stop_busy(busy);
  }
  const double speedup = s[0].med() / s[1].med(), ratio = s[3].med() / s[2].med();
  std::printf("%-8s %-6s %6u %8.1f %8.1f %7.2f | %8.1f %8.1f %7.2f | cpu %5.1f %5.1f %5.1f %5.1f | [%s] [%s] [%s] [%s]\n",
              policy, label, n, s[0].med(), s[1].med(), speedup, s[2].med(), s[3].med(), ratio, s[0].med_cpu(),
              s[1].med_cpu(), s[2].med_cpu(), s[3].med_cpu(), s[0].rounds().c_str(), s[1].rounds().c_str(),
              s[2].rounds().c_str(), s[3].rounds().c_str());
  std::printf("RESULT policy=%s bed=%s speedup_idle=%.3f ratio_busy=%.3f\n", policy, label, speedup, ratio);
}

int child(const char* argv0, const char* policy, std::uint32_t n, std::uint32_t small_n, std::uint64_t steps,
          int repeat) {
  child_bed(argv0, policy, "peer", n, steps, repeat);
  child_bed(argv0, policy, "small", small_n, steps * n / small_n, repeat);
  return 0;
}

// The environment of a policy's child: this one without the OpenMP wait keys, plus the policy's.
std::vector<std::string> child_env(const Policy& p) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) {
    if (!std::strncmp(*e, "OMP_WAIT_POLICY=", 16) || !std::strncmp(*e, "GOMP_SPINCOUNT=", 15)) continue;
    env.emplace_back(*e);
  }
  env.insert(env.end(), p.env.begin(), p.env.end());
  return env;
}

// Runs the child of one policy; its RESULT lines are read back from a pipe and echoed.
std::vector<std::string> run_child(const Policy& p, const std::vector<std::string>& args) {
  std::vector<std::string> env = child_env(p);
  std::vector<char*> envp, argvp;
  for (std::string& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  std::vector<std::string> a = args;
  for (std::string& s : a) argvp.push_back(s.data());
  argvp.push_back(nullptr);
  int fds[2];
  if (pipe(fds) != 0) std::exit(1);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  pid_t pid = 0;
  if (posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argvp.data(), envp.data()) != 0) {
    std::fprintf(stderr, "cannot start the child of policy %s\n", p.name);
    std::exit(1);
  }
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  std::vector<std::string> results;
  std::string line;
  char buf[4096];
  ssize_t k = 0;
  while ((k = read(fds[0], buf, sizeof buf)) > 0) {
    for (ssize_t i = 0; i < k; ++i) {
      if (buf[i] != '\n') {
        line += buf[i];
        continue;
      }
      if (line.rfind("RESULT ", 0) == 0) {
        results.push_back(line);
      } else {
        std::printf("%s\n", line.c_str());
      }
      line.clear();
    }
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "the child of policy %s failed\n", p.name);
    std::exit(1);
  }
  return results;
}

double field(const std::string& line, const char* key) {
  const std::size_t at = line.find(std::string(" ") + key + "=");
  return at == std::string::npos ? 0.0 : std::atof(line.c_str() + at + std::strlen(key) + 2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && !std::strcmp(argv[1], "--busy")) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(std::atoi(argv[2]), &set);
    sched_setaffinity(0, sizeof set, &set);
    busy_loop();
  }
  if (argc == 7 && !std::strcmp(argv[1], "--child")) {
    std::setvbuf(stdout, nullptr, _IOLBF, 0);
    return child(argv[0], argv[2], static_cast<std::uint32_t>(std::atol(argv[3])),
                 static_cast<std::uint32_t>(std::atol(argv[4])), std::strtoull(argv[5], nullptr, 10), std::atoi(argv[6]));
  }
  std::uint64_t steps = 1000;
  int repeat = 3;
  std::uint32_t n = 20000, small_n = 2000;
  std::string wanted = "default,active,passive,spin10k";
  for (int a = 1; a < argc; ++a) {
    if (!std::strcmp(argv[a], "--steps") && a + 1 < argc) steps = std::strtoull(argv[++a], nullptr, 10);
    else if (!std::strcmp(argv[a], "--repeat") && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else if (!std::strcmp(argv[a], "--policies") && a + 1 < argc) wanted = argv[++a];
    else if (!std::strcmp(argv[a], "--n") && a + 1 < argc) n = static_cast<std::uint32_t>(std::atol(argv[++a]));
    else if (!std::strcmp(argv[a], "--small-n") && a + 1 < argc) small_n = static_cast<std::uint32_t>(std::atol(argv[++a]));
    else {
      std::fprintf(stderr, "usage: %s [--steps S] [--repeat R] [--policies default,active,passive,spin10k] [--n N] [--small-n N]\n",
                   argv[0]);
      return 2;
    }
  }
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  std::printf("load average at start: %s (%ld cores online); %llu steps per timing (small bed: x %u), median of %d rounds\n",
              loadavg().c_str(), sysconf(_SC_NPROCESSORS_ONLN), static_cast<unsigned long long>(steps), n / small_n, repeat);
  (void)bed(n);  // settle and cache the beds once, before any child times them
  (void)bed(small_n);
  std::printf("ns per disc-step, median of the rounds; speed-up = idle 1 thr / 2 thr; ratio = busy 2 thr / 1 thr; cpu = "
              "process CPU ns per disc-step (idle 1, idle 2, busy 1, busy 2)\n");
  std::printf("%-8s %-6s %6s %8s %8s %7s | %8s %8s %7s |\n", "policy", "bed", "discs", "idle 1", "idle 2", "speedup",
              "busy 1", "busy 2", "ratio");
  double def_speedup = 0.0, def_ratio = 0.0;
  bool found_default = false;
  for (const Policy& p : policies()) {
    if (("," + wanted + ",").find(std::string(",") + p.name + ",") == std::string::npos) continue;
    const std::vector<std::string> res =
        run_child(p, {argv[0], "--child", p.name, std::to_string(n), std::to_string(small_n), std::to_string(steps),
                      std::to_string(repeat)});
    for (const std::string& r : res) {
      if (std::string(p.name) == "default" && r.find(" bed=peer ") != std::string::npos) {
        def_speedup = field(r, "speedup_idle");
        def_ratio = field(r, "ratio_busy");
        found_default = true;
      }
    }
  }
  std::printf("load average at the end: %s\n", loadavg().c_str());
  if (found_default) {
    std::printf("targets (default policy, peer bed): idle speed-up %.2f (>= 1.8: %s); one core busy, 2 threads / 1 thread "
                "%.2f (<= 1.2: %s)\n",
                def_speedup, def_speedup >= 1.8 ? "met" : "NOT met", def_ratio, def_ratio <= 1.2 ? "met" : "NOT met");
    std::printf("default_speedup_idle=%.3f default_ratio_busy=%.3f\n", def_speedup, def_ratio);
  }
  return 0;
}
