#pragma once
// Helpers for the validate() methods: one message format, "<field> = <value>: must be <range>".
#include <cstdio>
#include <stdexcept>
#include <string>

namespace demla::la::detail {

inline std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

[[noreturn]] inline void throw_invalid(const std::string& field, double value, const std::string& range) {
  throw std::invalid_argument(field + " = " + format_number(value) + ": must be " + range);
}

}  // namespace demla::la::detail
