#pragma once
// Whether a call is refused with std::invalid_argument whose message holds every fragment
// (the scene field it names, the range, the advice).
#include <gtest/gtest.h>

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace demla::test {

template <class Call>
::testing::AssertionResult refused_with(Call&& call, std::initializer_list<const char*> fragments) {
  try {
    call();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* f : fragments) {
      if (msg.find(f) == std::string::npos) {
        return ::testing::AssertionFailure() << "message '" << msg << "' lacks '" << f << "'";
      }
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "the call was not refused";
}

}  // namespace demla::test
