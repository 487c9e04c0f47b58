#pragma once
// A `demla dem run`: a scene file run to its end into a folder, through the staged-run driver
// (driver.hpp), its run file written. Everything that can be refused (the scene file, a
// restart's source, the output file in the way, a missing stop condition) is checked before
// any file is created; the library prints nothing: the caller's hooks see the start (the
// banner line, warnings, notes) and the run's progress. The command line and the Python module
// both run scenes through this.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "demla/experiments/driver.hpp"

namespace demla::dem {

// Input a run cannot use, one line naming it (the scene file's line and key, the option as
// `demla dem run` names it); the command line's exit 2. Nothing was written.
struct SceneRunRefused : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

struct SceneRunRequest {
  std::filesystem::path scene;            // the scene file (TOML)
  std::filesystem::path out;              // the folder; empty: out/<scene file stem>
  std::optional<std::uint64_t> steps;     // run this many steps (a scene without stages), overriding [stop]
  std::optional<int> threads;             // overrides the scene's threads (same results for any)
  std::filesystem::path restart;          // continue from this run or checkpoint file's last checkpoint
  bool force = false;                     // overwrite an earlier run's DIR/<name>.h5 (never a restart's source)
};

// What the run is about to do, before its first step.
struct SceneRunStart {
  const Scene& scene;
  const State& state;
  std::filesystem::path run_file;         // the file it writes
  std::string setup_line;                 // describe_setup's line (discs, contacts, bonds, dt, ...)
  std::vector<std::string> warnings;      // describe_setup's warnings
  std::vector<std::string> notes;         // the scene reader's notes (renamed keys)
  bool scene_differs_from_restart = false;  // a restart whose stored scene is not this file's
};

struct SceneRun {
  DriverResult run;                       // outcome, run status, stages
  std::filesystem::path run_file, xdmf_file;
  std::uint64_t snapshots = 0, checkpoints = 0;
  std::optional<std::uint64_t> last_checkpoint_step;
  std::uint64_t step = 0;                 // the final state's step and time
  double time_s = 0.0;
};

// Throws SceneRunRefused (above) before anything is written; std::runtime_error from the run
// file (its .tmp is removed). hooks as drive_run's (Ctrl-C: hooks.interrupted).
SceneRun run_scene_file(const SceneRunRequest& request, const DriverHooks& hooks = {},
                        const std::function<void(const SceneRunStart&)>& on_start = {});

}  // namespace demla::dem
