#pragma once
// printf-style formatting into a std::string, for tables, summaries and figure scripts people
// read (fixed decimals, widths). A double meant to be read back goes through text::number.
#include <cstdarg>
#include <cstdio>
#include <string>

namespace demla::text {

__attribute__((format(printf, 1, 2))) inline std::string format(const char* f, ...) {
  va_list ap, ap2;
  va_start(ap, f);
  va_copy(ap2, ap);
  const int n = std::vsnprintf(nullptr, 0, f, ap);
  va_end(ap);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, f, ap2);
  va_end(ap2);
  return out;
}

}  // namespace demla::text
