#pragma once
// One function per subcommand of the `demla` command line; each lives in app/cmd_<name>.cpp
// and registers its options and callback on the root app. Shared conventions (exit codes,
// error types, validators, --quiet) are in cli_util.hpp.
#include <CLI/CLI.hpp>

#include "cli_util.hpp"

namespace demla::app {

void add_dem_command(CLI::App& app);  // cmd_dem.cpp: demla dem run SCENE.toml ...
void add_dem_info_commands(CLI::App& dem);  // cmd_dem_info.cpp: demla dem info / export RUN.h5
void add_bound_command(CLI::App& app);  // cmd_bound.cpp: demla bound --phi-deg PHI ...
void add_biaxial_command(CLI::App& app);  // cmd_biaxial.cpp: demla biaxial [--tan-phi-mu X] ...
void add_calibrate_command(CLI::App& app);  // cmd_calibrate.cpp: demla calibrate [--quick] ...
void add_cliff_command(CLI::App& app);  // cmd_cliff.cpp: demla cliff SCENE.toml [--lambda L] ...

}  // namespace demla::app
