// write_report (report.hpp) on a synthetic report.json with every section: every file is
// written; report.md and index.html hold the same table cells; index.html is self-contained
// and its text escaped; the CSVs hold the tables at full precision; a missing figure is said.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "demla/compare/report.hpp"
#include "demla_test/files.hpp"
#include "demla_test/compare_report.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using demla::compare::write_report;
using nlohmann::json;
using Table = std::vector<std::vector<std::string>>;

using demla::test::slurp;

// The report folder of one test: the sample report with a PNG and an SVG figure present and
// one listed figure absent.
json report_with_figures(const fs::path& dir) {
  json r = demla::test::sample_report();
  demla::test::write_file(dir / "sequence.png", demla::test::base64_decode(demla::test::tiny_png_base64()));
  demla::test::write_file(dir / "only.svg", demla::test::tiny_svg());
  r["figures"] = json::array({
      {{"file", "sequence.png"}, {"svg", "sequence.svg"}, {"title", "Sequence <fig> 24"}, {"caption", "c & L"}},
      {{"svg", "only.svg"}, {"title", "An SVG figure"}},
      {{"file", "absent.png"}, {"svg", "absent.svg"}, {"title", "Error against run time"},
       {"note", "gnuplot not found: figure absent not made"}},
  });
  return r;
}

// Markdown tables: runs of lines starting with '|', the separator row dropped, cells split on
// unescaped '|' and backslash escapes undone.
std::vector<Table> markdown_tables(const std::string& md) {
  std::vector<Table> tables;
  std::istringstream in(md);
  std::string line;
  bool in_table = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] != '|') {
      in_table = false;
      continue;
    }
    if (line.rfind("|---", 0) == 0) continue;
    if (!in_table) tables.emplace_back();
    in_table = true;
    std::vector<std::string> cells;
    std::string cell;
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (line[i] == '\\' && i + 1 < line.size()) {
        cell += line[++i];
      } else if (line[i] == '|') {
        // Cells are written as "| text |": strip the one space each side.
        if (cell.size() >= 2 && cell.front() == ' ' && cell.back() == ' ') cell = cell.substr(1, cell.size() - 2);
        cells.push_back(cell);
        cell.clear();
      } else {
        cell += line[i];
      }
    }
    tables.back().push_back(cells);
  }
  return tables;
}

std::string html_unescape(std::string s) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    std::string out;
    std::size_t pos = 0, hit;
    while ((hit = s.find(from, pos)) != std::string::npos) {
      out += s.substr(pos, hit - pos) + to;
      pos = hit + std::string(from).size();
    }
    s = out + s.substr(pos);
  }
  return s;
}

std::vector<Table> html_tables(const std::string& html) {
  std::vector<Table> tables;
  const std::regex table_re("<table[^>]*>([\\s\\S]*?)</table>"), row_re("<tr>([\\s\\S]*?)</tr>"),
      cell_re("<t[hd]>([\\s\\S]*?)</t[hd]>");
  for (auto t = std::sregex_iterator(html.begin(), html.end(), table_re); t != std::sregex_iterator(); ++t) {
    tables.emplace_back();
    const std::string body = (*t)[1];
    for (auto r = std::sregex_iterator(body.begin(), body.end(), row_re); r != std::sregex_iterator(); ++r) {
      const std::string row = (*r)[1];
      std::vector<std::string> cells;
      for (auto c = std::sregex_iterator(row.begin(), row.end(), cell_re); c != std::sregex_iterator(); ++c)
        cells.push_back(html_unescape((*c)[1]));
      tables.back().push_back(cells);
    }
  }
  return tables;
}

// CSV rows (RFC 4180: quoted fields may hold , " and line breaks).
Table parse_csv(const std::string& text) {
  Table rows(1);
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        field += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      rows.back().push_back(field);
      field.clear();
    } else if (ch == '\n') {
      rows.back().push_back(field);
      field.clear();
      rows.emplace_back();
    } else {
      field += ch;
    }
    any = true;
  }
  if (any && rows.back().empty()) rows.pop_back();
  return rows;
}

