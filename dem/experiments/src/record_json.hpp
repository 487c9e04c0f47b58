#pragma once
// Internal to demla::experiments: the strict reading of a record's JSON, shared by the
// readers of biaxial_record.cpp and calibration_record.cpp (conventions: record.hpp). Every
// refusal is a RecordError "SOURCE: not a <kind>: key 'a.b' missing" (or "is not a number",
// ...), the key given by its path from the record's top.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "demla/experiments/calibration.hpp"
#include "demla/experiments/record.hpp"

namespace demla::dem::record_json {

using nlohmann::json;

// The text of a record file; RecordError naming it when it cannot be read.
std::string read_file(const std::filesystem::path& file, const std::string& kind);

// The text as the JSON object of a record: a syntax error, a "command" other than `command`
// or a "schema" other than `schema` (when present) is a RecordError naming the source.
json parse_record(const std::string& text, const std::string& source, const std::string& kind, const char* command,
                  const char* schema);

// The keys of one JSON object of a record.
class Fields {
 public:
  // `object` must be a JSON object (else RecordError naming `path`, or the record at the top).
  Fields(const json& object, const std::string& source, const std::string& kind, const std::string& path = {});

  bool has(const char* key) const;
  const json& at(const char* key) const;  // present (any type)
  Fields object(const char* key) const;
  std::vector<Fields> objects(const char* key) const;  // an array of objects

  double number(const char* key) const;        // a number; null = not finite (NaN)
  // A number under `key`, else under the name `old_key` it had before (records of the earlier
  // version stay readable); missing under both names the new one.
  double number_renamed(const char* key, const char* old_key) const;
  double upper_bound(const char* key) const;   // a number; null = +infinity
  std::optional<double> number_or_null(const char* key) const;  // null = absent (not computed)
  std::vector<double> numbers(const char* key, double null_as) const;  // an array of numbers
  calibration::Interval interval(const char* key) const;  // [lo, hi]; null lo = -inf, null hi = +inf
  std::optional<calibration::Interval> interval_or_null(const char* key) const;
  bool boolean(const char* key) const;
  std::string text(const char* key) const;
  std::uint64_t count(const char* key) const;  // a non-negative integer
  std::int64_t integer(const char* key) const;

 private:
  [[noreturn]] void fail(const char* key, const std::string& what) const;
  std::string key_path(const char* key) const;
  calibration::Interval interval_of(const json& v, const char* key) const;

  const json& j_;
  std::string source_, kind_, path_;
};

}  // namespace demla::dem::record_json
