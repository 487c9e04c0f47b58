// `demla dem info RUN.h5 [--json]` and `demla dem export RUN.h5 --series FILE.csv`: what a run
// file holds, and its monitor time series for a spreadsheet or pandas (dem/run_file.hpp).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "demla/dem/run_file.hpp"

namespace demla::app {

namespace {

std::string steps_text(const std::vector<std::uint64_t>& steps) {
  if (steps.empty()) return "none";
  std::string s = std::to_string(steps.size()) + " (steps " + std::to_string(steps.front());
  if (steps.size() > 1) s += " ... " + std::to_string(steps.back());
  return s + ")";
}

dem::RunFileSummary summary_of(const std::string& path) {
  try {
    return dem::summarize_run_file(path);
  } catch (const std::exception& e) {
    throw InputError(e.what());
  }
}

}  // namespace

void add_dem_info_commands(CLI::App& dem) {
  {
    struct Opts {
      std::string file;
      bool json = false;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* info = dem.add_subcommand("info", "Summarise a run file: scene, status, snapshots, checkpoints, last monitors");
    info->add_option("RUN", o->file, "run file (.h5) written by demla dem run")->required()->check(CLI::ExistingFile);
    info->add_flag("--json", o->json, "Print one JSON object instead of the text");
    info->callback([o]() {
      const dem::RunFileSummary s = summary_of(o->file);
      if (o->json) {
        nlohmann::json last = nlohmann::json::object();
        for (const auto& [k, v] : s.last_row) last[k] = v;
        nlohmann::json attrs = nlohmann::json::object();
        for (const auto& [k, v] : s.root_attributes) attrs[k] = v;
        nlohmann::json stages = nlohmann::json::array();
        for (const dem::StageRecord& r : s.stages) {
          nlohmann::json st = {{"stage", r.stage}, {"name", r.name}, {"start_step", r.start_step},
                               {"start_time_s", r.start_time_s}};
          if (r.end_step) {
            st["end_step"] = *r.end_step;
            st["end_time_s"] = r.end_time_s;
            st["steps"] = *r.end_step - r.start_step;
            st["status"] = r.status;
            st["reason"] = r.reason;
            st["discs_removed"] = r.discs_removed;
            st["bonds_formed"] = r.bonds_formed;
          }
          stages.push_back(st);
        }
        const nlohmann::json j = {{"file", s.path.string()},       {"format", s.format},
                                  {"format_version", s.format_version}, {"scene_name", s.scene_name},
                                  {"outcome", s.outcome},           {"status", s.status},
                                  {"message", s.message},           {"stages", stages},
                                  {"attributes", attrs},            {"scene_keys", s.scene_keys},
                                  {"snapshots", s.snapshots},       {"checkpoints", s.checkpoints},
                                  {"series_rows", s.series_rows},   {"series_columns", s.series_columns},
                                  {"last_monitors", last},          {"failure_state", s.has_failure_state}};
        std::printf("%s\n", j.dump(2).c_str());
        return;
      }
      std::printf("%s: %s v%lld, scene '%s'\n", s.path.string().c_str(), s.format.c_str(),
                  static_cast<long long>(s.format_version), s.scene_name.c_str());
      std::printf("  status:      %s%s%s (run status %s)\n", s.outcome.c_str(), s.message.empty() ? "" : ": ",
                  s.message.c_str(), s.status.c_str());
      for (const auto& [k, v] : s.root_attributes)
        if (k != "format" && k != "format_version" && k != "scene_name" && k != "status" && k != "message" &&
            k != "outcome")
          std::printf("  %-12s %s\n", (k + ":").c_str(), v.c_str());
      std::printf("  scene:       %zu keys under /scene (TOML text in /scene/toml)\n", s.scene_keys);
      if (!s.stages.empty()) {
        std::printf("  stages:\n    %-3s %-24s %12s %12s %10s  %s\n", "#", "name", "start step", "end step", "steps",
                    "status: reason");
        for (const dem::StageRecord& r : s.stages) {
          const std::string end = r.end_step ? std::to_string(*r.end_step) : "-";
          const std::string steps = r.end_step ? std::to_string(*r.end_step - r.start_step) : "-";
          const std::string how = r.end_step ? r.status + ": " + r.reason : "(not ended)";
          std::printf("    %-3zu %-24s %12llu %12s %10s  %s\n", r.stage + 1, r.name.c_str(),
                      static_cast<unsigned long long>(r.start_step), end.c_str(), steps.c_str(), how.c_str());
        }
      }
      std::printf("  snapshots:   %s\n", steps_text(s.snapshots).c_str());
      std::printf("  checkpoints: %s\n", steps_text(s.checkpoints).c_str());
      std::printf("  series:      %zu rows x %zu columns (demla dem export %s --series FILE.csv)\n", s.series_rows,
                  s.series_columns.size(), s.path.string().c_str());
      if (s.has_failure_state) std::printf("  failure:     /failure holds the state that tripped a guard\n");
      if (!s.last_row.empty()) {
        std::printf("  last monitors:\n");
        for (const auto& [k, v] : s.last_row) std::printf("    %-32s %s\n", k.c_str(), v.c_str());
      }
    });
  }
  {
    struct Opts {
      std::string file;
      std::string series;
    };
    auto o = std::make_shared<Opts>();
    CLI::App* ex = dem.add_subcommand("export", "Write a run file's monitor time series as CSV");
    ex->add_option("RUN", o->file, "run file (.h5) written by demla dem run")->required()->check(CLI::ExistingFile);
    ex->add_option("--series", o->series, "CSV file to write ('-' = standard output)")->required()->type_name("FILE");
    ex->callback([o]() {
      (void)summary_of(o->file);  // refuses a file that is not a run file, as bad input
      std::size_t rows = 0;
      if (o->series == "-") {
        rows = dem::export_series_csv(o->file, std::cout);
        std::cout.flush();
        return;
      }
      const std::string tmp = o->series + ".tmp";
      {
        std::ofstream out(tmp);
        if (!out) throw InputError("--series: cannot write " + o->series);
        rows = dem::export_series_csv(o->file, out);
        if (!out) throw CommandError("error writing " + tmp);
      }
      std::error_code ec;
      std::filesystem::rename(tmp, o->series, ec);
      if (ec) throw CommandError("cannot rename " + tmp + " to " + o->series + ": " + ec.message());
      if (!global_options().quiet) std::printf("wrote %s (%zu rows)\n", o->series.c_str(), rows);
    });
  }
}

}  // namespace demla::app
