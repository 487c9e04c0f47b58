#pragma once
// The report of `demla compare` (schema "demla.compare/1", docs/formats/records.md): from one report.json, the folder a user opens.
//
// Files written into dir (each atomically: <file>.tmp, then rename):
//   report.json  the input, pretty-printed;
//   report.md    and index.html with the SAME content: both are rendered from one list of
//                blocks (headings, paragraphs, tables, figures) built once from the json, so
//                a number cannot differ between them;
//   failures.csv, spirals.csv, gates.csv, ladder.csv, ladder_by_lambda.csv, stability.csv: one
//                per table whose section is present. Their headers are identifiers (the
//                report.json keys where there is one: dem_c_over_gammaH, error_c_vs_la, ...)
//                and each field holds one value: a full precision number (errors as fractions,
//                units in the identifier: wall_time_s), a 1/0 flag or a text; an interval is
//                two fields (..._lo, ..._hi), a list one field per entry (error_c_rel_1, ...);
//                an absent value is an empty field.
//   The figures (figures.hpp) put their gnuplot scripts, data and logs in dir/gnuplot.
//
// Rules, enforced here:
//  - Every section is optional: a table is written when its section is present.
//  - index.html is self-contained: it opens from disk with no server and no network; its CSS
//    and its one script are inline, and every figure is embedded as a data: URI (PNG, or SVG
//    when the entry names only an SVG), so the single file still works when copied alone.
//    It holds no http:// or https:// reference.
//  - All text from the json is escaped (HTML entities in index.html, backslash escapes in
//    report.md; CSV fields are quoted per RFC 4180 when they hold , " or a line break).
//  - A figure listed in report["figures"] whose file is missing is said so in both files (a
//    paragraph naming the file and the figure entry's "note" if any), never a broken image.
//  - The inline script marks each image once the page has loaded: data-ok="1" when it decoded
//    (naturalWidth > 0), "0" otherwise, and the body gets data-images-ok="<ok>/<total>": the
//    headless-browser test reads these from the dumped DOM.
// figures entries: {"file": "x.png", "svg": "x.svg", "title": "...", "caption": "...",
// "note": "..."}; "caption" and "note" are optional additions to the schema.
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
