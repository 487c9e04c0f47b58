// The report in a real browser: index.html, copied ALONE into an empty folder, opened from
// disk by headless chromium (Debian package `chromium`). Every figure must render (the report's
// inline script marks each <img> data-ok="1" when naturalWidth > 0 and the body
// data-images-ok="<ok>/<total>"; read from the dumped DOM) and the console must stay silent
// (chromium's --enable-logging=stderr prints each console message as an INFO:CONSOLE line; the
// report logs nothing when all is well). A corrupt figure is the negative control.
//
// The screenshot is kept as a test artefact: <build>/test_artefacts/report_browser/index.png.
// Without chromium the tests are skipped, unless DEMLA_REQUIRE_BROWSER=1 (CI): then they fail.
#include <gtest/gtest.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <sstream>

#include "demla/compare/figures.hpp"
#include "demla/compare/process.hpp"
#include "demla/compare/report.hpp"
#include "demla_test/files.hpp"
#include "demla_test/compare_report.hpp"
#include "demla_test/scratch.hpp"

namespace {

namespace fs = std::filesystem;
using namespace demla::compare;
using nlohmann::json;

using demla::test::slurp;

bool browser_required() {
  const char* v = std::getenv("DEMLA_REQUIRE_BROWSER");
  return v && std::string(v) == "1";
}

// file:// URL of an absolute path, bytes outside the unreserved set percent-encoded.
std::string file_url(const fs::path& p) {
  std::string out = "file://";
  for (const char ch : fs::absolute(p).string()) {
    const unsigned char u = static_cast<unsigned char>(ch);
    if (std::isalnum(u) || ch == '/' || ch == '.' || ch == '_' || ch == '-' || ch == '~') {
      out += ch;
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", u);
      out += buf;
    }
  }
  return out;
}

struct BrowserPage {
  std::string dom;                   // the DOM after the load handlers ran
  std::vector<std::string> console;  // console messages (INFO:CONSOLE lines)
  std::string log;                   // chromium's stderr file
};

// Opens html in headless chromium (with a 120 s `timeout` when coreutils has it), writes the
// screenshot, and returns the DOM and the console lines. Fails the test when chromium fails.
BrowserPage open_in_chromium(const fs::path& html, const fs::path& screenshot, const fs::path& work) {
  std::vector<std::string> argv;
  if (find_program("timeout")) argv = {"timeout", "120"};
  const fs::path profile = work / "profile";
  for (const std::string& a :
       {std::string("chromium"), std::string("--headless"), std::string("--no-sandbox"), std::string("--disable-gpu"),
        "--user-data-dir=" + profile.string(), std::string("--no-first-run"), std::string("--virtual-time-budget=5000"),
        std::string("--window-size=1400,4500"), "--screenshot=" + fs::absolute(screenshot).string(),
        std::string("--enable-logging=stderr"), std::string("--v=0"), std::string("--dump-dom"), file_url(html)})
    argv.push_back(a);
  ProcessOptions po;
  po.working_dir = work;
  po.stdout_file = work / "dom.html";
  po.stderr_file = work / "chromium.log";
  const ProcessResult pr = run_program(argv, po);
  BrowserPage page;
  page.log = work / "chromium.log";
  EXPECT_TRUE(pr.ok()) << "chromium: exit " << pr.exit_code << " signal " << pr.signal << " " << pr.error
                       << "; see " << page.log;
  page.dom = slurp(work / "dom.html");
  std::istringstream log(slurp(work / "chromium.log"));
  std::string line;
  while (std::getline(log, line))
    if (line.find(":CONSOLE") != std::string::npos) page.console.push_back(line);
  return page;
}

// The report folder with every figure kind: gnuplot's (when installed), a PNG and an SVG.
std::size_t write_report_with_figures(const fs::path& dir) {
  json r = demla::test::sample_report();
  json figs = make_report_figures(dir, r);  // entries with a note when gnuplot is missing
  demla::test::write_file(dir / "hand.png", demla::test::base64_decode(demla::test::tiny_png_base64()));
  demla::test::write_file(dir / "hand.svg", demla::test::tiny_svg());
  figs.push_back({{"file", "hand.png"}, {"title", "A hand-made PNG"}});
  figs.push_back({{"svg", "hand.svg"}, {"title", "A hand-made SVG"}});
  r["figures"] = figs;
  const ReportWritten w = write_report(dir, r);
  return figs.size() - w.missing_figures.size();
}

#define REQUIRE_CHROMIUM()                                                                                    \
  do {                                                                                                        \
    if (!find_program("chromium")) {                                                                          \
      if (browser_required())                                                                                 \
        FAIL() << "DEMLA_REQUIRE_BROWSER=1 but chromium is not on PATH (Debian: apt-get install chromium)"; \
      GTEST_SKIP() << "chromium not installed (Debian package chromium); set DEMLA_REQUIRE_BROWSER=1 to fail"; \
    }                                                                                                         \
  } while (0)

TEST(ReportBrowser, EveryFigureRendersFromTheFileAloneWithoutConsoleError) {
  REQUIRE_CHROMIUM();
  const fs::path dir = demla::test::scratch_dir("report_browser", "report");
  const std::size_t images = write_report_with_figures(dir);
  ASSERT_GE(images, 2u);
  if (find_program("gnuplot")) {
    EXPECT_EQ(images, 4u);  // sequence, error_time, hand.png, hand.svg
  }
  // Opened from a folder that holds nothing but index.html: no file beside it is needed.
  const fs::path alone = demla::test::scratch_dir("report_browser", "alone");
  fs::copy_file(dir / "index.html", alone / "index.html");
  const fs::path artefacts = fs::path(DEMLA_BINARY_DIR) / "test_artefacts" / "report_browser";
  fs::create_directories(artefacts);
  const fs::path shot = artefacts / "index.png";
  fs::remove(shot);
  const BrowserPage page = open_in_chromium(alone / "index.html", shot, alone);
  const std::string all = std::to_string(images) + "/" + std::to_string(images);
  EXPECT_NE(page.dom.find("data-images-ok=\"" + all + "\""), std::string::npos)
      << "expected every one of " << images << " images rendered; the DOM's body: "
      << page.dom.substr(std::min(page.dom.size(), page.dom.find("<body")), 80);
  // Each <img ...> tag (found by hand: std::regex recurses per character and overflows the
  // stack on a data: URI of a few hundred kB).
  std::size_t seen = 0;
  for (std::size_t at = page.dom.find("<img "); at != std::string::npos; at = page.dom.find("<img ", at + 1)) {
    ++seen;
    const std::string tag = page.dom.substr(at, page.dom.find('>', at) - at);
    EXPECT_NE(tag.find("data-ok=\"1\""), std::string::npos) << tag.substr(0, 120);
  }
  EXPECT_EQ(seen, images);
  std::string console;
  for (const std::string& l : page.console) console += l + "\n";
  EXPECT_TRUE(page.console.empty()) << console;
  // The screenshot artefact: a PNG of the page.
  const std::string png = slurp(shot);
  ASSERT_GT(png.size(), 8u) << shot;
  EXPECT_EQ(png.compare(0, 8, "\x89PNG\r\n\x1a\n"), 0);
  std::printf("report screenshot: %s\n", shot.c_str());
}

// The negative control: a figure file that is no image reads as broken, with a console error.
TEST(ReportBrowser, BrokenFigureIsDetected) {
  REQUIRE_CHROMIUM();
  const fs::path dir = demla::test::scratch_dir("report_browser", "broken");
  demla::test::write_file(dir / "corrupt.png", "this is not a PNG");
  json r = demla::test::sample_report();
  r["figures"] = json::array({{{"file", "corrupt.png"}, {"title", "Corrupt"}}});
  write_report(dir, r);
  const BrowserPage page = open_in_chromium(dir / "index.html", dir / "shot.png", dir);
  EXPECT_NE(page.dom.find("data-images-ok=\"0/1\""), std::string::npos);
  EXPECT_NE(page.dom.find("data-ok=\"0\""), std::string::npos);
  ASSERT_EQ(page.console.size(), 1u) << page.log;
  EXPECT_NE(page.console[0].find("figure not rendered: Corrupt"), std::string::npos) << page.console[0];
}

}  // namespace
