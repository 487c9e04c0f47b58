#pragma once
// Reading a run file (docs/formats/run-files.md) back for people and spreadsheets, so nobody needs
// h5dump: a summary of what the file holds (`demla dem info RUN.h5`) and its monitor time
// series as CSV (`demla dem export RUN.h5 --series FILE.csv`).
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

#include "demla/dem/output.hpp"

namespace demla::dem {

struct RunFileSummary {
  std::filesystem::path path;
  std::string format;            // "demla-dem-run"
  std::int64_t format_version = 0;
  std::string scene_name;
  std::string outcome;           // finished, interrupted, stopped, failed (output.hpp RunOutcome);
                                 // "running" for an unfinished file
  std::string status;            // e.g. "reached_end_step", "overlap_limit", "running" (unfinished)
  std::string message;
  std::vector<StageRecord> stages;  // a staged run's /stages records, by stage (else empty)
  std::vector<std::pair<std::string, std::string>> root_attributes;  // every root attribute, as text
  std::size_t scene_keys = 0;            // scene fields stored as attributes of /scene
  std::vector<std::uint64_t> snapshots;  // steps, increasing
  std::vector<std::uint64_t> checkpoints;
  std::size_t series_rows = 0;
  std::vector<std::string> series_columns;  // as export_series_csv writes them
  std::vector<std::pair<std::string, std::string>> last_row;  // the last series row, column -> value
  bool has_failure_state = false;  // /failure: the state that tripped a guard
};

// Throws std::runtime_error naming the file when it is not a demla run file.
RunFileSummary summarize_run_file(const std::filesystem::path& h5_path);

// The /series datasets as CSV: a header of column names (wall_stress_Pa as one column per
// wall, named wall_stress_Pa[<wall name or index>]), then one line per row; integers as
// integers, doubles in shortest round-trip form. Returns the number of rows written.
std::size_t export_series_csv(const std::filesystem::path& h5_path, std::ostream& out);

}  // namespace demla::dem
