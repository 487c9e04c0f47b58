#pragma once
// Accuracy gates of `demla compare`: TOML gate files in two tiers, evaluated on a
// comparison's report.json (docs/formats/records.md), written as the report's "gates" array
// and as JUnit XML, and (regression tier) refreshed from a new report with the list of what
// changed. Regression tier: one number of report.json by an RFC 6901 pointer against the value
// stored in the file. Physics tier: a DEM figure of one failure (c/(gamma H), L/H, the fitted
// spiral's r0/H, theta0, thetah) against the same figure of a limit-analysis reference ("la"
// or "la_on_dem_profile"). Pass rule: |error_rel| <= tolerance_rel or |error_abs| <=
// tolerance_abs (either, when both are given); a NaN never passes; an absent figure fails
// unless `required = false` (then skipped). The file format, the pass rule and the messages:
// data/gates/README.md; a malformed file throws dem::SceneFileError naming the file, line, key.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace demla::compare {

enum class GateTier { regression, physics };
// What a physics gate compares (the spiral angles in degrees, from the report's radians).
enum class GateQuantity { c_over_gammaH, L_over_H, spiral_r0_over_H, spiral_theta0_deg, spiral_thetah_deg };
enum class GateReference { la, la_on_dem_profile };

std::string_view to_string(GateTier tier);           // "regression", "physics"
std::string_view to_string(GateQuantity quantity);   // the file's spelling, e.g. "c_over_gammaH"
std::string_view to_string(GateReference reference);  // "la", "la_on_dem_profile"

// One gate, as loaded. A physics entry with `failures = [1, 2, 3]` becomes one Gate per
// failure.
struct Gate {
  std::string name;         // given, or built for a physics gate ("failure 1 c/(gamma H) vs LA")
  bool name_given = false;  // messages start with the name when it was given
  std::string table_key;    // "gates[2]": where it came from, for messages
  std::uint32_t line = 0;   // line of the gate's first key
  // regression tier
  std::string pointer;  // RFC 6901 pointer into report.json (syntax checked at load)
  double value = 0.0;   // the stored reference
  std::uint32_t value_line = 0, value_column = 0;  // where `value`'s number is (1-based)
  // physics tier
  int failure = 0;  // 1-based DEM failure index
  GateQuantity quantity = GateQuantity::c_over_gammaH;
  GateReference reference = GateReference::la;
  // both tiers: at least one tolerance (each >= 0 and finite)
  std::optional<double> tolerance_rel;
  std::optional<double> tolerance_abs;
  // physics tier: the error measured over packings at this lambda (the gate file says from
  // which runs); the gate passes when |error_rel - expected_error_rel| <= tolerance_rel, so a
  // change of the DEM is caught on either side of what was measured, not only beyond 0 +- tol.
  std::optional<double> expected_error_rel;
  bool required = true;
};

struct GateFile {
  std::filesystem::path path;  // as given to load_gate_file
  std::string text;            // the file's bytes (refresh_regression edits them)
  GateTier tier = GateTier::physics;
  std::string description;
  std::filesystem::path scene;  // the scene the gates are for, resolved against the file's
                                // folder (lexically normalised); empty = any scene
  std::uint32_t scene_line = 0;
  std::optional<double> lambda;  // the lambda the gates are for (> 0); none = any lambda
  std::uint32_t lambda_line = 0;
  std::vector<Gate> gates;
};

// Load and check a gate file. Throws dem::SceneFileError (file, line, key, reason) for an
// unreadable file, a TOML syntax error, an unknown key, a wrong type, a missing key (name,
// pointer, value, failure, quantity, reference, a tolerance), a bad tier / quantity /
// reference, a bad pointer syntax, a failure < 1, a negative or non-finite tolerance, an
// empty [[gates]] table, or two gates with the same name.
GateFile load_gate_file(const std::filesystem::path& path);

