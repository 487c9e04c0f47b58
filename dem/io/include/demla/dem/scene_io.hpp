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
// Read in toml_reader.cpp (the only file including toml++), written in scene_writer.cpp. Also
// included here, for the callers of these files: text_files.hpp (atomic writes, "did you mean")
// and data_dir.hpp (the project's data folder).
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "demla/dem/data_dir.hpp"
#include "demla/dem/scene.hpp"
#include "demla/dem/text_files.hpp"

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
// relative to the scene file's folder. Throws SceneFileError; writes nothing. Keys read under
// a name this version renamed (bonds.cohesion_N is bonds.c_mu_N_per_m) add a note
// "FILE:LINE:COL: key 'old' is now 'new' ..." to `notes` when given.
Scene load_scene(const std::filesystem::path& path, std::vector<std::string>* notes = nullptr);

// The same from TOML text; `source_name` names it in messages, `base_dir` resolves
// relative paths.
Scene parse_scene(std::string_view toml_text, const std::string& source_name,
                  const std::filesystem::path& base_dir = {}, std::vector<std::string>* notes = nullptr);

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

// A double as TOML float text: text::number's shortest round-trip text with a '.' added when it
// has neither '.' nor exponent ("2650.0", "0.1", "5e+07"), so that TOML reads it as a float.
std::string format_double(double v);

// A small TOML file read as flat entries, for the config files of other commands (cliff files,
// gates, `demla bound --scene`): the scene reader's parse and error form. Tables are flattened to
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
