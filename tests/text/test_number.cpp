// The number formatter (demla/text/number.hpp): shortest round-trip text and significant digits.
#include "demla/text/number.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>

namespace {

using demla::text::number;
using demla::text::significant;

double parse(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

// Significant digits of a decimal text: its digits without the sign, the exponent and the
// leading and trailing zeros.
int digit_count(const std::string& s) {
  std::string d;
  for (const char c : s.substr(0, s.find('e'))) {
    if (c >= '0' && c <= '9') d += c;
  }
  const auto first = d.find_first_not_of('0');
  if (first == std::string::npos) return 1;
  d = d.substr(first);
  return static_cast<int>(d.find_last_not_of('0') + 1);
}

TEST(TextNumber, ReadsBackToTheSameBitsWithTheFewestDigits) {
  std::mt19937_64 rng(12345);
  for (int k = 0; k < 20000; ++k) {
    const double v = std::bit_cast<double>(rng());
    if (!std::isfinite(v)) continue;
    const std::string s = number(v);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(parse(s)), std::bit_cast<std::uint64_t>(v)) << s;
    // One digit fewer (printf's own rounding, an independent path) does not read back. A whole
    // number whose plain digits are shorter than its exponent form prints them all (exactly).
    const int n = digit_count(s);
    if (n > 1 && s.find_first_of(".e") != std::string::npos) {
      char shorter[64];
      std::snprintf(shorter, sizeof shorter, "%.*e", n - 2, v);
      EXPECT_NE(parse(shorter), v) << s << " vs " << shorter;
    }
  }
}

TEST(TextNumber, PrintsTheUsualValuesAsTyped) {
  EXPECT_EQ(number(0.1), "0.1");
  EXPECT_EQ(number(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(number(2650.0), "2650");
  EXPECT_EQ(number(-1.5), "-1.5");
  EXPECT_EQ(number(5e7), "5e+07");
  EXPECT_EQ(number(1e-5), "1e-05");
  EXPECT_EQ(number(0.0), "0");
  EXPECT_EQ(number(-0.0), "-0");
  EXPECT_EQ(number(std::numeric_limits<double>::denorm_min()), "5e-324");
  EXPECT_EQ(number(0x1p60), "1152921504606846976");  // plain digits when shorter than 1.152921504606847e+18
}

TEST(TextNumber, NotANumberAndInfinitiesHaveOneSpelling) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(number(inf), "inf");
  EXPECT_EQ(number(-inf), "-inf");
  EXPECT_EQ(number(nan), "nan");
  EXPECT_EQ(number(-nan), "nan");
  EXPECT_EQ(significant(inf), "inf");
  EXPECT_EQ(significant(-inf, 3), "-inf");
  EXPECT_EQ(significant(-nan, 3), "nan");
}

TEST(TextNumber, SignificantRoundsToTheGivenDigits) {
  EXPECT_EQ(significant(0.123456789), "0.123457");  // printf's %g: 6 digits
  EXPECT_EQ(significant(0.123456789, 3), "0.123");
  EXPECT_EQ(significant(2650.0, 3), "2.65e+03");
  EXPECT_EQ(significant(1e6), "1e+06");
  EXPECT_EQ(significant(12.0), "12");
  EXPECT_EQ(significant(0.1 + 0.2, 17), "0.30000000000000004");
  EXPECT_EQ(significant(0.1, 17), "0.10000000000000001");
  EXPECT_EQ(significant(-0.000123456, 2), "-0.00012");
}

}  // namespace