// Whether the gate file may be applied to `scene_file`: true when it names no scene, or when
// both name the same file (std::filesystem::equivalent when both exist, else the same
// normalised absolute path).
bool gate_file_applies_to(const GateFile& file, const std::filesystem::path& scene_file);
// The same as a check: throws dem::SceneFileError (the gate file, key "scene", its line)
// saying which scene the file is for, when it is not for `scene_file`.
void check_gate_scene(const GateFile& file, const std::filesystem::path& scene_file);
// Throws dem::SceneFileError (the gate file, key "lambda", its line) when the file names a
// lambda and `lambda` (the run's cliff.lambda, after --lambda / --set) differs from it by more
// than 1e-9 relative: a physics gate's tolerances are measured at one lambda.
void check_gate_lambda(const GateFile& file, double lambda);

// One gate's result. value / reference / error / tolerance are absent when not computed.
struct GateOutcome {
  std::string file;  // the gate file's path
  GateTier tier = GateTier::physics;
  std::string name;
  bool passed = false;
  bool skipped = false;  // absent, and not required: passed without a comparison
  std::optional<double> value;      // the DEM's figure (physics) or the report's (regression)
  std::optional<double> reference;  // LA's figure (physics) or the stored value (regression)
  std::optional<double> error;      // signed: relative when tolerance_rel is given, else absolute
  std::optional<double> tolerance;  // tolerance_rel when given, else tolerance_abs
  std::string error_kind;           // "relative" or "absolute" (what error and tolerance are)
  std::optional<double> tolerance_abs;  // set with error_kind "relative" when both were given
  // what was compared
  int failure = 0;          // physics: the DEM failure index
  std::string quantity;     // physics: e.g. "c_over_gammaH"
  std::string against;      // physics: "la" or "la_on_dem_profile"
  std::string pointer;      // regression
  std::string message;      // e.g. "failure 1 c/(gamma H): DEM 0.0896 against LA 0.1377:
                            // -34.9 % (tolerance 40 %)"
};

// Evaluate every gate of `file` on a report.json, in file order.
std::vector<GateOutcome> evaluate_gates(const GateFile& file, const nlohmann::json& report);

bool all_passed(const std::vector<GateOutcome>& outcomes);
// One line for the terminal: "7 gates: 5 passed, 1 failed, 1 skipped" ("no gates" when empty).
std::string gates_summary(const std::vector<GateOutcome>& outcomes);

// The report's "gates" entries: {file, tier, name, passed, skipped, value, reference, error,
// tolerance, error_kind, [tolerance_abs], message, and failure / quantity / against
// (physics) or pointer (regression)}; absent figures are left out.
nlohmann::json to_json(const GateOutcome& outcome);
nlohmann::json gates_to_json(const std::vector<GateOutcome>& outcomes);

// JUnit XML: <testsuites name=suite_name> holding one <testsuite> per gate file and tier,
// one <testcase name=gate classname="<file stem>.<tier>"> per gate (the stem alone when it
// already ends in ".<tier>"), a <failure message=...> with the figures for a failed gate and
// <skipped message=...> for a skipped one. Text is XML-escaped (& < > " ') and characters XML
// 1.0 cannot hold are replaced by '?'. time_s is the whole run's time (on <testsuites>).
std::string junit_xml(const std::vector<GateOutcome>& outcomes, const std::string& suite_name, double time_s);
// junit_xml written atomically (dem::write_text_atomically).
void write_junit(const std::filesystem::path& path, const std::vector<GateOutcome>& outcomes,
                 const std::string& suite_name, double time_s);

// Refresh of a regression tier: the file's text with each gate's `value` number replaced by
// the report's figure at its pointer (shortest round-trip decimal); everything else of the
// text (comments, layout, tolerances) is kept byte for byte. `changes` lists "name: old ->
// new" for each value that changed (old as written in the file); `missing` lists the gates
// whose pointer gave no number (their value is kept). Throws std::invalid_argument for a
// physics tier file.
struct GateRefresh {
  std::string text;
  std::vector<std::string> changes;
  std::vector<std::string> missing;
};
GateRefresh refresh_regression(const GateFile& file, const nlohmann::json& report);

}  // namespace demla::compare