// The row of `table` whose first cells are `key` (a failure index, a rung name).
const std::vector<std::string>* row_of(const Table& t, const std::vector<std::string>& key) {
  for (const auto& row : t)
    if (row.size() >= key.size() && std::equal(key.begin(), key.end(), row.begin())) return &row;
  return nullptr;
}
std::size_t column_of(const Table& t, const std::string& header) {
  const auto it = std::find(t.at(0).begin(), t.at(0).end(), header);
  EXPECT_NE(it, t.at(0).end()) << header;
  return static_cast<std::size_t>(it - t.at(0).begin());
}

TEST(Report, WritesEveryFileAndReportJsonReadsBack) {
  const fs::path dir = demla::test::scratch_dir("report", "every_file");
  const json r = report_with_figures(dir);
  const demla::compare::ReportWritten w = write_report(dir, r);
  for (const char* f : {"report.json", "report.md", "index.html", "failures.csv", "spirals.csv", "gates.csv",
                        "ladder.csv", "stability.csv"}) {
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
    EXPECT_GT(fs::file_size(dir / f), 0u) << f;
    EXPECT_NE(std::find(w.files.begin(), w.files.end(), dir / f), w.files.end()) << f;
  }
  EXPECT_EQ(json::parse(slurp(dir / "report.json")), r);
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  EXPECT_TRUE(w.gates_present);
  EXPECT_FALSE(w.all_gates_passed);
}

