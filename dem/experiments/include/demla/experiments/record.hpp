#pragma once
// The records the experiments write (the biaxial test's, the calibration's): one JSON object
// each, with one writer and one reader beside its type (biaxial_record.hpp,
// calibration_record.hpp). Conventions shared by them:
//   - "schema": "demla.<experiment>/<version>". A reader takes its own version and a record
//     without the key (written before the key existed: the same keys); any other is refused
//     naming it.
//   - a number that is not finite is written null (JSON has no infinity); read back as NaN,
//     or as -inf / +inf for the ends of an interval and for upper brackets.
//   - a reader wants every key of its version and names the first missing or mistyped one.
#include <stdexcept>

namespace demla::dem {

// A text that is not a record of the expected kind or version; the message names the source
// (a file) and the key or the schema.
struct RecordError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

}  // namespace demla::dem
