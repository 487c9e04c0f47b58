#pragma once
// Scene files (TOML): load a Scene, refusing bad input at load time with the file, the key,
// its line and the reason; write a Scene back to TOML so that a run's scene can be saved
// and read again to the identical Scene (every double bit for bit).
//
// Keys carry their unit when it is not SI (docs/design.md, "Conventions"): each physical key
// accepts a few unit suffixes, e.g. `stiffness_kN_per_m`, `r_min_mm`, `cohesion_kN`,
// `target_stress_kPa`, and is converted to SI on load. The writer always writes SI keys.
// The file format is described in data/scenes/README.md.
//
// toml++ is included by scene_toml.cpp only.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "demla/dem/scene.hpp"

namespace demla::dem {

// A scene file that cannot be used. what() reads "<file>:<line>:<column>: key '<key>':
// <reason>" (the position is left out when unknown; the key when the file itself is bad).
struct SceneFileError : std::runtime_error {
  SceneFileError(std::string file, std::string key, std::uint32_t line, std::uint32_t column,
                 const std::string& reason);
  std::string file;
  std::string key;         // dotted TOML key, e.g. "particles.generate.r_min_mm"; may be empty
  std::uint32_t line = 0;  // 1-based; 0 = unknown
  std::uint32_t column = 0;
  std::string reason;
};

// A message "scene field 'F': reason" about a scene loaded from `path` (validate(), make_state():
// a dt_s above the critical time step, found once the discs exist) as the refusal of the key
// F was read from: "<path>:<line>:<column>: key '<key>': reason". A message naming no field
// of the file keeps its text: "<path>: <message>". Reads the file again; throws nothing.
SceneFileError scene_field_error(const std::filesystem::path& path, const std::string& message);

// Load and validate a scene file. Relative paths inside it (a particle file) are taken
// relative to the scene file's folder. Throws SceneFileError; writes nothing.
Scene load_scene(const std::filesystem::path& path);

// The same from TOML text; `source_name` names it in messages, `base_dir` resolves
// relative paths.
Scene parse_scene(std::string_view toml_text, const std::string& source_name,
                  const std::filesystem::path& base_dir = {});

// The scene as TOML text (SI keys, shortest round-trip decimal doubles). Loading it gives
// back an identical Scene. Throws std::invalid_argument for a value TOML cannot hold (a
// seed >= 2^63).
std::string scene_to_toml(const Scene& scene);

// Write scene_to_toml(scene) to `path` atomically (<path>.tmp, then rename).
void save_scene(const std::filesystem::path& path, const Scene& scene);

// Every scene field as a (dotted key, value) pair, keys as in scene_to_toml (e.g.
// "material.k_normal_N_per_m", "walls[1].servo.target_stress_Pa"). The per-disc arrays of
// explicit particles are left out (they are not attribute-sized). Used for the HDF5 scene
// attributes.
using SceneValue = std::variant<double, std::int64_t, bool, std::string, std::vector<double>,
                                std::vector<std::string>>;
struct SceneField {
  std::string key;
  SceneValue value;
};
std::vector<SceneField> flatten_scene(const Scene& scene);

// The project's data folder (scenes/, gates/, calibration/): $DEMLA_DATA_DIR when set (then
// only it); else <program folder>/../share/demla (an installed demla); else this build's
// source data/; else the install prefix's share/demla. The first that holds
// calibration/demla.txt; empty when none does. The candidates, in that order, for messages.
std::filesystem::path project_data_dir();
std::vector<std::filesystem::path> project_data_dir_candidates();

// Text helpers shared by the I/O code.
// Shortest decimal text that reads back to the same double ("0.1", "5e+07"), always with a
// '.' or an exponent so that TOML reads it as a float.
std::string format_double(double v);
// The names among `candidates` nearest to a mistyped `word`, for a "did you mean" hint: within
// a third of the word's length in edits (at least 2; insertions, deletions, substitutions,
// adjacent swaps), or beginning with the word (3 letters or more), or with the same last
// dotted part ("cliff.tolerance_rel" -> "weathering.tolerance_rel"). The nearest, and those as
// near, in the candidates' order, at most `max`; empty when none is near.
std::vector<std::string> nearest_names(std::string_view word, const std::vector<std::string>& candidates,
                                       std::size_t max = 3);
// "did you mean 'a'?", "did you mean 'a' or 'b'?", "did you mean 'a', 'b' or 'c'?"; each
// name between `open` and `close`; empty for no names.
std::string did_you_mean(const std::vector<std::string>& names, std::string_view open = "'",
                         std::string_view close = "'");
// Write a text file atomically: <path>.tmp, then rename; the .tmp is removed on failure.
void write_text_atomically(const std::filesystem::path& path, std::string_view text);

// A small TOML file read as flat entries, for the config files of other commands (`demla
// bound --scene`), so that toml++ stays inside scene_toml.cpp. Tables are flattened to
// dotted keys ("slope.phi_deg"); an array of scalars becomes one entry per element
// ("phi_deg[0]", ...). Throws SceneFileError (file, line, column) on a syntax error, an
// unreadable file or a date/time value.
struct TomlEntry {
  std::string key;
  std::variant<double, std::int64_t, bool, std::string> value;
  std::uint32_t line = 0;
  std::uint32_t column = 0;
};
std::vector<TomlEntry> read_toml_entries(const std::filesystem::path& path);

}  // namespace demla::dem