TEST(Report, MarkdownAndHtmlHoldTheSameTableCells) {
  const fs::path dir = demla::test::scratch_dir("report", "same_cells");
  write_report(dir, report_with_figures(dir));
  const std::vector<Table> md = markdown_tables(slurp(dir / "report.md"));
  const std::vector<Table> html = html_tables(slurp(dir / "index.html"));
  // The failures, spirals, gates, ladder, stability and (under Provenance) run tables.
  ASSERT_EQ(md.size(), 6u);
  ASSERT_EQ(html.size(), md.size());
  for (std::size_t t = 0; t < md.size(); ++t) {
    ASSERT_EQ(md[t].size(), html[t].size()) << "table " << t;
    for (std::size_t r = 0; r < md[t].size(); ++r) EXPECT_EQ(md[t][r], html[t][r]) << "table " << t << " row " << r;
  }
  // The headings too (sections and figure titles), in order.
  std::vector<std::string> md_h, html_h;
  {
    std::istringstream in(slurp(dir / "report.md"));
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] != '#') continue;
      std::string text = line.substr(line.find(' ') + 1), plain;
      for (std::size_t i = 0; i < text.size(); ++i) plain += text[i] == '\\' && i + 1 < text.size() ? text[++i] : text[i];
      md_h.push_back(plain);
    }
    const std::string h = slurp(dir / "index.html");
    const std::regex h_re("<h[1-3]>([^<]*)</h[1-3]>");
    for (auto m = std::sregex_iterator(h.begin(), h.end(), h_re); m != std::sregex_iterator(); ++m)
      html_h.push_back(html_unescape((*m)[1]));
  }
  EXPECT_EQ(md_h, html_h);
  EXPECT_EQ(md_h.size(), 11u);  // title; failures, spirals, gates, ladder, stability; figures and its 3; provenance
  // The numbers are the json's (failures table, failure 1 and 2).
  const Table& f = html[0];
  const auto* row1 = row_of(f, {"1"});
  const auto* row2 = row_of(f, {"2"});
  ASSERT_TRUE(row1 && row2);
  EXPECT_EQ((*row1)[column_of(f, "DEM c/(gamma H)")], "0.0896");
  EXPECT_EQ((*row1)[column_of(f, "DEM c/(gamma H) bracket")], "[0.0889, 0.0896]");
  EXPECT_EQ((*row1)[column_of(f, "LA c/(gamma H)")], "0.1377");
  EXPECT_EQ((*row1)[column_of(f, "LA on DEM profile c/(gamma H)")], "0.1302");
  EXPECT_EQ((*row1)[column_of(f, "c error vs LA")], "-34.9 %");
  EXPECT_EQ((*row1)[column_of(f, "L error vs LA on DEM profile")], "-16.2 %");
  EXPECT_EQ((*row1)[column_of(f, "DEM L/H")], "0.378");
  EXPECT_EQ((*row1)[column_of(f, "LA L/H")], "0.462");
  EXPECT_EQ((*row1)[column_of(f, "DEM wall time (s)")], "9.1");
  EXPECT_EQ((*row2)[column_of(f, "LA cascade")], "true");
  EXPECT_EQ((*row2)[column_of(f, "LA on DEM profile c/(gamma H)")], "-");
  EXPECT_EQ((*row2)[column_of(f, "LA on DEM profile note")], "not found: no admissible spiral");
  // The run table names commit, hash, calibration, machine, threads, time.
  const Table& run = html[5];
  EXPECT_TRUE(row_of(run, {"commit", "fd0cd83abc"}));
  EXPECT_TRUE(row_of(run, {"scene sha256", "0123456789abcdef"}));
  EXPECT_TRUE(row_of(run, {"calibration", "data/calibration/demla.txt"}));
  EXPECT_TRUE(row_of(run, {"machine", "ci-runner, Test CPU @ 2 GHz, 2 cores"}));
  EXPECT_TRUE(row_of(run, {"threads", "1"}));
  EXPECT_TRUE(row_of(run, {"generated (UTC)", "2026-12-16T11:00:00Z"}));
  EXPECT_TRUE(row_of(run, {"scene", "cliff <b>&amp; \"q\" 'a'"}));
  // Spirals: the DEM fit, LA and LA on the profile, each its row.
  const Table& s = html[1];
  const auto* fit1 = row_of(s, {"1", "DEM fit"});
  ASSERT_TRUE(fit1);
  EXPECT_EQ((*fit1)[column_of(s, "r0/H")], "1.290");
  EXPECT_EQ((*fit1)[column_of(s, "r0 error vs LA")], "+4.9 %");
  ASSERT_TRUE(row_of(s, {"1", "LA", "0.610", "1.420", "1.230"}));
  ASSERT_TRUE(row_of(s, {"2", "LA", "0.720"}));
  const auto* fit2 = row_of(s, {"2", "DEM fit"});
  ASSERT_TRUE(fit2);
  EXPECT_EQ((*fit2)[column_of(s, "note")], "fit failed: too few moving discs");
  // Gates, ladder, stability.
  EXPECT_TRUE(row_of(html[2], {"failure 2 L <tight>", "data/gates/small.toml", "regression", "FAILED"}));
  EXPECT_TRUE(row_of(html[2], {"failure 1 c", "data/gates/small.toml", "physics", "passed"}));
  const Table& lad = html[3];
  const auto* r200 = row_of(lad, {"lambda-200"});
  ASSERT_TRUE(r200);
  EXPECT_EQ((*r200)[column_of(lad, "mean |c error|")], "+18.0 %");
  EXPECT_EQ((*r200)[column_of(lad, "c errors per failure")], "-21.0 %; -15.0 %");
  EXPECT_EQ((*r200)[column_of(lad, "Pareto front")], "yes");
  EXPECT_EQ((*row_of(lad, {"lambda-200-slow"}))[column_of(lad, "Pareto front")], "no");
  EXPECT_EQ((*row_of(lad, {"lambda-400"}))[column_of(lad, "Pareto front")], "yes");
  EXPECT_TRUE(row_of(html[4], {"dem", "tan(phi_mu) = 0", "stopped", "energy, unbounded", "2.50"}));
}

TEST(Report, VerdictNamesTheFailedGates) {
  const fs::path dir = demla::test::scratch_dir("report", "verdict");
  write_report(dir, demla::test::sample_report());
  const std::string md = slurp(dir / "report.md");
  EXPECT_NE(md.find("Verdict: FAILED: 1 of 2 gates failed: failure 2 L \\<tight\\>."), std::string::npos);
  json r = demla::test::sample_report();
  r["gates"][1]["passed"] = true;
  const demla::compare::ReportWritten w = write_report(dir, r);
  EXPECT_TRUE(w.all_gates_passed);
  EXPECT_NE(slurp(dir / "index.html").find("Verdict: PASSED: every gate holds (2 gates)."), std::string::npos);
}

