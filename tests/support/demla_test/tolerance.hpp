#pragma once
// Tolerance helpers shared by every test suite: relative and absolute comparisons that
// print both values and the measured error when they fail.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

namespace demla::test {

// |actual - expected| <= rel * |expected|, with a readable failure message.
inline ::testing::AssertionResult rel_near(double actual, double expected, double rel) {
  const double err = std::abs(actual - expected);
  if (std::isfinite(actual) && err <= rel * std::abs(expected)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "actual " << actual << " vs expected " << expected << ": relative error "
         << (expected != 0.0 ? err / std::abs(expected) : err) << " > " << rel;
}

// Path of a file under the repository's data/ folder.
inline std::filesystem::path data_path(const std::string& relative) {
  return std::filesystem::path(DEMLA_SOURCE_DIR) / "data" / relative;
}

}  // namespace demla::test

#define EXPECT_REL_NEAR(actual, expected, rel) \
  EXPECT_TRUE(::demla::test::rel_near((actual), (expected), (rel)))
#define ASSERT_REL_NEAR(actual, expected, rel) \
  ASSERT_TRUE(::demla::test::rel_near((actual), (expected), (rel)))
