// demla: one command line for the limit-analysis calculator, the DEM runs and the
// DEM-vs-LA comparison. Parse errors (unknown option, value out of range) print one line
// naming the option and exit 2 (CLI11's convention is non-zero); run-time errors print one
// line and exit 1.
#include <cstdio>
#include <exception>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"demla: bonded DEM validated against log-spiral limit analysis for cliffs"};
  app.set_version_flag("--version", DEMLA_VERSION);
  app.require_subcommand(1);
  demla::app::add_dem_command(app);
  demla::app::add_bound_command(app);
  // One line per parse error (CLI11's default adds a second "Run with --help" line).
  app.failure_message([](const CLI::App*, const CLI::Error& e) { return std::string(e.what()) + "\n"; });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "demla: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
