// Shared command-line conventions (see cli_util.hpp).
#include "cli_util.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <variant>
#include <vector>

#include "demla/compare/process.hpp"
#include "demla/dem/scene_io.hpp"
#include "demla/dem/text_files.hpp"
#include "demla/text/number.hpp"
#include "demla/text/ranges.hpp"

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

std::string self_exe() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("demla") : p.string();
}

CLI::Validator finite_in(double lo, bool lo_open, double hi, bool hi_open) {
  const std::string range = text::finite_range(lo, lo_open, hi, hi_open);
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const std::string msg = "value '" + s + "' is not a finite number " + range;
        std::size_t used = 0;
        double v = 0.0;
        try {
          v = std::stod(s, &used);
        } catch (const std::exception&) {
          return msg;
        }
        if (used != s.size() || !text::in_finite_range(v, lo, lo_open, hi, hi_open)) return msg;
        return {};
      },
      "NUMBER " + range);
}

CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  const std::string range = text::integer_range(lo, hi);
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const std::string msg = "value '" + s + "' is not an integer " + range;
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
      "N " + range);
}

CLI::Validator key_equals_value() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const auto eq = s.find('=');
        if (eq != std::string::npos && eq > 0) return {};
        return "'" + s + "' is not KEY=VALUE: write the key, '=' and the value as one word, e.g. --set " +
               (eq == 0 || s.empty() ? std::string("weathering.tolerance_rel") : s) + "=VALUE";
      },
      "");
}

void prepare_out_dir(const std::filesystem::path& dir, std::span<const char* const> files, const std::string& option) {
  try {
    dem::prepare_output_dir(dir, files);
  } catch (const std::runtime_error& e) {
    throw CLI::ValidationError(option, e.what());
  }
}

void check_out_file(const std::filesystem::path& file, const std::string& option) {
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir)) throw CLI::ValidationError(option, "folder " + dir.string() + " does not exist");
  if (std::filesystem::is_directory(file)) throw CLI::ValidationError(option, file.string() + " is a folder");
  const std::filesystem::path probe = std::filesystem::path(file.string() + ".tmp");
  {
    std::ofstream p(probe);
    if (!(p << "probe\n")) throw CLI::ValidationError(option, "cannot write " + probe.string());
  }
  std::error_code ec;
  std::filesystem::remove(probe, ec);
}

std::vector<OptionFileEntry> read_option_file(const std::string& file, const std::vector<OptionFileKey>& keys) {
  std::vector<dem::TomlEntry> entries;
  try {
    entries = dem::read_toml_entries(file);
  } catch (const dem::SceneFileError& e) {
    throw InputError(e.what());
  }
  std::vector<OptionFileEntry> out;
  for (const dem::TomlEntry& e : entries) {
    const auto where = file + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": key '" + e.key + "': ";
    const OptionFileKey* row = nullptr;
    for (const OptionFileKey& k : keys)
      if (e.key == k.key) row = &k;
    if (!row) {
      std::vector<std::string> names;
      std::string known;
      for (const OptionFileKey& k : keys) {
        names.push_back(k.key);
        known += (known.empty() ? "" : ", ") + k.key;
      }
      const auto near = dem::nearest_names(e.key, names);
      throw InputError(where + "unknown key; " + (near.empty() ? "keys: " + known : dem::did_you_mean(near)));
    }
    std::string text;
    if (const auto* d = std::get_if<double>(&e.value)) {
      text = text::number(*d);
    } else if (const auto* i = std::get_if<std::int64_t>(&e.value)) {
      text = std::to_string(*i);
    } else if (const auto* b = std::get_if<bool>(&e.value)) {
      text = *b ? "true" : "false";
    } else {
      text = std::get<std::string>(e.value);
    }
    if (row->check) {
      std::string checked = text;
      const std::string err = (*row->check)(checked);
      if (!err.empty()) throw InputError(where + err);
    }
    out.push_back({e.key, text, where});
  }
  return out;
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

// The nearest candidate (dem::nearest_names' rule), or empty when none is near.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::vector<std::string> near = dem::nearest_names(word, candidates, 1);
  return near.empty() ? std::string() : near.front();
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

std::string existing_or_shipped_path(const std::string& path, const char* folder) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return path;
  const std::filesystem::path given(path);
  // A bare name, or a checkout-relative data/<folder>/NAME used outside the checkout.
  const bool bare = !given.has_parent_path() || given.parent_path() == std::filesystem::path("data") / folder;
  const std::filesystem::path data = dem::project_data_dir();
  if (!bare || data.empty()) return path;
  for (const std::string& name : {given.filename().string(), given.filename().string() + ".toml", given.filename().string() + ".txt"}) {
    const std::filesystem::path p = data / folder / name;
    if (std::filesystem::is_regular_file(p, ec)) return p.string();
  }
  return path;
}

CLI::Validator existing_or_shipped(const char* folder) {
  return CLI::Validator(
      [folder](std::string& value) -> std::string {
        const std::string found = existing_or_shipped_path(value, folder);
        std::error_code ec;
        if (!std::filesystem::is_regular_file(found, ec)) {
          return "no such file '" + value + "' (nor a file demla ships in " + folder + "/)";
        }
        value = found;
        return {};
      },
      "FILE");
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
