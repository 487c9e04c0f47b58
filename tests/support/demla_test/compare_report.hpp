#pragma once
// A synthetic report.json of `demla compare` (schema demla.compare/1) with every section, for
// the report tests; numbers are made up, chosen so that each table cell is distinct.
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace demla::test {

// A valid 2 x 2 RGB PNG (red/blue checker), as base64 text (RFC 4648); made once with Python's
// zlib and struct (chunks and CRCs checked by `file`).
inline std::string tiny_png_base64() {
  return "iVBORw0KGgoAAAANSUhEUgAAAAIAAAACCAIAAAD91JpzAAAAEUlEQVR4nGP4zwAEIOI/kAAAG/ID/VxhF44AAAAASUVORK5CYII=";
}

inline std::string base64_decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned buffer = 0;
  int bits = 0;
  for (const char ch : text) {
    if (ch == '=') break;
    const std::size_t v = alphabet.find(ch);
    if (v == std::string::npos) continue;
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out += static_cast<char>((buffer >> bits) & 0xFF);
    }
  }
  return out;
}

inline void write_file(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

// A small hand-written SVG figure.
inline std::string tiny_svg() {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"80\" viewBox=\"0 0 120 80\">"
         "<rect x=\"0\" y=\"0\" width=\"120\" height=\"80\" fill=\"#eef\"/>"
         "<circle cx=\"60\" cy=\"40\" r=\"30\" fill=\"#1f4e9e\"/></svg>\n";
}

inline nlohmann::json sample_report() {
  using nlohmann::json;
  const json mech1 = {{"centre_over_H", {0.61, 1.42}}, {"r0_over_H", 1.23}, {"theta0_rad", 0.81},
                      {"thetah_rad", 1.91}, {"tan_phi", 0.6745}};
  const json mech2 = {{"centre_over_H", {0.72, 1.51}}, {"r0_over_H", 1.34}, {"theta0_rad", 0.92},
                      {"thetah_rad", 1.82}, {"tan_phi", 0.6745}};
  return json{
      {"schema", "demla.compare/1"},
      {"demla_version", "0.1.0"},
      {"commit", "fd0cd83abc"},
      {"generated_utc", "2026-12-16T11:00:00Z"},
      {"machine", {{"host", "ci-runner"}, {"cpu", "Test CPU @ 2 GHz"}, {"cores", 2}}},
      {"threads", 1},
      {"scene",
       {{"file", "data/scenes/cliff <small> & co.toml"},
        {"name", "cliff <b>&amp; \"q\" 'a'"},
        {"sha256", "0123456789abcdef"},
        {"lambda", 400},
        {"particles", 1894},
        {"height_m", 40},
        {"unit_weight_kN_m3", 20},
        {"phi_deg", 34},
        {"beta_deg", 90},
        {"calibration", "data/calibration/demla.txt"},
        {"tan_phi_mu", 0.302}}},
      {"dem",
       {{"wall_time_s", 61.2},
        {"stop", "failures done"},
        {"erosion", "strong"},
        {"run_dir", "dem"},
        {"failures",
         {{{"index", 1},
           {"c_over_gammaH", 0.0896},
           {"c_bracket", {0.0889, 0.0896}},
           {"L_over_H", 0.378},
           {"L_onset_over_H", 0.4},
           {"moving_particles", 120},
           {"cohesion_kPa", 71.7},
           {"wall_time_s", 9.1},
           {"onset_step", 123},
           {"rest_step", 456},
           {"spiral_fit",
            {{"ok", true}, {"centre_over_H", {0.58, 1.39}}, {"r0_over_H", 1.29}, {"theta0_rad", 0.79},
             {"thetah_rad", 1.95}, {"tan_phi", 0.67}, {"rms_over_H", 0.0123}, {"points", 40}, {"message", ""}}}},
          {{"index", 2},
           {"c_over_gammaH", 0.0512},
           {"c_bracket", {0.0505, 0.0512}},
           {"L_over_H", 0.611},
           {"moving_particles", 87},
           {"cohesion_kPa", 41.0},
           {"wall_time_s", 7.7},
           {"spiral_fit", {{"ok", false}, {"points", 3}, {"message", "too few moving discs"}}}}}}}},
      {"la",
       {{"wall_time_s", 0.4},
        {"stop", "c below 1e-6"},
        {"failures",
         {{{"index", 1}, {"c_over_gammaH", 0.1377}, {"L_over_H", 0.462}, {"cascade", false}, {"mechanism", mech1}},
          {{"index", 2}, {"c_over_gammaH", 0.0701}, {"L_over_H", 0.733}, {"cascade", true}, {"mechanism", mech2}}}}}},
      {"la_on_dem_profile",
       {{"wall_time_s", 3.0},
        {"failures",
         {{{"index", 1}, {"found", true}, {"c_over_gammaH", 0.1302}, {"L_over_H", 0.451}, {"profile_points", 37},
           {"mechanism", mech1}, {"message", ""}},
          {{"index", 2}, {"found", false}, {"message", "no admissible spiral"}}}}}},
      {"pairs",
       {{{"index", 1},
         {"errors",
          {{"c_over_gammaH_vs_la", -0.3493}, {"L_over_H_vs_la", -0.1818}, {"c_over_gammaH_vs_la_on_dem_profile", -0.3118},
           {"L_over_H_vs_la_on_dem_profile", -0.1619}, {"spiral_r0_vs_la", 0.0488}}}},
        {{"index", 2}, {"errors", {{"c_over_gammaH_vs_la", -0.2696}, {"L_over_H_vs_la", -0.1664}}}}}},
      {"gates",
       {{{"file", "data/gates/small.toml"}, {"tier", "physics"}, {"name", "failure 1 c"}, {"passed", true},
         {"value", 0.0896}, {"reference", 0.1377}, {"error", -0.3493}, {"tolerance", 0.4},
         {"message", "failure 1 c/(gamma H): DEM 0.0896 against LA 0.1377: -34.9 % (tolerance 40 %)"}},
        {{"file", "data/gates/small.toml"}, {"tier", "regression"}, {"name", "failure 2 L <tight>"}, {"passed", false},
         {"value", 0.611}, {"reference", 0.6}, {"error", 0.01833}, {"tolerance", 0.01},
         {"message", "failure 2 L/H: 0.611, reference 0.6, \"1.8 %\" > 1 % <script>alert(1)</script>"}}}},
      {"figures", json::array()},
      {"ladder",
       {{"rungs",
         {{{"name", "lambda-400"}, {"lambda", 400}, {"settings", {{"bracket_tol", 0.01}}}, {"particles", 1894},
           {"wall_time_s", 61.0}, {"error_c_rel", {-0.35, -0.27}}, {"error_L_rel", {-0.18, -0.17}},
           {"error_c_first", -0.35}},
          {{"name", "lambda-200"}, {"lambda", 200}, {"particles", 7623}, {"wall_time_s", 155.0},
           {"error_c_rel", {-0.21, -0.15}}, {"error_L_rel", {-0.1, -0.08}}, {"error_c_first", -0.21}},
          {{"name", "lambda-200-slow"}, {"lambda", 200}, {"particles", 7623}, {"wall_time_s", 300.0},
           {"error_c_rel", {-0.25, -0.2}}, {"error_L_rel", {-0.12, -0.1}}, {"error_c_first", -0.25}}}}}},
      {"stability",
       {{"cases",
         {{{"side", "la"}, {"name", "phi = 0"}, {"status", "clean"}, {"reason", ""}, {"wall_time_s", 0.1},
           {"detail", "12 failures"}},
          {{"side", "dem"}, {"name", "tan(phi_mu) = 0"}, {"status", "stopped"}, {"reason", "energy, unbounded"},
           {"wall_time_s", 2.5}, {"detail", "stopped at step 900"}}}}}}};
}

}  // namespace demla::test
