#pragma once
// A fresh, empty directory per test under the build tree: test_scratch/<group>/<name>.
#include <filesystem>
#include <string>

namespace demla::test {

inline std::filesystem::path scratch_dir(const std::string& group, const std::string& name) {
  std::filesystem::path dir = std::filesystem::path(DEMLA_BINARY_DIR) / "test_scratch" / group / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace demla::test
