#include "record_json.hpp"

#include <fstream>
#include <limits>
#include <sstream>

namespace demla::dem::record_json {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

std::string read_file(const std::filesystem::path& file, const std::string& kind) {
  std::ifstream in(file);
  if (!in) throw RecordError("cannot read " + file.string() + " (a " + kind + ")");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json parse_record(const std::string& text, const std::string& source, const std::string& kind, const char* command,
                  const char* schema) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw RecordError(source + ": not a " + kind + " (not JSON: " + e.what() + ")");
  }
  const Fields top(j, source, kind);
  if (top.text("command") != command)
    throw RecordError(source + ": not a " + kind + ": key 'command' is '" + top.text("command") + "', not '" + command +
                      "'");
  if (top.has("schema") && top.text("schema") != schema)
    throw RecordError(source + ": a " + kind + " of schema '" + top.text("schema") + "'; this demla reads '" + schema +
                      "' (and records without a schema key, written before it)");
  return j;
}

Fields::Fields(const json& object, const std::string& source, const std::string& kind, const std::string& path)
    : j_(object), source_(source), kind_(kind), path_(path) {
  if (!j_.is_object())
    throw RecordError(source_ + ": not a " + kind_ + (path_.empty() ? ": not a JSON object" : ": key '" + path_ + "' is not an object"));
}

std::string Fields::key_path(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

void Fields::fail(const char* key, const std::string& what) const {
  throw RecordError(source_ + ": not a " + kind_ + ": key '" + key_path(key) + "' " + what);
}

bool Fields::has(const char* key) const { return j_.contains(key); }

const json& Fields::at(const char* key) const {
  const auto it = j_.find(key);
  if (it == j_.end()) fail(key, "missing");
  return *it;
}

Fields Fields::object(const char* key) const { return Fields(at(key), source_, kind_, key_path(key)); }

std::vector<Fields> Fields::objects(const char* key) const {
  const json& a = at(key);
  if (!a.is_array()) fail(key, "is not an array");
  std::vector<Fields> out;
  for (std::size_t k = 0; k < a.size(); ++k)
    out.emplace_back(a[k], source_, kind_, key_path(key) + "[" + std::to_string(k) + "]");
  return out;
}

double Fields::number(const char* key) const {
  const json& v = at(key);
  if (v.is_null()) return kNaN;
  if (!v.is_number()) fail(key, "is not a number");
  return v.get<double>();
}

double Fields::number_renamed(const char* key, const char* old_key) const {
  return !has(key) && has(old_key) ? number(old_key) : number(key);
}

double Fields::upper_bound(const char* key) const {
  return at(key).is_null() ? kInf : number(key);
}

std::optional<double> Fields::number_or_null(const char* key) const {
  if (at(key).is_null()) return std::nullopt;
  return number(key);
}

std::vector<double> Fields::numbers(const char* key, double null_as) const {
  const json& a = at(key);
  if (!a.is_array()) fail(key, "is not an array");
  std::vector<double> out;
  for (const json& v : a) {
    if (!v.is_null() && !v.is_number()) fail(key, "holds something that is not a number");
    out.push_back(v.is_null() ? null_as : v.get<double>());
  }
  return out;
}

calibration::Interval Fields::interval_of(const json& v, const char* key) const {
  if (!v.is_array() || v.size() != 2) fail(key, "is not an interval [lo, hi]");
  for (const json& e : v)
    if (!e.is_null() && !e.is_number()) fail(key, "is not an interval [lo, hi] of numbers");
  return {v[0].is_null() ? -kInf : v[0].get<double>(), v[1].is_null() ? kInf : v[1].get<double>()};
}

calibration::Interval Fields::interval(const char* key) const { return interval_of(at(key), key); }

std::optional<calibration::Interval> Fields::interval_or_null(const char* key) const {
  const json& v = at(key);
  if (v.is_null()) return std::nullopt;
  return interval_of(v, key);
}

bool Fields::boolean(const char* key) const {
  const json& v = at(key);
  if (!v.is_boolean()) fail(key, "is not true or false");
  return v.get<bool>();
}

std::string Fields::text(const char* key) const {
  const json& v = at(key);
  if (!v.is_string()) fail(key, "is not a string");
  return v.get<std::string>();
}

std::uint64_t Fields::count(const char* key) const {
  const json& v = at(key);
  if (!v.is_number_integer() || (v.is_number_integer() && !v.is_number_unsigned() && v.get<std::int64_t>() < 0))
    fail(key, "is not a count (an integer >= 0)");
  return v.get<std::uint64_t>();
}

std::int64_t Fields::integer(const char* key) const {
  const json& v = at(key);
  if (!v.is_number_integer()) fail(key, "is not an integer");
  return v.get<std::int64_t>();
}

}  // namespace demla::dem::record_json
