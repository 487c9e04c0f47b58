// A scene's particle file (particle_files.hpp): CSV read here, HDF5 through the h5 wrapper.
#include "particle_files.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <system_error>

#include "demla/dem/scene_io.hpp"
#include "h5.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

void load_particles_csv(const fs::path& file, ParticleInit& p, const std::string& scene_file,
                        const std::string& scene_key) {
  std::ifstream in(file);
  const std::string name = file.string();
  if (!in) throw SceneFileError(scene_file, scene_key, 0, 0, "cannot open particle file '" + name + "'");
  std::string line;
  std::vector<std::string> columns;
  std::uint32_t lineno = 0;
  auto fail = [&](std::uint32_t ln, const std::string& col, const std::string& reason) -> void {
    throw SceneFileError(name, col, ln, 1, reason + " (particle file of " + scene_file + ", " + scene_key + ")");
  };
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
      if (c == ',') {
        out.push_back(cur);
        cur.clear();
      } else if (c != ' ' && c != '\t' && c != '\r') {
        cur += c;
      }
    }
    out.push_back(cur);
    return out;
  };
  const std::set<std::string> known{"x_m", "y_m", "radius_m", "vx_m_per_s", "vy_m_per_s", "fixed"};
  std::vector<std::vector<double>*> target;
  while (std::getline(in, line)) {
    ++lineno;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    if (columns.empty()) {
      columns = split(line);
      for (const auto& c : columns) {
        if (known.count(c) == 0) fail(lineno, c, "unknown column (allowed: fixed, radius_m, vx_m_per_s, vy_m_per_s, x_m, y_m)");
        if (std::count(columns.begin(), columns.end(), c) > 1) fail(lineno, c, "column given twice");
      }
      for (const char* req : {"x_m", "y_m", "radius_m"}) {
        if (std::find(columns.begin(), columns.end(), req) == columns.end()) {
          fail(lineno, req, "missing column (the header must name x_m, y_m and radius_m)");
        }
      }
      continue;
    }
    const auto cells = split(line);
    if (cells.size() != columns.size()) {
      fail(lineno, "", "row has " + std::to_string(cells.size()) + " values, the header names " +
                           std::to_string(columns.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0;
      const char* b = cells[c].data();
      const char* e = b + cells[c].size();
      const auto res = std::from_chars(b, e, v);
      if (res.ec != std::errc() || res.ptr != e || !std::isfinite(v)) {
        fail(lineno, columns[c], "'" + cells[c] + "' is not a finite number");
      }
      const std::string& col = columns[c];
      if (col == "x_m") p.x_m.push_back(v);
      else if (col == "y_m") p.y_m.push_back(v);
      else if (col == "radius_m") {
        if (!(v > 0)) fail(lineno, col, "radius must be > 0, got " + cells[c]);
        p.radius_m.push_back(v);
      } else if (col == "vx_m_per_s") p.vx_m_per_s.push_back(v);
      else if (col == "vy_m_per_s") p.vy_m_per_s.push_back(v);
      else if (col == "fixed") {
        if (v != 0 && v != 1) fail(lineno, col, "must be 0 or 1, got " + cells[c]);
        p.fixed.push_back(static_cast<std::uint8_t>(v));
      }
    }
  }
  if (columns.empty()) fail(lineno, "", "no header line (expected e.g. 'x_m,y_m,radius_m')");
  if (p.x_m.empty()) fail(lineno, "", "no particle rows");
}

void load_particles_h5(const fs::path& file, const std::string& group_name, ParticleInit& p,
                       const std::string& scene_file,
                        const std::string& scene_key) {
  try {
    h5::File f = h5::File::open(file);
    h5::Group g = group_name.empty() || group_name == "/" ? h5::Group(std::move(f)) : f.open_group(group_name);
    auto column = [&](const char* name, const char* pair, std::size_t col, std::vector<double>& out, bool required) {
      if (g.contains(name)) {
        out = g.read_vector<double>(name);
      } else if (pair != nullptr && g.contains(pair)) {
        const auto a = g.read<double>(pair);
        if (a.dims.size() != 2 || a.dims[1] != 2) {
          throw SceneFileError(file.string(), pair, 0, 0, "must be an N x 2 array");
        }
        out.resize(a.rows());
        for (std::size_t k = 0; k < out.size(); ++k) out[k] = a.data[2 * k + col];
      } else if (required) {
        throw SceneFileError(file.string(), g.path(), 0, 0,
                             std::string("no dataset '") + name + "'" + (pair ? std::string(" or '") + pair + "'" : "") +
                                 " (particle file of " + scene_file + ", " + scene_key + ")");
      }
    };
    column("x_m", "position_m", 0, p.x_m, true);
    column("y_m", "position_m", 1, p.y_m, true);
    column("radius_m", nullptr, 0, p.radius_m, true);
    column("vx_m_per_s", "velocity_m_per_s", 0, p.vx_m_per_s, false);
    column("vy_m_per_s", "velocity_m_per_s", 1, p.vy_m_per_s, false);
    if (g.contains("fixed")) p.fixed = g.read_vector<std::uint8_t>("fixed");
  } catch (const h5::Error& e) {
    throw SceneFileError(scene_file, scene_key, 0, 0, std::string("cannot read the particle file: ") + e.what());
  }
}

}  // namespace demla::dem
