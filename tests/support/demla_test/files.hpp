#pragma once
// A whole file's bytes as a string (empty when it cannot be read): the tests' one reader.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace demla::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace demla::test
