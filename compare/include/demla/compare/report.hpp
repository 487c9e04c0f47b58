#pragma once
// The report of `demla compare` (schema "demla.compare/1"): from one report.json, the folder
// a user opens. Written into dir, each file atomically: report.json (pretty-printed),
// report.md and index.html (the same content, rendered from one list of blocks), and one CSV
// per table whose section is present (failures, spirals, gates, ladder, ladder_by_lambda,
// stability: identifier headers, one value per field). index.html is self-contained (inline
// CSS and script, figures as data: URIs, no http reference); all text from the json is
// escaped; a listed figure whose file is missing is said so, never a broken image; the
// script marks each image data-ok for the headless-browser test. The keys, the CSV form and
// these rules in full: docs/formats/records.md, "report.json". The figures (figures.hpp) put
// their gnuplot scripts, data and logs in dir/gnuplot.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace demla::compare {

struct ReportWritten {
  std::vector<std::filesystem::path> files;  // every file written, in order
  std::vector<std::string> missing_figures;  // figure files listed but absent (as listed)
  bool gates_present = false;
  bool all_gates_passed = true;  // true when no gate is listed
};

// Writes the report of `report` into dir (created when missing). Throws std::runtime_error
// when a file cannot be written. Files of tables whose section is absent are removed, so no
// CSV of an earlier run stays beside a report that no longer has that table.
ReportWritten write_report(const std::filesystem::path& dir, const nlohmann::json& report);

// Text helpers the report uses (exposed for the tests and the app).
std::string html_escape(std::string_view text);      // & < > " ' as entities
std::string markdown_escape(std::string_view text);  // backslash before \ ` * _ [ ] < > | & # ; line breaks become spaces
std::string csv_field(std::string_view text);        // RFC 4180 quoting when needed
std::string base64_encode(std::string_view bytes);   // standard alphabet, '=' padding

}  // namespace demla::compare