TEST(Report, HtmlIsSelfContained) {
  const fs::path dir = demla::test::scratch_dir("report", "self_contained");
  write_report(dir, report_with_figures(dir));
  const std::string html = slurp(dir / "index.html");
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  // Every image is a data: URI, and it decodes to the figure file's bytes.
  // Each <img ...> tag's src (found by hand: std::regex recurses per character and would
  // overflow the stack on a large data: URI).
  std::vector<std::string> srcs;
  for (std::size_t at = html.find("<img "); at != std::string::npos; at = html.find("<img ", at + 1)) {
    const std::string tag = html.substr(at, html.find('>', at) - at);
    const std::size_t src = tag.find("src=\"");
    ASSERT_NE(src, std::string::npos) << tag;
    srcs.push_back(tag.substr(src + 5, tag.find('"', src + 5) - (src + 5)));
  }
  ASSERT_EQ(srcs.size(), 2u);  // the PNG and the SVG; the missing one has no <img>
  const std::string png_prefix = "data:image/png;base64,", svg_prefix = "data:image/svg+xml;base64,";
  ASSERT_EQ(srcs[0].rfind(png_prefix, 0), 0u);
  EXPECT_EQ(demla::test::base64_decode(srcs[0].substr(png_prefix.size())), slurp(dir / "sequence.png"));
  ASSERT_EQ(srcs[1].rfind(svg_prefix, 0), 0u);
  EXPECT_EQ(demla::test::base64_decode(srcs[1].substr(svg_prefix.size())), demla::test::tiny_svg());
  // Copied alone, it still holds the images.
  const fs::path alone = demla::test::scratch_dir("report", "self_contained_copy");
  fs::copy_file(dir / "index.html", alone / "index.html");
  EXPECT_NE(slurp(alone / "index.html").find(png_prefix), std::string::npos);
}

