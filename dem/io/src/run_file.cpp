// summarize_run_file / export_series_csv (run_file.hpp), over the h5 wrapper (h5.hpp).
#include "demla/dem/run_file.hpp"

#include <algorithm>
#include <ostream>
#include <stdexcept>

#include "demla/text/number.hpp"
#include "h5.hpp"

namespace demla::dem {

namespace fs = std::filesystem;

namespace {

// One series column as text, whatever its stored type.
struct Column {
  std::string name;
  std::vector<std::string> cells;  // rows
};

template <class T>
std::vector<std::string> as_text(const h5::Array<T>& a, std::size_t col, std::size_t cols) {
  std::vector<std::string> out;
  out.reserve(static_cast<std::size_t>(a.rows()));
  for (std::size_t r = 0; r < a.rows(); ++r) {
    const T v = a.data[r * cols + col];
    if constexpr (std::is_floating_point_v<T>) out.push_back(text::number(static_cast<double>(v)));
    else out.push_back(std::to_string(v));
  }
  return out;
}

std::vector<Column> read_series(const h5::File& f) {
  std::vector<Column> cols;
  if (!f.contains("series")) return cols;
  const h5::Group s = f.open_group("series");
  // Wall names from the scene attributes (walls[k].name), for the wall-stress columns.
  std::vector<std::string> wall_names;
  if (f.contains("scene")) {
    const h5::Group sc = f.open_group("scene");
    for (std::size_t k = 0;; ++k) {
      const std::string key = "walls[" + std::to_string(k) + "].name";
      if (!sc.has_attr(key)) break;
      const std::string n = sc.attr_string(key);
      wall_names.push_back(n.empty() ? std::to_string(k) : n);
    }
  }
  std::vector<std::string> names = s.members();
  // step and time first, then the others by name.
  std::stable_sort(names.begin(), names.end(), [](const std::string& a, const std::string& b) {
    auto rank = [](const std::string& n) { return n == "step" ? 0 : n == "time_s" ? 1 : 2; };
    return rank(a) < rank(b);
  });
  for (const std::string& n : names) {
    const h5::Dataset d = s.open_dataset(n);
    const h5::Dims dims = d.dims();
    const std::size_t ncols = dims.size() < 2 ? 1 : static_cast<std::size_t>(dims[1]);
    for (std::size_t c = 0; c < ncols; ++c) {
      Column col;
      col.name = ncols == 1 && dims.size() < 2
                     ? n
                     : n + "[" + (c < wall_names.size() ? wall_names[c] : std::to_string(c)) + "]";
      switch (d.type()) {
        case h5::Type::f64: col.cells = as_text(d.read<double>(), c, ncols); break;
        case h5::Type::u64: col.cells = as_text(d.read<std::uint64_t>(), c, ncols); break;
        case h5::Type::i64: col.cells = as_text(d.read<std::int64_t>(), c, ncols); break;
        case h5::Type::u32: col.cells = as_text(d.read<std::uint32_t>(), c, ncols); break;
        case h5::Type::i32: col.cells = as_text(d.read<std::int32_t>(), c, ncols); break;
        default: throw std::runtime_error(f.file_name() + ": /series/" + n + ": unexpected element type");
      }
      cols.push_back(std::move(col));
    }
  }
  return cols;
}

std::vector<std::uint64_t> steps_of(const h5::File& f, const char* group) {
  std::vector<std::uint64_t> out;
  if (!f.contains(group)) return out;
  for (const std::string& n : f.open_group(group).members()) {
    try {
      out.push_back(std::stoull(n));
    } catch (const std::exception&) {
      // not a step-named member: left out
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string attr_text(const h5::Object& o, const std::string& name) {
  try {
    return o.attr_string(name);
  } catch (const h5::Error&) {
  }
  try {
    return std::to_string(o.attr_int(name));
  } catch (const h5::Error&) {
  }
  try {
    return text::number(o.attr_double(name));
  } catch (const h5::Error&) {
  }
  return "(array)";
}

h5::File open_run(const fs::path& p) {
  if (!fs::exists(p)) throw std::runtime_error(p.string() + ": no such file");
  h5::File f = h5::File::open(p);
  if (!f.has_attr("format") || f.attr_string("format") != "demla-dem-run")
    throw std::runtime_error(p.string() + ": not a demla run file (no format = \"demla-dem-run\" attribute)");
  return f;
}

}  // namespace

RunFileSummary summarize_run_file(const fs::path& p) {
  const h5::File f = open_run(p);
  RunFileSummary s;
  s.path = p;
  s.format = f.attr_string("format");
  if (f.has_attr("format_version")) s.format_version = f.attr_int("format_version");
  if (f.has_attr("scene_name")) s.scene_name = f.attr_string("scene_name");
  if (f.has_attr("status")) s.status = f.attr_string("status");
  if (f.has_attr("message")) s.message = f.attr_string("message");
  if (f.has_attr("outcome")) {
    s.outcome = f.attr_string("outcome");
  } else if (s.status == "running" || s.status.empty()) {
    s.outcome = "running";
  } else {  // a file written before the outcome was recorded: what its status implies
    RunResult r;
    for (std::uint8_t k = 0; k <= static_cast<std::uint8_t>(RunStatus::dt_above_critical); ++k) {
      if (s.status == to_string(static_cast<RunStatus>(k))) r.status = static_cast<RunStatus>(k);
    }
    s.outcome = to_string(outcome_of(r));
  }
  if (f.contains("stages")) s.stages = read_stage_records(p);
  for (const std::string& n : f.attr_names()) s.root_attributes.emplace_back(n, attr_text(f, n));
  if (f.contains("scene")) s.scene_keys = f.open_group("scene").attr_names().size();
  s.snapshots = steps_of(f, "snapshots");
  s.checkpoints = steps_of(f, "checkpoints");
  const std::vector<Column> cols = read_series(f);
  for (const Column& c : cols) {
    s.series_columns.push_back(c.name);
    s.series_rows = std::max(s.series_rows, c.cells.size());
    if (!c.cells.empty()) s.last_row.emplace_back(c.name, c.cells.back());
  }
  s.has_failure_state = f.contains("failure");
  return s;
}

std::size_t export_series_csv(const fs::path& p, std::ostream& out) {
  const h5::File f = open_run(p);
  const std::vector<Column> cols = read_series(f);
  std::size_t rows = 0;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    out << (c ? "," : "") << cols[c].name;
    rows = std::max(rows, cols[c].cells.size());
  }
  out << '\n';
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols.size(); ++c) out << (c ? "," : "") << (r < cols[c].cells.size() ? cols[c].cells[r] : "");
    out << '\n';
  }
  return rows;
}

}  // namespace demla::dem
