// The DEM cliff's speed: `demla_bench_cliff RUN_DIR [--steps N] [--repeats R]`.
//  1. From RUN_DIR/cliff.json (a finished `demla cliff --out RUN_DIR` run): the wall time, the
//     steps of every preparation stage and of the weathering (per failure: bracket and follow;
//     under the weathering fronts, per event: its time in years and its follow to rest), and
//     disc-steps per second overall.
//  2. Thread scaling of the bonded cliff: the run file's last checkpoint of the preparation
//     (the prepared cliff at rest, every contact bonded), stepped N steps undamped in the
//     weathering scene on 1 thread and on 2 threads, alternately R times (the machine is shared:
//     the ratio of one run's interleaved timings, best of R each), printing ns per disc-step
//     and the speed-up. Results are bit-identical for any thread count (tested elsewhere), so
//     this measures only time. `--steps 0` prints part 1 only.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "demla/experiments/cliff.hpp"
#include "demla/dem/output.hpp"
#include "demla/dem/step.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace demla::dem;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s RUN_DIR [--steps N] [--repeats R]\n", argv[0]);
    return 2;
  }
  const fs::path dir = argv[1];
  std::uint64_t steps = 2000;
  int repeats = 3;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--steps")) steps = std::strtoull(argv[i + 1], nullptr, 10);
    if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
  }
  std::ifstream in(dir / "cliff.json");
  if (!in) {
    std::fprintf(stderr, "no %s\n", (dir / "cliff.json").string().c_str());
    return 2;
  }
  json j;
  in >> j;

  // 1. The run's own figures.
  const double particles = j.value("particles", 0.0);
  std::uint64_t prep_steps = 0;
  std::printf("cliff %s: %.0f discs, lambda %g, wall time %.1f s\n", j.value("cliff", std::string()).c_str(), particles,
              j.value("lambda", 0.0), j.value("wall_time_s", 0.0));
  for (const json& s : j["stages"]) {
    const std::uint64_t n = s.value("steps", std::uint64_t{0});
    prep_steps += n;
  }
  std::printf("  preparation: %llu steps in %zu stages", static_cast<unsigned long long>(prep_steps), j["stages"].size());
  // Grouped: the expansion's growth stages, then each named stage.
  std::uint64_t expand = 0;
  for (const json& s : j["stages"]) {
    const std::string name = s.value("name", std::string());
    if (name.rfind("expand ", 0) == 0) expand += s.value("steps", std::uint64_t{0});
  }
  std::printf(" (expansion %llu", static_cast<unsigned long long>(expand));
  for (const json& s : j["stages"]) {
    const std::string name = s.value("name", std::string());
    if (name.rfind("expand ", 0) != 0) std::printf(", %s %llu", name.c_str(), static_cast<unsigned long long>(s.value("steps", std::uint64_t{0})));
  }
  std::printf(")\n");
  std::uint64_t weather_steps = 0;
  double weather_s = 0.0;
  if (j.contains("weathering")) {
    weather_steps = j["weathering"].value("dem_steps", std::uint64_t{0});
    weather_s = j["weathering"].value("wall_time_s", 0.0);
    std::printf("  weathering: %llu steps in %.1f s, %zu failures\n", static_cast<unsigned long long>(weather_steps), weather_s,
                j["failures"].size());
    for (const json& f : j["failures"]) {
      std::printf("    failure %d: bracket %u lowering steps + %u bisections %.1f s, follow %llu steps (%llu of them damped, "
                  "the quiet phase) %.1f s\n",
                  f.value("index", 0), f.value("lowering_steps", 0u), f.value("bisections", 0u), f.value("wall_time_bracket_s", 0.0),
                  static_cast<unsigned long long>(f.value("follow_steps", std::uint64_t{0}) + f.value("quiet_steps", std::uint64_t{0})),
                  static_cast<unsigned long long>(f.value("quiet_steps", std::uint64_t{0})), f.value("wall_time_follow_s", 0.0));
    }
    if (weather_s > 0) {
      std::printf("  weathering: %.3g disc-steps per second (%llu steps x %.0f discs / %.1f s; erosion lowers the count late on)\n",
                  static_cast<double>(weather_steps) * particles / weather_s, static_cast<unsigned long long>(weather_steps), particles,
                  weather_s);
    }
  }
  // Under the weathering fronts (weathering.policy = "fronts"): the fronts' steps (weathering
  // and follow to rest), their cohesion updates, each event in years, and the rate.
  if (j.contains("fronts") && j["fronts"].is_object()) {
    const json& fr = j["fronts"];
    weather_steps = fr.value("dem_steps", std::uint64_t{0});
    weather_s = fr.value("wall_time_s", 0.0);
    std::printf("  fronts: %llu steps (%llu weathering, %llu following events to rest) in %.1f s, %llu cohesion updates, "
                "%.1f years reached, %zu events; stop: %s\n",
                static_cast<unsigned long long>(weather_steps),
                static_cast<unsigned long long>(fr.value("weathering_steps", std::uint64_t{0})),
                static_cast<unsigned long long>(fr.value("follow_steps", std::uint64_t{0})), weather_s,
                static_cast<unsigned long long>(fr.value("cohesion_updates", std::uint64_t{0})), fr.value("time_yr", 0.0),
                fr["events"].size(), fr.value("stop", std::string()).c_str());
    for (const json& e : fr["events"])
      std::printf("    event %d at %.1f yr: %s, L/H %.3f, %u discs moved, follow %llu steps %.1f s\n", e.value("index", 0),
                  e.value("time_yr", 0.0), e.value("kind", std::string()).c_str(), e.value("L_over_H", 0.0),
                  e.value("moved_particles", 0u),
                  static_cast<unsigned long long>(e.value("follow_steps", std::uint64_t{0}) + e.value("quiet_steps", std::uint64_t{0})),
                  e.value("wall_time_follow_s", 0.0));
    if (weather_s > 0)
      std::printf("  fronts: %.3g disc-steps per second (%llu steps x %.0f discs / %.1f s)\n",
                  static_cast<double>(weather_steps) * particles / weather_s, static_cast<unsigned long long>(weather_steps),
                  particles, weather_s);
  }
  const double total_steps = static_cast<double>(prep_steps + weather_steps);
  const double wall = j.value("wall_time_s", 0.0);
  if (wall > 0) {
    std::printf("  overall: %.3g disc-steps per second (%.0f steps x %.0f discs / %.1f s, the run's wall time over its %d "
                "invocation(s); a cliff.json without \"invocations\" predates that count and holds its last invocation's "
                "time only)\n",
                total_steps * particles / wall, total_steps, particles, wall, j.value("invocations", 1));
  }

  // 2. Thread scaling on the prepared, bonded cliff (--steps 0 skips it: the run's own figures
  //    alone, e.g. while another job holds the cores).
  if (steps == 0) return 0;
  fs::path run_file = j.value("run_file", std::string());
  if (!fs::exists(run_file)) run_file = dir / run_file.filename();
  Scene prepared;
  const State start = load_checkpoint(run_file, prepared);
  Scene sc = weathering_scene(prepared);
  auto time_steps = [&](int threads) {
    sc.threads = threads;
    State s = start;
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = run(sc, s, after_steps(s, steps));
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (s.step != start.step + steps) std::fprintf(stderr, "  (stopped early: %s)\n", r.message.c_str());
    return secs;
  };
  double best1 = 1e300, best2 = 1e300;
  for (int r = 0; r < repeats; ++r) {
    best1 = std::min(best1, time_steps(1));
    best2 = std::min(best2, time_steps(2));
  }
  const double n = static_cast<double>(start.particles.size());
  std::printf("  scaling (%llu steps of the bonded cliff at rest, %.0f discs, best of %d): 1 thread %.2f ns/disc-step, "
              "2 threads %.2f ns/disc-step, speed-up %.2f\n",
              static_cast<unsigned long long>(steps), n, repeats, 1e9 * best1 / (n * steps), 1e9 * best2 / (n * steps),
              best1 / best2);
  return 0;
}
