#pragma once
// The project's number formatter: one way to print a double in files, keys and messages, and
// one way to print it for people (tables, progress, summaries). NaN prints as "nan" (no sign),
// the infinities as "inf" and "-inf", in both.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace demla::text {

// The shortest decimal text that reads back to the same double (std::to_chars): "0.1", "2650",
// "-0", "5e+07", "1e-05". For data files, command-line overrides and values echoed in messages.
inline std::string number(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// v rounded to `digits` significant digits (1 to 17), as printf's "%.<digits>g"; the default is
// printf's "%g": "0.123457", "1e+06", "12". For tables and lines read by people.
inline std::string significant(double v, int digits = 6) {
  if (std::isnan(v)) return "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace demla::text
