// Stability-chart throughput: first failures per second of `demla bound --chart`'s grid
// (phi = 0..45 by 5, beta = 45..90 by 5: 100 points, 99 with beta > phi), on 1 thread and
// on every core, best of N rounds each, the two thread counts alternating so both see the
// same machine. Prints the CPU time too (the machines are shared) and the target
// (>= 1000 first failures per second on one core). The 2-thread result is checked equal to
// the 1-thread one, point by point.
//
// Usage: demla_bench_la_chart [--rounds N] (default 5)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <thread>

#include "demla/la/practice.hpp"

namespace {

double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  int rounds = 5;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--rounds") == 0) rounds = std::max(1, std::atoi(argv[i + 1]));
  demla::la::ChartGrid grid;
  for (int p = 0; p <= 45; p += 5) grid.phi_deg.push_back(p);
  for (int b = 45; b <= 90; b += 5) grid.beta_deg.push_back(b);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double best[2] = {1e300, 1e300}, cpu[2] = {0, 0};
  std::size_t computed = 0;
  bool same = true;
  double loadavg[3] = {0, 0, 0};
  if (FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf %lf %lf", &loadavg[0], &loadavg[1], &loadavg[2]) != 3) loadavg[0] = -1;
    std::fclose(f);
  }
  std::printf("== stability chart throughput: %zu x %zu grid, %d rounds, load average %.2f %.2f %.2f\n",
              grid.phi_deg.size(), grid.beta_deg.size(), rounds, loadavg[0], loadavg[1], loadavg[2]);
  for (int r = 0; r < rounds; ++r) {
    demla::la::ChartResult res[2];
    for (int k = 0; k < 2; ++k) {
      grid.threads = k == 0 ? 1 : cores;
      const double c0 = cpu_s();
      res[k] = demla::la::stability_chart(grid);
      const double c1 = cpu_s() - c0;
      if (res[k].wall_time_s < best[k]) {
        best[k] = res[k].wall_time_s;
        cpu[k] = c1;
      }
    }
    computed = 0;
    for (std::size_t i = 0; i < res[0].points.size(); ++i) {
      computed += res[0].points[i].first.found ? 1 : 0;
      same = same && res[0].points[i].first.c_over_gammaH == res[1].points[i].first.c_over_gammaH;
    }
  }
  const double rate1 = double(computed) / best[0], rate2 = double(computed) / best[1];
  std::printf("points computed: %zu\n", computed);
  std::printf("1 thread : best %.4f s wall (%.4f s CPU) = %.0f first failures per second\n", best[0], cpu[0], rate1);
  std::printf("%d threads: best %.4f s wall (%.4f s CPU) = %.0f first failures per second (speed-up %.2f)\n", cores,
              best[1], cpu[1], rate2, best[0] / best[1]);
  std::printf("results identical for 1 and %d threads: %s\n", cores, same ? "yes" : "NO");
  std::printf("target >= 1000 first failures per second on one core: %s (%.0f)\n", rate1 >= 1000 ? "met" : "NOT met",
              rate1);
  return same ? 0 : 1;
}
