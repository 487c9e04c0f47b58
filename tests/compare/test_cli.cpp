// The conventions of the `demla` command line (compare/app/main.cpp, cli_util.cpp), run as
// the built binary: help, suggestions for mistyped words, the "demla: error:" prefix, the
// documented exit codes, --quiet.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "demla_test/cli.hpp"

namespace {

using demla::test::count_lines;
using demla::test::run_demla;
using demla::test::words;

TEST(Cli, MistypedCommandGetsTheNearestName) {
  const auto r = run_demla({"bond", "--phi-deg", "34"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "demla: error: unknown command 'bond' for 'demla'; did you mean 'bound'?\n");
  const auto sub = run_demla({"dem", "rnu", "x.toml"});
  EXPECT_EQ(sub.code, 2);
  EXPECT_NE(sub.err.find("did you mean 'run'?"), std::string::npos) << sub.err;
  const auto far = run_demla({"zzzzzz"});
  EXPECT_EQ(far.code, 2);
  EXPECT_NE(far.err.find("commands: "), std::string::npos) << far.err;
  EXPECT_NE(far.err.find("bound"), std::string::npos) << far.err;
}

TEST(Cli, AFlagBeforeTheCommandIsNotTakenForAValue) {
  // --quiet takes no value: the word after it is the command, so a bad option is named for it.
  const auto r = run_demla(words("--quiet bound --phi-dge 34"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("for 'demla bound'; did you mean '--phi-deg'?"), std::string::npos) << r.err;
}

TEST(Cli, MistypedOptionGetsTheNearestName) {
  const auto r = run_demla(words("bound --phi-dge 34"));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "demla: error: unknown option '--phi-dge' for 'demla bound'; did you mean '--phi-deg'?\n");
}

TEST(Cli, EveryErrorIsOneLineWithThePrefixAndExitCode2ForBadInput) {
  for (const char* line : {"", "bound", "bound --phi-deg 95", "bound --phi-deg 34 --failures 0", "dem",
                           "dem run /no/such/scene.toml", "help nosuchcommand"}) {
    const auto r = run_demla(words(line));
    EXPECT_EQ(r.code, 2) << line << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << line << ": " << r.err;
    EXPECT_EQ(r.err.rfind("demla: error: ", 0), 0u) << line << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << line;
  }
}

TEST(Cli, HelpCommandAndExitCodesInHelp) {
  const auto top = run_demla({"--help"});
  EXPECT_EQ(top.code, 0);
  EXPECT_NE(top.out.find("Exit codes:"), std::string::npos) << top.out;
  EXPECT_NE(top.out.find("2    bad input"), std::string::npos) << top.out;
  const auto help = run_demla({"help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("bound"), std::string::npos);
  const auto bound = run_demla({"help", "bound"});
  EXPECT_EQ(bound.code, 0);
  EXPECT_NE(bound.out.find("--phi-deg"), std::string::npos) << bound.out;
  const auto dem_run = run_demla({"help", "dem", "run"});
  EXPECT_EQ(dem_run.code, 0);
  EXPECT_NE(dem_run.out.find("--restart"), std::string::npos) << dem_run.out;
  EXPECT_NE(dem_run.out.find("Usage: demla dem run [OPTIONS] SCENE"), std::string::npos) << dem_run.out;
  EXPECT_NE(bound.out.find("Usage: demla bound [OPTIONS]"), std::string::npos) << bound.out;
}

// The usage line names the command once, whether the help comes from --help (CLI11 passes the
// whole path) or from `demla help` (the bare name): "demla biaxial", never "demla demla biaxial".
TEST(Cli, UsageLineNamesTheCommandOnceFromHelpFlagAndHelpCommand) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"biaxial --help", "Usage: demla biaxial [OPTIONS] [SCENE]"},
      {"help biaxial", "Usage: demla biaxial [OPTIONS] [SCENE]"},
      {"bound --help", "Usage: demla bound [OPTIONS]"},
      {"dem run --help", "Usage: demla dem run [OPTIONS] SCENE"},
      {"help dem run", "Usage: demla dem run [OPTIONS] SCENE"},
      {"calibrate --help", "Usage: demla calibrate [OPTIONS]"},
  };
  for (const auto& [line, usage] : cases) {
    const auto r = run_demla(words(line));
    EXPECT_EQ(r.code, 0) << line << ": " << r.err;
    EXPECT_NE(r.out.find(usage), std::string::npos) << line << ":\n" << r.out;
    EXPECT_EQ(r.out.find("demla demla"), std::string::npos) << line << ":\n" << r.out;
  }
}

TEST(Cli, QuietKeepsResultsAndDropsNotes) {
  const auto loud = run_demla(words("bound --phi-deg 34 --height-m 40"));
  ASSERT_EQ(loud.code, 0) << loud.err;
  EXPECT_NE(loud.err.find("needs both --height-m and --unit-weight-kN-m3"), std::string::npos) << loud.err;
  for (const char* line : {"--quiet bound --phi-deg 34 --height-m 40", "bound --phi-deg 34 --height-m 40 -q"}) {
    const auto quiet = run_demla(words(line));
    ASSERT_EQ(quiet.code, 0) << quiet.err;
    EXPECT_TRUE(quiet.err.empty()) << line << ": " << quiet.err;
    // The same results table (the timing line differs run to run).
    const auto table = [](const std::string& out) { return out.substr(0, out.find("  stop:")); };
    EXPECT_EQ(table(quiet.out), table(loud.out));
    EXPECT_NE(quiet.out.find("0.137659"), std::string::npos);
  }
}

TEST(Cli, RangesAreWrittenOneWayAndBadScenesAreBadInput) {
  const auto steps = run_demla(words("dem run " DEMLA_SOURCE_DIR "/data/scenes/settling_bed.toml --steps 0"));
  EXPECT_EQ(steps.code, 2);
  EXPECT_NE(steps.err.find("--steps: value '0' is not an integer in [1, "), std::string::npos) << steps.err;
  const auto threads = run_demla(words("dem run " DEMLA_SOURCE_DIR "/data/scenes/settling_bed.toml --threads 0"));
  EXPECT_EQ(threads.code, 2);
  EXPECT_NE(threads.err.find("in [1, 1024]"), std::string::npos) << threads.err;
  EXPECT_EQ(threads.err.find(" - "), std::string::npos) << threads.err;  // not CLI11's "[1 - 1024]"
  const auto scene = run_demla(words("dem run " DEMLA_SOURCE_DIR "/data/reference/chen_vertical_cliff.csv"));
  EXPECT_EQ(scene.code, 2) << scene.err;
  EXPECT_EQ(scene.err.rfind("demla: error: ", 0), 0u) << scene.err;
}

}  // namespace
