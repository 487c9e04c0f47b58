#pragma once
// The ranges an input must lie in, as the messages phrase them: the command line's validators
// (compare/app/cli_util.cpp) and the Python module (python/src/core.cpp) say the same words.
#include <cmath>
#include <cstdint>
#include <string>

#include "demla/text/number.hpp"

namespace demla::text {

// "> 0" / ">= 0" when unbounded above (hi infinite), else "in (lo, hi]" (open ends in round brackets).
inline std::string finite_range(double lo, bool lo_open, double hi, bool hi_open) {
  if (std::isinf(hi)) return std::string(lo_open ? "> " : ">= ") + significant(lo);
  return std::string("in ") + (lo_open ? "(" : "[") + significant(lo) + ", " + significant(hi) + (hi_open ? ")" : "]");
}

// v is finite and inside the range finite_range names.
inline bool in_finite_range(double v, double lo, bool lo_open, double hi, bool hi_open) {
  return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
}

// ">= lo" when hi is beyond any count a person types (2^53 and up), else "in [lo, hi]".
inline std::string integer_range(std::int64_t lo, std::int64_t hi) {
  return hi >= (std::int64_t{1} << 53) ? ">= " + std::to_string(lo) : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

}  // namespace demla::text
