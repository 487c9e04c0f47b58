#pragma once
// Conventions every `demla` subcommand shares: exit codes, error types, option validators
// that print their range one way ("in [0, 90)", "> 0", "in [1, 1000]"), the global --quiet
// switch, and the "did you mean" suggestion for a mistyped command or option.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "demla/text/number.hpp"  // numbers as text, for every command

namespace demla::app {

// Exit codes of the `demla` command (documented in `demla --help` and README.md).
enum ExitCode : int {
  kExitOk = 0,           // done; every gate held
  kExitRunFailed = 1,    // a run failed (numerical trouble, nothing computed, a tool failed) or a gate failed
  kExitBadInput = 2,     // bad input: an option, a scene or gate file, an output folder that cannot be used
  kExitInterrupted = 130,  // stopped by Ctrl-C (SIGINT); what was done so far is kept
};

// The exit-code table as printed in --help.
const char* exit_code_help();

// A run-time failure a subcommand reports as one line and exit code 1.
struct CommandError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Input that cannot be used (a scene file, a restart file, an output folder): one line,
// exit code 2. Parse errors of options (CLI::ParseError) also exit 2.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Interrupted by the user: one line, exit code 130.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Options of the root command every subcommand may read.
struct GlobalOptions {
  bool quiet = false;  // --quiet: no progress, notes or status lines; results and errors only
};
GlobalOptions& global_options();

// The running `demla` binary (/proc/self/exe), or "demla" if it cannot be read: what jobs run.
std::string self_exe();

// A finite number in a range with open or closed ends ("nan", "abc" and values outside all
// get one line naming the range). The range reads "in [0, 90)", or "> 0" / ">= 0" for
// hi = +inf; the help shows "NUMBER" and the range.
CLI::Validator finite_in(double lo, bool lo_open, double hi, bool hi_open);

// An integer in [lo, hi]: "in [lo, hi]", or ">= lo" for an hi of 2^53 or more; the help
// shows "N" and the range.
CLI::Validator integer_in(std::int64_t lo, std::int64_t hi);

// A --set value: KEY=VALUE as one word ("--set KEY VALUE" is refused saying so).
CLI::Validator key_equals_value();

// An output folder, checked before anything is computed: it exists (or is made) and takes a
// file, and the files a run writes there (`files`) are removed first, so nothing of an
// earlier run stays beside the new results. Refusals are parse errors of `option` (exit 2).
void prepare_out_dir(const std::filesystem::path& dir, std::span<const char* const> files,
                     const std::string& option = "--out");

// An output file (`demla biaxial --result FILE`), checked before anything is computed: its
// folder exists and takes FILE.tmp (a file is written as FILE.tmp, then renamed), and FILE is
// not a folder. Refusals are parse errors of `option` (exit 2).
void check_out_file(const std::filesystem::path& file, const std::string& option);

// Runs `gnuplot SCRIPT` in `dir` without a shell (compare/process.hpp), its output in
// dir/LOG. Returns false when gnuplot is not installed; throws CommandError when it fails.
bool render_gnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& log);

// A file given on the command line, or a file demla ships: a path that exists is taken as
// it is; a bare name that does not ("cliff-uniform-small", or with .toml or .txt) is looked up in the
// project's data folder (dem::project_data_dir()/<folder>/), so the shipped scenes and gates
// work outside the checkout. Anything else is refused naming the path (a parse error, exit 2).
CLI::Validator existing_or_shipped(const char* folder);  // use with ->transform()
// The same lookup as a function: the path to use, or `path` itself when nothing matches.
std::string existing_or_shipped_path(const std::string& path, const char* folder);

// A TOML file of option values (`demla bound --scene FILE`): each `key = value` as the text its
// option takes (a number as text::number, an integer in decimal, a bool as true / false), in
// file order, with `where` = "FILE:LINE:COL: key 'K': " to name it in a refusal. A key not among
// `keys` (with the nearest one, or the list) and a value its key's validator refuses are
// refused naming where (InputError), as is a file that does not parse.
struct OptionFileKey {
  std::string key;
  std::optional<CLI::Validator> check;  // none: any text
};
struct OptionFileEntry {
  std::string key, text, where;
};
std::vector<OptionFileEntry> read_option_file(const std::string& file, const std::vector<OptionFileKey>& keys);

// Ctrl-C caught: while one of these lives, SIGINT sets a flag instead of ending demla, so the
// command can stop cleanly (a DEM run at its next state, its file written; calibrate and
// compare start no more jobs) and say what was kept and how to resume. (A terminal's Ctrl-C
// reaches the programs a command runs too, and they stop as they do: a DEM run at a
// checkpoint, a biaxial test at once, its result unwritten.)
class SigintFlag {
 public:
  SigintFlag();   // installs the handler, the flag down
  ~SigintFlag();  // restores the previous handler
  SigintFlag(const SigintFlag&) = delete;
  SigintFlag& operator=(const SigintFlag&) = delete;
  static bool raised();

 private:
  void (*previous_)(int);
};

// When the command line names a command or an option that does not exist, one line saying
// so with the nearest existing name ("unknown command 'bond' for 'demla'; did you mean
// 'bound'?"); empty when every word is known.
std::string unknown_word_message(const CLI::App& root, int argc, const char* const* argv);

}  // namespace demla::app
