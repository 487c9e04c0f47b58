// demla: one command line for the limit-analysis calculator, the DEM runs and the
// DEM-vs-LA comparison.
//
// Conventions (cli_util.hpp): every error is one line on stderr starting "demla: error:";
// a mistyped command or option gets the nearest existing name; exit codes 0 done, 1 run
// failed, 2 bad input, 130 interrupted (printed by --help); --quiet keeps only results and
// errors; `demla help [COMMAND...]` prints the help of demla or of that command; a command
// that needs a subcommand and got none (bare `demla`) prints its command list and exits 2.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

using namespace demla::app;

// Help text in a person's words. The usage line names the whole command ("demla dem run",
// not "run"): CLI11 passes the bare name from the help command ("demla help dem run") but the
// whole path from --help, so only a bare name gets its parents in front. An option's value is
// what its validators say ("N >= 1", "NUMBER in (0, 90]", "FILE", "strong|none"), else its
// type name ("DIR", "KEY=VALUE"), with "(default X)" and "(required)"; a flag shows no value.
// The command list gives each command a line of at most 80 columns: its description, or the
// part before the first ": " when the whole would not fit.
class DemlaFormatter : public CLI::Formatter {
 public:
  std::string make_usage(const CLI::App* app, std::string name) const override {
    if (name == app->get_name()) {
      for (const CLI::App* p = app->get_parent(); p; p = p->get_parent()) name = p->get_name() + " " + name;
    }
    return CLI::Formatter::make_usage(app, name);
  }

  std::string make_option_name(const CLI::Option* opt, bool is_positional) const override {
    if (is_positional || opt->get_expected_max() != 0) return CLI::Formatter::make_option_name(opt, is_positional);
    std::string names;  // a flag's names without CLI11's "{false}" of a --no-X flag
    for (const std::string& n : opt->get_snames()) names += (names.empty() ? "-" : ",-") + n;
    for (const std::string& n : opt->get_lnames()) names += (names.empty() ? "--" : ",--") + n;
    return names;
  }

  std::string make_option_opts(const CLI::Option* opt) const override {
    if (opt->get_expected_max() == 0) return {};  // a flag takes no value
    std::string out;
    const std::string value = value_text(opt);
    if (!value.empty()) out += " " + value;
    if (!opt->get_default_str().empty()) out += " (default " + opt->get_default_str() + ")";
    if (opt->get_expected_max() == CLI::detail::expected_max_vector_size) out += " ...";
    if (opt->get_required()) out += " (required)";
    return out;
  }

  std::string make_subcommand(const CLI::App* sub) const override {
    std::size_t name_width = 0;
    for (const CLI::App* s : sub->get_parent()->get_subcommands([](const CLI::App*) { return true; }))
      name_width = std::max(name_width, s->get_name().size());
    const std::size_t width = name_width + 4;  // two spaces before the name, two after the longest
    std::string summary = sub->get_description();
    if (width + summary.size() > 80 && summary.find(": ") != std::string::npos) summary.resize(summary.find(": "));
    std::stringstream out;
    CLI::detail::format_help(out, sub->get_name(), summary, width);
    return out.str();
  }

 private:
  // CLI11's type name is "TYPE:VALIDATOR:..." ("UINT:INT in [1, 10]", "TEXT:FILE"); the
  // validators say it better when they say anything ("{a,b}" reads "a|b").
  static std::string value_text(const CLI::Option* opt) {
    const std::string full = opt->get_type_name();
    const std::string base = full.substr(0, full.find(':'));
    std::string said;
    for (std::size_t at = full.find(':'); at != std::string::npos;) {
      const std::size_t next = full.find(':', at + 1);
      std::string part = full.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1);
      if (part.size() >= 2 && part.front() == '{' && part.back() == '}') {
        part = part.substr(1, part.size() - 2);
        std::replace(part.begin(), part.end(), ',', '|');
      }
      if (!part.empty()) said += (said.empty() ? "" : " ") + part;
      at = next;
    }
    if (!said.empty()) return said;
    if (base == "FLOAT") return "NUMBER";
    if (base == "INT" || base == "UINT") return "N";
    if (base == "TEXT" && opt->get_positional()) return {};  // the positional's name says what it is
    return base;
  }
};

