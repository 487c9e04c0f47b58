// Where a cliff sequence's time goes, phase by phase:
//   demla_bench_cliff_phases CLIFF_FILE --out DIR [--set KEY=VALUE ...] [--failures N]
// Runs the cliff as `demla cliff CLIFF_FILE --out DIR --force` does (dem::run_cliff: the
// preparation, then the weathering to N failures, default the file's), without the limit
// analysis and the figures, and times it through the run's hooks: the preparation; each trial
// of a bracket (its state copy, the cohesion set, its steps), a lowering step until the first
// that fails, a bisection after; the onset's read-outs and snapshot; the follow to rest (with
// the erosion and the rest's snapshot and checkpoint); the record. Prints wall seconds, DEM
// steps and ns per disc-step per phase, then each failure's c/(gamma H), bracket and L/H, so
// that a change of speed is read next to the results it gave. The steps do not depend on the
// machine (the run is deterministic): on a shared machine, read the seconds as proportions.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "demla/experiments/cliff.hpp"
#include "demla/experiments/cliff_run.hpp"

namespace fs = std::filesystem;
using namespace demla::dem;
using Clock = std::chrono::steady_clock;

namespace {

struct Phase {
  const char* name;
  double seconds = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t disc_steps = 0;  // steps x discs present (erosion lowers the count)
  std::uint32_t count = 0;
};

double since(Clock::time_point& mark) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - mark).count();
  mark = now;
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s CLIFF_FILE --out DIR [--set KEY=VALUE ...] [--failures N]\n", argv[0]);
    return 2;
  }
  const std::string file = argv[1];
  fs::path dir;
  std::vector<std::string> overrides;
  std::optional<std::uint32_t> failures;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--out")) dir = argv[i + 1];
    else if (!std::strcmp(argv[i], "--set")) overrides.push_back(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--failures")) failures = static_cast<std::uint32_t>(std::strtoul(argv[i + 1], nullptr, 10));
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (dir.empty()) {
    std::fprintf(stderr, "--out DIR is required\n");
    return 2;
  }
  const CliffSpec spec = load_cliff_spec(file, overrides);
  CliffRunOptions o;
  o.dir = dir;
  o.cliff_file = file;
  o.force = true;
  o.failures = failures.value_or(spec.weathering.failures);
  o.lowering_checkpoint_s = 600.0;

  Phase prep{"preparation (make_state, 25 stages)"}, lowering{"weathering: lowering steps (trials)"},
      bisection{"weathering: bisections (trials)"}, onset{"weathering: onset read-outs + snapshot/checkpoint"},
      follow{"weathering: follow to rest (+ erosion, rest snapshot/checkpoint)"}, record{"record (cliff.json)"};
  const Clock::time_point t0 = Clock::now();
  Clock::time_point mark = t0;
  std::uint64_t stand_step = 0, onset_step = 0, prep_steps = 0;
  std::uint32_t discs = 0;
  int bracket_of = 0;       // the failure whose bracket is running
  bool bisecting = false;   // a trial of this bracket has failed
  CliffRunHooks h;
  h.preparation.on_stage_end = [&](const State& s, const StageResult&) {
    stand_step = s.step;  // the last one's end: the prepared state the first bracket starts from
    prep_steps = s.step;
    discs = s.particles.size();
  };
  h.on_weathering = [&](const CliffWeatheringStart&) {
    prep.seconds += since(mark);
    prep.count = 1;
  };
  h.on_trial = [&](int index, double, bool stood, const State& s) {
    if (index != bracket_of) {
      bracket_of = index;
      bisecting = false;
    }
    Phase& p = bisecting ? bisection : lowering;
    p.seconds += since(mark);
    p.steps += s.step - stand_step;
    p.disc_steps += (s.step - stand_step) * s.particles.size();
    p.count += 1;
    if (stood) stand_step = s.step;
    if (!stood) bisecting = true;
  };
  h.on_event = [&](const char* what, const SuccessiveFailure&, const State& s) {
    if (!std::strcmp(what, "onset")) {
      onset.seconds += since(mark);
      onset.count += 1;
      onset_step = s.step;
      discs = s.particles.size();
    } else {
      follow.seconds += since(mark);
      follow.steps += s.step - onset_step;
      follow.disc_steps += (s.step - onset_step) * discs;  // the discs at the onset (erosion removes some)
      follow.count += 1;
      stand_step = s.step;  // the next bracket starts from the rest state
    }
  };
  h.on_weathered = [&](const SuccessiveResult&) { mark = Clock::now(); };
  CliffRecord rec;
  h.complete = [&](CliffRecord& r, const SuccessiveResult*) { rec = r; };
  const CliffRun run = run_cliff(spec, o, h);
  record.seconds += since(mark);
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  if (run.outcome != RunOutcome::finished) std::printf("run: %s\n", run.message.c_str());
  prep.steps = prep_steps;
  prep.disc_steps = prep_steps * rec.particles;  // the prepared count (the expansion keeps every disc)

  std::printf("cliff %s, lambda %g, %u discs, threads %d: %.1f s in all\n", spec.name.c_str(), spec.lambda, rec.particles,
              spec.threads, total);
  std::printf("  %-64s %9s %7s %10s %5s %10s\n", "phase", "wall s", "share", "DEM steps", "runs", "ns/disc-step");
  for (const Phase* p : {&prep, &lowering, &bisection, &onset, &follow, &record}) {
    const double ns = p->disc_steps > 0 ? 1e9 * p->seconds / static_cast<double>(p->disc_steps) : 0.0;
    std::printf("  %-64s %9.2f %6.1f%% %10llu %5u %10.2f\n", p->name, p->seconds, 100.0 * p->seconds / total,
                static_cast<unsigned long long>(p->steps), p->count, ns);
  }
  std::printf("  failures (c/(gamma H) at onset [bracket], L/H at rest, moving / removed discs):\n");
  for (const CliffFailureEntry& f : rec.failures) {
    std::printf("    %d: c/(gamma H) %.4f [%.4f, %.4f]  L/H %.3f  %u / %u\n", f.index, f.c_over_gammaH, f.c_fail_over_gammaH,
                f.c_over_gammaH, f.L_over_H, f.moving_particles, f.removed_particles);
  }
  return run.outcome == RunOutcome::finished ? 0 : 1;
}
