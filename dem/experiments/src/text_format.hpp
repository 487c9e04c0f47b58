#pragma once
// Internal to demla::experiments: printf-style formatting into a std::string, for the tables
// and figure scripts of the calibration and its studies.
#include <string>

namespace demla::dem::text {

std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace demla::dem::text
