// Progress lines of long commands (progress.hpp): durations, ETAs, counts.
#include "demla/compare/progress.hpp"

#include <cmath>
#include <cstdio>

namespace demla::compare {

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) return "?";
  const long long s = std::llround(seconds);
  char buf[48];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%lld s", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof buf, "%lld min %02lld s", s / 60, s % 60);
  } else {
    const long long m = (s + 30) / 60;  // to the minute
    std::snprintf(buf, sizeof buf, "%lld h %02lld min", m / 60, m % 60);
  }
  return buf;
}

std::string eta_text(const std::optional<double>& seconds) {
  return seconds ? "ETA " + format_duration(*seconds) : std::string("ETA unknown");
}

std::string counted(std::size_t n, std::string_view singular, std::string_view plural) {
  if (n == 1) return "1 " + std::string(singular);
  return std::to_string(n) + " " + (plural.empty() ? std::string(singular) + "s" : std::string(plural));
}

}  // namespace demla::compare
