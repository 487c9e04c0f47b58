#pragma once
// One function per subcommand of the `demla` command line; each lives in app/cmd_<name>.cpp
// and registers its options and callback on the root app.
#include <CLI/CLI.hpp>

namespace demla::app {

// Error type for a run-time failure a subcommand reports as one line and exit code 1.
struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void add_dem_command(CLI::App& app);  // cmd_dem.cpp: demla dem run SCENE.toml ...
void add_bound_command(CLI::App& app);  // cmd_bound.cpp: demla bound --phi-deg PHI ...

}  // namespace demla::app