TEST(Report, TextIsEscaped) {
  const fs::path dir = demla::test::scratch_dir("report", "escaped");
  write_report(dir, report_with_figures(dir));
  const std::string html = slurp(dir / "index.html"), md = slurp(dir / "report.md");
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<tight>"), std::string::npos);
  EXPECT_NE(html.find("<title>demla compare: cliff &lt;b&gt;&amp;amp; &quot;q&quot; &#39;a&#39;</title>"),
            std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(md.find("# demla compare: cliff \\<b\\>\\&amp; \"q\" 'a'"), std::string::npos);
  EXPECT_EQ(md.find("<script>"), std::string::npos);
  EXPECT_EQ(demla::compare::html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(demla::compare::markdown_escape("a|b*c_d\n[e]"), "a\\|b\\*c\\_d \\[e\\]");
  EXPECT_EQ(demla::compare::csv_field("plain"), "plain");
  EXPECT_EQ(demla::compare::csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(demla::compare::csv_field("say \"x\""), "\"say \"\"x\"\"\"");
}

TEST(Report, Base64MatchesRfc4648) {
  using demla::compare::base64_encode;
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(demla::test::base64_decode(demla::test::tiny_png_base64())), demla::test::tiny_png_base64());
  EXPECT_EQ(base64_encode(std::string("\xff\xfe\x00", 3)), "//4A");
}

TEST(Report, CsvHoldsEachTable) {
  const fs::path dir = demla::test::scratch_dir("report", "csv");
  write_report(dir, report_with_figures(dir));
  const Table f = parse_csv(slurp(dir / "failures.csv"));
  ASSERT_EQ(f.size(), 3u);  // header + 2 failures
  for (const auto& row : f) EXPECT_EQ(row.size(), f[0].size());
  EXPECT_EQ(f[0][0], "index");
  EXPECT_EQ(f[0][1], "kind");  // the event's kind, then the LA failure paired with it
  EXPECT_EQ(f[0][2], "la_index");
  EXPECT_EQ(f[0][3], "dem_c_over_gammaH");
  EXPECT_EQ(f[1][column_of(f, "error_c_vs_la")], "-0.3493");  // full precision, a fraction
  // An interval is two fields.
  EXPECT_EQ(f[1][column_of(f, "dem_c_over_gammaH_bracket_lo")], "0.0889");
  EXPECT_EQ(f[1][column_of(f, "dem_c_over_gammaH_bracket_hi")], "0.0896");
  EXPECT_EQ(f[2][column_of(f, "la_on_dem_profile_c_over_gammaH")], "");  // absent: empty
  EXPECT_EQ(f[2][column_of(f, "la_cascade")], "1");
  EXPECT_EQ(f[1][column_of(f, "la_cascade")], "0");
  const Table g = parse_csv(slurp(dir / "gates.csv"));
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[0].size(), 9u);
  EXPECT_EQ(g[2][column_of(g, "message")], "failure 2 L/H: 0.611, reference 0.6, \"1.8 %\" > 1 % <script>alert(1)</script>");
  EXPECT_EQ(g[2][column_of(g, "passed")], "0");
  EXPECT_EQ(g[1][column_of(g, "passed")], "1");
  const Table l = parse_csv(slurp(dir / "ladder.csv"));
  ASSERT_EQ(l.size(), 4u);
  for (const auto& row : l) EXPECT_EQ(row.size(), l[0].size());
  EXPECT_EQ(l[1][column_of(l, "wall_time_s")], "61");
  EXPECT_EQ(l[2][column_of(l, "mean_abs_error_c")], "0.18");
  // The errors per failure: one column each.
  EXPECT_EQ(l[2][column_of(l, "error_c_rel_1")], "-0.21");
  EXPECT_EQ(l[2][column_of(l, "error_c_rel_2")], "-0.15");
  EXPECT_EQ(l[1][column_of(l, "pareto")], "1");
  const Table st = parse_csv(slurp(dir / "stability.csv"));
  ASSERT_EQ(st.size(), 3u);
  EXPECT_EQ(st[2][column_of(st, "reason")], "energy, unbounded");
  const Table sp = parse_csv(slurp(dir / "spirals.csv"));
  ASSERT_EQ(sp.size(), 1u + 5u);  // failure 1: fit, LA, LA on profile; failure 2: fit, LA
  for (const auto& row : sp) EXPECT_EQ(row.size(), sp[0].size());
  EXPECT_EQ(sp[1][column_of(sp, "r0_over_H")], "1.29");
}

// Every CSV of the report: its header fields are identifiers (letters, digits, '_'), and no
// field holds two numbers, an interval, a percent sign or a unit beside its number.
TEST(Report, CsvHeadersAreIdentifiersAndEachFieldOneValue) {
  const fs::path dir = demla::test::scratch_dir("report", "csv_identifiers");
  json r = report_with_figures(dir);
  r["dem"]["failures"][0]["c_over_gammaH_calibration_ci"] = {0.0749, 0.1071};
  r["la"]["failures"][0]["c_over_gammaH_phi_ci"] = {0.1331, 0.1423};
  r["pairs"][0]["errors"]["la_in_dem_calibration_band"] = false;
  r["ladder"]["by_lambda"] = json::parse(R"([{"lambda": 200, "runs": 2, "mean_error_c_first": -0.02,
      "sd_error_c_first": 0.1, "min_error_c_first": -0.1, "max_error_c_first": 0.06, "ci95_low_error_c_first": -0.9,
      "ci95_high_error_c_first": 0.9, "rms_error_c_first": 0.08, "mean_error_L_first": -0.03, "mean_wall_time_s": 120.0}])");
  write_report(dir, r);
  const std::regex identifier("[A-Za-z][A-Za-z0-9_]*");
  const std::regex two_numbers("[-+]?[0-9.]+(e[-+]?[0-9]+)?[ ;]+[-+]?[0-9.]+.*");
  const std::regex number_and_unit("[-+]?[0-9.]+(e[-+]?[0-9]+)? *(%|s|m|kPa|deg|rad)");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".csv") continue;
    ++files;
    const Table t = parse_csv(slurp(e.path()));
    ASSERT_FALSE(t.empty()) << e.path();
    for (const std::string& h : t[0]) EXPECT_TRUE(std::regex_match(h, identifier)) << e.path().filename() << ": " << h;
    for (std::size_t i = 1; i < t.size(); ++i) {
      ASSERT_EQ(t[i].size(), t[0].size()) << e.path().filename() << " row " << i;
      for (std::size_t c = 0; c < t[i].size(); ++c) {
        const std::string& v = t[i][c];
        if (t[0][c] == "message" || t[0][c] == "detail" || t[0][c] == "note" || t[0][c] == "settings") continue;  // text
        EXPECT_FALSE(std::regex_match(v, two_numbers)) << e.path().filename() << " " << t[0][c] << ": " << v;
        EXPECT_FALSE(std::regex_match(v, number_and_unit)) << e.path().filename() << " " << t[0][c] << ": " << v;
        EXPECT_EQ(v.find('['), std::string::npos) << e.path().filename() << " " << t[0][c] << ": " << v;
        EXPECT_EQ(v.find('%'), std::string::npos) << e.path().filename() << " " << t[0][c] << ": " << v;
      }
    }
  }
  EXPECT_EQ(files, 6u);  // failures, spirals, gates, ladder, ladder_by_lambda, stability
  const Table f = parse_csv(slurp(dir / "failures.csv"));
  EXPECT_EQ(f[1][column_of(f, "dem_c_over_gammaH_calibration_ci_lo")], "0.0749");
  EXPECT_EQ(f[1][column_of(f, "dem_c_over_gammaH_calibration_ci_hi")], "0.1071");
  EXPECT_EQ(f[1][column_of(f, "la_c_over_gammaH_phi_ci_lo")], "0.1331");
  EXPECT_EQ(f[1][column_of(f, "la_in_dem_calibration_band")], "0");
  EXPECT_EQ(f[2][column_of(f, "la_c_over_gammaH_phi_ci_hi")], "");
}

