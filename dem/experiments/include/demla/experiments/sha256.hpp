#pragma once
// SHA-256 (FIPS 180-4) of a text as 64 hex digits, as sha256sum prints it: the identity of a
// scene or of a run's settings in records and keys.
#include <string>
#include <string_view>

namespace demla::dem {

std::string sha256_hex(std::string_view bytes);

}  // namespace demla::dem
