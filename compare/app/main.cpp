// demla: one command line for the limit-analysis calculator, the DEM runs and the
// DEM-vs-LA comparison.
//
// Conventions (cli_util.hpp): every error is one line on stderr starting "demla: error:";
// a mistyped command or option gets the nearest existing name; exit codes 0 done, 1 run
// failed, 2 bad input, 130 interrupted (printed by --help); --quiet keeps only results and
// errors; `demla help [COMMAND...]` prints the help of demla or of that command.
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"

namespace {

using namespace demla::app;

// Help text whose usage line names the whole command ("demla dem run", not "run"). CLI11
// passes the bare name from App::help() ("demla help dem run") but the whole path from
// --help ("demla dem run"): only a bare name gets its parents in front.
class DemlaFormatter : public CLI::Formatter {
 public:
  std::string make_usage(const CLI::App* app, std::string name) const override {
    if (name == app->get_name()) {
      for (const CLI::App* p = app->get_parent(); p; p = p->get_parent()) name = p->get_name() + " " + name;
    }
    return CLI::Formatter::make_usage(app, name);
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
    std::printf("%s", cur->help().c_str());
  });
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
  add_calibrate_command(app);
  add_cliff_command(app);
  add_compare_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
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