// Counts in the report's sentences agree in number with their noun.
TEST(Report, CountsAgreeInNumber) {
  const fs::path dir = demla::test::scratch_dir("report", "counts");
  json r = demla::test::sample_report();
  r["gates"] = json::array({r["gates"][1]});  // the failed gate alone
  r["stability"]["cases"] = json::array({r["stability"]["cases"][0]});
  write_report(dir, r);
  const std::string md = slurp(dir / "report.md");
  EXPECT_NE(md.find("Verdict: FAILED: 1 of 1 gate failed: failure 2 L \\<tight\\>."), std::string::npos) << md;
  EXPECT_NE(md.find("1 of 1 case ran clean"), std::string::npos) << md;
  r["gates"][0]["passed"] = true;
  write_report(dir, r);
  EXPECT_NE(slurp(dir / "report.md").find("Verdict: PASSED: every gate holds (1 gate)."), std::string::npos);
}

TEST(Report, MissingFigureIsSaidNotABrokenImage) {
  const fs::path dir = demla::test::scratch_dir("report", "missing_figure");
  const demla::compare::ReportWritten w = write_report(dir, report_with_figures(dir));
  ASSERT_EQ(w.missing_figures.size(), 1u);
  EXPECT_EQ(w.missing_figures[0], "absent.png");
  const std::string said =
      "Figure missing: the file absent.png is not in the report folder (gnuplot not found: figure absent not made).";
  EXPECT_NE(slurp(dir / "index.html").find("<p class=\"missing\">" + said + "</p>"), std::string::npos);
  EXPECT_NE(slurp(dir / "report.md").find(demla::compare::markdown_escape(said)), std::string::npos);
  EXPECT_EQ(slurp(dir / "report.md").find("(absent.png)"), std::string::npos);  // no image link to it
  EXPECT_NE(slurp(dir / "report.md").find("![Sequence \\<fig\\> 24](sequence.png)"), std::string::npos);
}

