// Shared command-line conventions (see cli_util.hpp).
#include "cli_util.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <vector>

#include "demla/compare/process.hpp"

namespace demla::app {

const char* exit_code_help() {
  return "Exit codes:\n"
         "  0    done (and every gate held)\n"
         "  1    a run failed: numerical trouble, nothing computed, a tool it needs failed, or a gate failed\n"
         "  2    bad input: an option, a scene or gate file, or an output folder that cannot be used\n"
         "  130  interrupted (Ctrl-C); what was done so far is kept\n";
}

GlobalOptions& global_options() {
  static GlobalOptions g;
  return g;
}

std::string fmt_g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

CLI::Validator finite_in(double lo, bool lo_open, double hi, bool hi_open) {
  const std::string range = std::string(lo_open ? "(" : "[") + fmt_g(lo) + ", " +
                            (std::isinf(hi) ? std::string("inf") : fmt_g(hi)) + (hi_open ? ")" : "]");
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const std::string msg = "value '" + s + "' is not a finite number in " + range;
        std::size_t used = 0;
        double v = 0.0;
        try {
          v = std::stod(s, &used);
        } catch (const std::exception&) {
          return msg;
        }
        if (used != s.size() || !std::isfinite(v)) return msg;
        if (lo_open ? !(v > lo) : !(v >= lo)) return msg;
        if (hi_open ? !(v < hi) : !(v <= hi)) return msg;
        return {};
      },
      "NUMBER in " + range);
}

CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const std::string msg = "value '" + s + "' is not an integer in " + range;
        std::size_t used = 0;
        long long v = 0;
        try {
          v = std::stoll(s, &used);
        } catch (const std::exception&) {
          return msg;
        }
        if (used != s.size() || v < lo || v > hi) return msg;
        return {};
      },
      "INT in " + range);
}

void prepare_out_dir(const std::filesystem::path& dir, std::span<const char* const> files, const std::string& option) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw CLI::ValidationError(option, "cannot create folder " + dir.string() + ": " +
                                           (ec ? ec.message() : std::string("not a folder")));
  const std::filesystem::path probe = dir / ".demla_write_probe";
  {
    std::ofstream p(probe);
    if (!(p << "probe\n")) throw CLI::ValidationError(option, "cannot write in folder " + dir.string());
  }
  std::filesystem::remove(probe, ec);
  for (const char* name : files) {
    std::filesystem::remove(dir / name, ec);
    if (ec) throw CLI::ValidationError(option, "cannot replace " + (dir / name).string() + ": " + ec.message());
  }
}

bool render_gnuplot(const std::filesystem::path& dir, const std::string& script, const std::string& log) {
  if (!compare::find_program("gnuplot")) return false;
  compare::ProcessOptions po;
  po.working_dir = dir;
  po.output_log = dir / log;
  const compare::ProcessResult pr = compare::run_program({"gnuplot", script}, po);
  if (!pr.ok())
    throw CommandError("gnuplot failed" + (pr.error.empty() ? std::string() : " (" + pr.error + ")") + "; see " +
                       (dir / log).string());
  return true;
}

namespace {

// Edit distance (insertions, deletions, substitutions, adjacent swaps), for suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

// The nearest candidate within a third of the word's length (at least 2 edits), or a
// candidate the word is a prefix of; empty when none is near.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const std::string& c : candidates) {
    const std::size_t dist = c.rfind(word, 0) == 0 && word.size() >= 3 ? 1 : edit_distance(word, c);
    if (dist < best_d) {
      best_d = dist;
      best = c;
    }
  }
  return best;
}

std::string command_path(const CLI::App* app) {
  std::string path;
  for (const CLI::App* a = app; a; a = a->get_parent()) path = a->get_name() + (path.empty() ? "" : " " + path);
  return path;
}

}  // namespace

std::string unknown_word_message(const CLI::App& root, int argc, const char* const* argv) {
  const CLI::App* cur = &root;
  bool skip_value = false;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (skip_value) {
      skip_value = false;
      continue;
    }
    if (word == "--") break;
    if (word.size() > 1 && word[0] == '-' && !(word.size() > 1 && (std::isdigit(static_cast<unsigned char>(word[1])) || word[1] == '.'))) {
      const std::string name = word.substr(0, word.find('='));
      const CLI::Option* opt = cur->get_option_no_throw(name);
      if (!opt && cur->get_parent()) opt = root.get_option_no_throw(name);  // a root option after the command
      if (opt) {
        skip_value = opt->get_items_expected_min() > 0 && word.find('=') == std::string::npos;  // flags take none
        continue;
      }
      std::vector<std::string> names;
      for (const CLI::Option* o : cur->get_options())
        for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
      for (const CLI::Option* o : root.get_options())
        for (const std::string& l : o->get_lnames()) names.push_back("--" + l);
      const std::string near = nearest(name, names);
      return "unknown option '" + name + "' for '" + command_path(cur) + "'" +
             (near.empty() ? "; see 'demla help" + (cur == &root ? std::string() : " " + command_path(cur).substr(6)) + "'"
                           : "; did you mean '" + near + "'?");
    }
    const auto subs = cur->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty()) continue;  // a positional argument or an option's value
    const CLI::App* next = nullptr;
    std::vector<std::string> names;
    for (const CLI::App* s : subs) {
      names.push_back(s->get_name());
      if (s->get_name() == word) next = s;
    }
    if (next) {
      cur = next;
      continue;
    }
    const std::string near = nearest(word, names);
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    return "unknown command '" + word + "' for '" + command_path(cur) + "'" +
           (near.empty() ? "; commands: " + list : "; did you mean '" + near + "'?");
  }
  return {};
}

namespace {
volatile std::sig_atomic_t g_sigint_raised = 0;
extern "C" void on_sigint_flag(int /*sig*/) { g_sigint_raised = 1; }
}  // namespace

SigintFlag::SigintFlag() {
  g_sigint_raised = 0;
  previous_ = std::signal(SIGINT, on_sigint_flag);
}
SigintFlag::~SigintFlag() { std::signal(SIGINT, previous_); }
bool SigintFlag::raised() { return g_sigint_raised != 0; }

}  // namespace demla::app
