#pragma once
// Helpers for the validate() methods: one message format, "<field> = <value>: must be <range>".
#include <stdexcept>
#include <string>

#include "demla/text/number.hpp"

namespace demla::la::detail {

[[noreturn]] inline void throw_invalid(const std::string& field, double value, const std::string& range) {
  throw std::invalid_argument(field + " = " + text::significant(value) + ": must be " + range);
}

}  // namespace demla::la::detail