TEST(Report, SectionsAreOptionalAndStaleCsvGoes) {
  const fs::path dir = demla::test::scratch_dir("report", "optional");
  write_report(dir, demla::test::sample_report());
  ASSERT_TRUE(fs::exists(dir / "gates.csv"));
  const json only_la = {{"schema", "demla.compare/1"},
                        {"la", {{"failures", {{{"index", 1}, {"c_over_gammaH", 0.1377}, {"L_over_H", 0.462}}}}}}};
  const demla::compare::ReportWritten w = write_report(dir, only_la);
  EXPECT_TRUE(fs::exists(dir / "failures.csv"));
  for (const char* f : {"gates.csv", "ladder.csv", "stability.csv", "spirals.csv"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(w.gates_present);
  const std::string md = slurp(dir / "report.md");
  EXPECT_EQ(md.find("Verdict"), std::string::npos);
  EXPECT_EQ(md.find("## Gates"), std::string::npos);
  const std::vector<Table> t = markdown_tables(md);
  ASSERT_EQ(t.size(), 2u);  // the failures, then the run (schema) under Provenance, last
  EXPECT_TRUE(row_of(t[0], {"1", "-", "1", "-", "-", "0.1377"}));  // no DEM event: one row per LA failure
  // An empty json is a report with only its title.
  write_report(dir, json::object());
  EXPECT_EQ(markdown_tables(slurp(dir / "report.md")).size(), 0u);
  EXPECT_NE(slurp(dir / "index.html").find("<h1>demla compare</h1>"), std::string::npos);
}

}  // namespace

// A ladder with seeds: its by-lambda table (ladder_by_lambda) in the report, the same cells in
// Markdown and HTML, and its CSV.
TEST(Report, LadderByLambdaTableAndCsv) {
  const fs::path dir = demla::test::scratch_dir("report", "by_lambda");
  json r = demla::test::sample_report();
  r["ladder"]["by_lambda"] = json::parse(R"([
    {"lambda": 200, "runs": 3, "mean_error_c_first": -0.02, "sd_error_c_first": 0.1587, "min_error_c_first": -0.2,
     "max_error_c_first": 0.1, "ci95_low_error_c_first": -0.414, "ci95_high_error_c_first": 0.374,
     "rms_error_c_first": 0.1311, "mean_error_L_first": -0.0333, "mean_wall_time_s": 120.0},
    {"lambda": 400, "runs": 1, "mean_error_c_first": -0.35, "sd_error_c_first": null, "min_error_c_first": -0.35,
     "max_error_c_first": -0.35, "ci95_low_error_c_first": null, "ci95_high_error_c_first": null,
     "rms_error_c_first": 0.35, "mean_error_L_first": null, "mean_wall_time_s": 61.0}])");
  r["ladder"]["trend"] = json::parse(R"({"points": 4, "lambdas": 2, "slope_per_decade": 0.25, "slope_ci95_low": -0.5,
                                         "slope_ci95_high": 1.0, "verdict": "not resolved"})");
  write_report(dir, r);
  const Table b = parse_csv(slurp(dir / "ladder_by_lambda.csv"));
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[1][column_of(b, "runs")], "3");
  EXPECT_EQ(b[1][column_of(b, "sd_error_c_first")], "0.1587");
  EXPECT_EQ(b[1][column_of(b, "ci95_low_error_c_first")], "-0.414");
  EXPECT_EQ(b[1][column_of(b, "ci95_high_error_c_first")], "0.374");
  EXPECT_EQ(b[1][column_of(b, "rms_error_c_first")], "0.1311");
  EXPECT_EQ(b[2][column_of(b, "sd_error_c_first")], "");  // one run: no standard deviation, no interval
  EXPECT_EQ(b[2][column_of(b, "ci95_low_error_c_first")], "");
  // The trend's sentence, in both documents.
  for (const char* doc : {"report.md", "index.html"}) {
    const std::string text = slurp(dir / doc);
    EXPECT_NE(text.find("Does the error fall as lambda falls? not resolved"), std::string::npos) << doc;
    EXPECT_NE(text.find("+25.0 % per decade of lambda (95 % interval -50.0 % to +100.0 %"), std::string::npos) << doc;
  }
  const std::vector<Table> md = markdown_tables(slurp(dir / "report.md"));
  const std::vector<Table> html = html_tables(slurp(dir / "index.html"));
  ASSERT_EQ(md.size(), 7u);  // the six of the sample report and this one
  ASSERT_EQ(html.size(), md.size());
  for (std::size_t t = 0; t < md.size(); ++t) EXPECT_EQ(md[t], html[t]) << "table " << t;
}
