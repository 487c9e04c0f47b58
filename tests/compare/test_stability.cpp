// The stability suite (compare/src/stability.cpp): every LA case runs clean or stops with a
// named reason, none fails or hangs; the non-finite detector.
#include <gtest/gtest.h>

#include <limits>

#include <nlohmann/json.hpp>

#include "demla/compare/stability.hpp"

namespace {

using namespace demla::compare;
using nlohmann::json;

TEST(Stability, LaCasesRunCleanOrStopWithAReason) {
  const json rows = stability_la_cases();
  ASSERT_EQ(rows.size(), 4u);
  for (const json& r : rows) {
    const std::string s = r["status"];
    EXPECT_TRUE(s == "clean" || s == "stopped") << r.dump();
    EXPECT_FALSE(r["reason"].get<std::string>().empty()) << r.dump();
    EXPECT_LT(r["wall_time_s"].get<double>(), 60.0) << r.dump();
  }
  // phi = 0 gives Taylor's vertical cut near gamma H / c = 3.83 (c/(gamma H) = 0.261).
  EXPECT_NE(rows[0]["detail"].get<std::string>().find("first c/(gamma H) = 0.26"), std::string::npos) << rows[0].dump();
}

TEST(Stability, NonFiniteNumbersAreFoundAnywhere) {
  EXPECT_FALSE(has_non_finite(json{{"a", 1.0}, {"b", {1, 2.5}}}));
  EXPECT_TRUE(has_non_finite(json{{"a", {{"b", {1.0, std::numeric_limits<double>::infinity()}}}}}));
  EXPECT_TRUE(has_non_finite(json(std::nan(""))));
}

}  // namespace
