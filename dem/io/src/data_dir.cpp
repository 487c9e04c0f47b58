// The project's data folder (data_dir.hpp): the environment, the installed
// program's share/demla, this build's source tree, then the install prefix.
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <system_error>

#include "demla/dem/data_dir.hpp"

namespace demla::dem {

namespace {

namespace fs = std::filesystem;

fs::path calibration_in(const fs::path& dir) { return dir / "calibration" / "demla.txt"; }

bool holds_data(const fs::path& dir) {
  std::error_code ec;
  return !dir.empty() && fs::exists(calibration_in(dir), ec);
}

// The running program's folder (Linux: /proc/self/exe), empty when unknown.
fs::path program_dir() {
  std::array<char, 4096> buf{};
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return {};
  return fs::path(std::string(buf.data(), static_cast<std::size_t>(n))).parent_path();
}

}  // namespace

std::vector<fs::path> project_data_dir_candidates() {
  std::vector<fs::path> out;
  if (const char* env = std::getenv("DEMLA_DATA_DIR"); env != nullptr && *env != '\0') {
    out.emplace_back(env);
    return out;  // set: the only place looked at
  }
  if (const fs::path exe = program_dir(); !exe.empty()) out.push_back((exe / ".." / "share" / "demla").lexically_normal());
#ifdef DEMLA_DATA_SOURCE_DIR
  out.emplace_back(DEMLA_DATA_SOURCE_DIR);  // a program of the build tree: its own sources' data
#endif
#ifdef DEMLA_DATA_INSTALL_DIR
  out.emplace_back(DEMLA_DATA_INSTALL_DIR);
#endif
  return out;
}

fs::path project_data_dir() {
  for (const fs::path& d : project_data_dir_candidates()) {
    if (holds_data(d)) return d;
  }
  return {};
}

fs::path project_calibration_file() {
  const fs::path dir = project_data_dir();
  return dir.empty() ? fs::path() : calibration_in(dir);
}

}  // namespace demla::dem
