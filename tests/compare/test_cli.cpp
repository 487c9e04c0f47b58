// The conventions of the `demla` command line (compare/app/main.cpp, cli_util.cpp), run as
// the built binary: help, suggestions for mistyped words, the "demla: error:" prefix, the
// documented exit codes, --quiet.
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "demla_test/cli.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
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
  for (const char* line : {"bound", "bound --phi-deg 95", "bound --phi-deg 34 --failures 0",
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
  EXPECT_NE(steps.err.find("--steps: value '0' is not an integer >= 1"), std::string::npos) << steps.err;
  const auto threads = run_demla(words("dem run " DEMLA_SOURCE_DIR "/data/scenes/settling_bed.toml --threads 0"));
  EXPECT_EQ(threads.code, 2);
  EXPECT_NE(threads.err.find("in [1, 1024]"), std::string::npos) << threads.err;
  EXPECT_EQ(threads.err.find(" - "), std::string::npos) << threads.err;  // not CLI11's "[1 - 1024]"
  const auto scene = run_demla(words("dem run " DEMLA_SOURCE_DIR "/data/reference/chen_vertical_cliff.csv"));
  EXPECT_EQ(scene.code, 2) << scene.err;
  EXPECT_EQ(scene.err.rfind("demla: error: ", 0), 0u) << scene.err;
}

// The lines of a help text's command list ("Subcommands:" up to the next blank line).
std::vector<std::string> command_lines(const std::string& help) {
  std::vector<std::string> lines;
  std::istringstream in(help);
  bool in_list = false;
  for (std::string l; std::getline(in, l);) {
    if (l == "Subcommands:") in_list = true;
    else if (in_list && l.empty()) break;
    else if (in_list) lines.push_back(l);
  }
  return lines;
}

// `demla help` (no argument) and bare `demla` list the commands, one line each that fits an
// 80-column terminal; `demla help` is not the help of `help`. Bare `demla` (no command) is
// still bad input: exit 2 and one error line naming the commands. Likewise `demla dem`.
TEST(Cli, HelpAndBareDemlaListTheCommandsOneLineEach) {
  const std::vector<std::string> commands = {"help", "dem", "bound", "biaxial", "tension", "calibrate", "cliff", "compare"};
  const auto help = run_demla({"help"});
  const auto bare = run_demla({});
  EXPECT_EQ(help.code, 0) << help.err;
  EXPECT_EQ(help.out.find("Usage: demla help"), std::string::npos) << help.out;
  EXPECT_EQ(bare.code, 2);
  EXPECT_EQ(count_lines(bare.err), 1) << bare.err;
  EXPECT_EQ(bare.err.rfind("demla: error: ", 0), 0u) << bare.err;
  EXPECT_NE(bare.err.find("bound"), std::string::npos) << bare.err;
  for (const auto* r : {&help, &bare}) {
    const std::vector<std::string> lines = command_lines(r->out);
    EXPECT_EQ(lines.size(), commands.size()) << r->out;
    for (const std::string& c : commands) {
      int found = 0;
      for (const std::string& l : lines) {
        if (l.rfind("  " + c + " ", 0) != 0) continue;
        ++found;
        EXPECT_LE(l.size(), 80u) << l;
      }
      EXPECT_EQ(found, 1) << c << " in:\n" << r->out;
    }
  }
  const auto dem = run_demla({"dem"});
  EXPECT_EQ(dem.code, 2);
  EXPECT_EQ(count_lines(dem.err), 1) << dem.err;
  EXPECT_NE(dem.err.find("run, info, export"), std::string::npos) << dem.err;
  EXPECT_EQ(command_lines(dem.out).size(), 3u) << dem.out;
}

// Every command's --help says what a value is in a person's words ("N >= 1", "NUMBER > 0",
// "FILE", "DIR", "a|b"), never CLI11's internals (TEXT, UINT:INT, FLOAT:NUMBER, ranges up to
// 2^62, "[1 - 1000]", ":{true,false}", "--no-figures{false}"). The commands are found by
// walking the command lists, so a new command is checked too.
TEST(Cli, EveryHelpSaysWhatAValueIsWithoutInternals) {
  const std::regex internal(R"(\b(TEXT|UINT|INT|FLOAT|BOOLEAN)\b|:\{|\{(true|false)|\d{10,}|\binf\b|\[\d+ - \d+\]|=[^V ])");
  std::vector<std::string> todo = {""};
  int checked = 0;
  while (!todo.empty()) {
    const std::string path = todo.back();
    todo.pop_back();
    const auto r = run_demla(words(path + " --help"));
    ASSERT_EQ(r.code, 0) << path << ": " << r.err;
    ++checked;
    for (const std::string& l : command_lines(r.out)) {
      std::istringstream w(l);
      std::string name;
      w >> name;
      todo.push_back(path.empty() ? name : path + " " + name);
    }
    // The left column of each option line: up to the first run of two spaces after the name.
    std::istringstream in(r.out);
    for (std::string l; std::getline(in, l);) {
      if (l.size() < 3 || l[0] != ' ' || l[1] != ' ' || l[2] == ' ') continue;
      const std::string left = l.substr(2, l.find("  ", 2) - 2);
      std::smatch m;
      EXPECT_FALSE(std::regex_search(left, m, internal)) << "demla " << path << " --help: '" << m.str() << "' in: " << l;
    }
  }
  EXPECT_GE(checked, 11);  // demla, help, dem (run, info, export), bound, biaxial, calibrate, cliff, compare
  const std::vector<std::pair<std::string, std::string>> said = {
      {"dem run", "--steps N >= 1"},
      {"dem run", "--threads N in [1, 1024]"},
      {"dem run", "SCENE FILE (required)"},
      {"dem run", "--out DIR"},
      {"bound", "--height-m NUMBER > 0"},
      {"bound", "--cohesion-kPa NUMBER >= 0"},
      {"bound", "--kh NUMBER in [0, 1) (default 0)"},
      {"bound", "--solve cohesion|factor|height"},
      {"bound", "--chart"},
      {"biaxial", "--seed N >= 0 (default 1)"},
      {"cliff", "--stop-after-trials N in [1, 1000000]"},
      {"cliff", "--no-figures"},
      {"cliff", "--erosion strong|none"},
      {"calibrate", "--out DIR (default out/calibrate)"},
      {"compare", "--run DIR"},
      {"compare", "--set KEY=VALUE ..."},
  };
  for (const auto& [path, text] : said) {
    // The whole left column: the text, then the gap before the description or the line's end.
    const auto r = run_demla(words(path + " --help"));
    const std::size_t at = r.out.find("\n  " + text);
    const std::size_t end = at + 3 + text.size();
    EXPECT_TRUE(at != std::string::npos && end < r.out.size() && (r.out[end] == ' ' || r.out[end] == '\n'))
        << "demla " << path << " --help lacks '" << text << "':\n" << r.out;
  }
}

// --set takes KEY=VALUE as one word: "--set KEY VALUE" says so (not CLI11's "argument was not
// expected"), for demla cliff and demla compare, before anything runs.
TEST(Cli, SetWithASpaceSaysToWriteKeyEqualsValue) {
  const std::string scene = DEMLA_SOURCE_DIR "/data/scenes/cliff-uniform-small.toml";
  const fs::path out = demla::test::scratch_dir("cli", "set-space-" + std::to_string(::getpid())) / "out";
  for (const char* cmd : {"cliff", "compare"}) {
    const auto r = run_demla({cmd, scene, "--set", "weathering.tolerance_rel", "0.005", "--out", out.string()});
    EXPECT_EQ(r.code, 2) << cmd << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--set weathering.tolerance_rel=VALUE"), std::string::npos) << cmd << ": " << r.err;
    EXPECT_EQ(r.err.find("not expected"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << cmd << ": something ran";
  }
}

// An unknown --set key gets its nearest names, not the list of every key of a cliff file.
TEST(Cli, UnknownSetKeyGetsItsNearestNames) {
  const std::string scene = DEMLA_SOURCE_DIR "/data/scenes/cliff-uniform-small.toml";
  const fs::path out = demla::test::scratch_dir("cli", "set-unknown-" + std::to_string(::getpid())) / "out";
  const auto r = run_demla({"cliff", scene, "--set", "weathering.tolerence_rel=0.005", "--out", out.string()});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "something ran";
  EXPECT_NE(r.err.find("did you mean 'weathering.tolerance_rel'?"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("cliff.height_m"), std::string::npos) << r.err;
}

}  // namespace