int print_error(const std::string& message, int code) {
  std::fprintf(stderr, "demla: error: %s\n", message.c_str());
  return code;
}

// `demla help [COMMAND...]`: the help text of the named (sub)command.
void add_help_command(CLI::App& app, std::vector<std::string>& words) {
  CLI::App* help = app.add_subcommand("help", "Show the help of demla or of a command: demla help [COMMAND...]");
  help->add_option("COMMAND", words, "command (and subcommand) to describe, e.g. 'bound' or 'dem run'");
  help->callback([&app, &words]() {
    const CLI::App* cur = &app;
    std::string path = "demla";
    for (const std::string& w : words) {
      const CLI::App* next = nullptr;
      for (const CLI::App* s : cur->get_subcommands([](const CLI::App*) { return true; }))
        if (s->get_name() == w) next = s;
      if (!next) {
        std::vector<const char*> argv = {"demla"};
        for (const std::string& p : words) argv.push_back(p.c_str());
        const std::string msg = unknown_word_message(app, static_cast<int>(argv.size()), argv.data());
        throw InputError(msg.empty() ? "unknown command '" + w + "' for '" + path + "'" : msg);
      }
      cur = next;
      path += " " + w;
    }
    // Through the formatter: App::help() of the root would describe the help command itself.
    std::printf("%s", cur->get_formatter()->make_help(cur, cur->get_name(), CLI::AppFormatMode::Normal).c_str());
  });
}

// A command that needs a subcommand and got none (bare `demla`, `demla dem`): its help, with
// the command list, on stdout, and one error line naming the commands; empty when the parse
// error is another.
int missing_command(const CLI::App& app) {
  const CLI::App* cur = &app;
  while (!cur->get_subcommands().empty()) cur = cur->get_subcommands().front();
  const auto subs = cur->get_subcommands([](const CLI::App*) { return true; });
  if (subs.empty() || cur->get_require_subcommand_min() == 0) return -1;
  std::printf("%s", cur->get_formatter()->make_help(cur, cur->get_name(), CLI::AppFormatMode::Normal).c_str());
  std::fflush(stdout);
  std::string path, names;
  for (const CLI::App* a = cur; a; a = a->get_parent()) path = a->get_name() + (path.empty() ? "" : " " + path);
  for (const CLI::App* s : subs) names += (names.empty() ? "" : ", ") + s->get_name();
  return print_error("'" + path + "' needs a command: " + names, kExitBadInput);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"demla: bonded DEM validated against log-spiral limit analysis for cliffs", "demla"};
  app.set_version_flag("--version", DEMLA_VERSION);
  app.formatter(std::make_shared<DemlaFormatter>());  // before the subcommands: they copy it
  app.footer(exit_code_help());
  app.add_flag("-q,--quiet", global_options().quiet, "Only results and errors: no progress, notes or status lines");
  app.require_subcommand(1);
  app.fallthrough();  // root options (--quiet) also after the command: demla bound ... --quiet
  std::vector<std::string> help_words;
  add_help_command(app, help_words);
  add_dem_command(app);
  add_bound_command(app);
  add_biaxial_command(app);
  add_tension_command(app);
  add_calibrate_command(app);
  add_cliff_command(app);
  add_compare_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::RequiredError& e) {
    const std::string unknown = unknown_word_message(app, argc, argv);
    if (!unknown.empty()) return print_error(unknown, kExitBadInput);
    if (const int code = missing_command(app); code >= 0) return code;
    return print_error(e.what(), kExitBadInput);
  } catch (const CLI::ParseError& e) {
    // A word that names no command or option is answered with the nearest name; any other
    // parse error (a value out of range, a missing option) with CLI11's one line.
    const std::string unknown = unknown_word_message(app, argc, argv);
    return print_error(unknown.empty() ? std::string(e.what()) : unknown, kExitBadInput);
  } catch (const InputError& e) {
    return print_error(e.what(), kExitBadInput);
  } catch (const Interrupted& e) {
    return print_error(e.what(), kExitInterrupted);
  } catch (const std::exception& e) {
    return print_error(e.what(), kExitRunFailed);
  }
  return kExitOk;
}
