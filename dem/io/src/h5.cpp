// HDF5 RAII wrapper (see h5.hpp). The only translation unit of demla that includes HDF5.
#include "h5.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <system_error>
#include <utility>

namespace demla::dem::h5 {

static_assert(std::is_same_v<hid_t, std::int64_t>, "h5.hpp stores hid_t as int64_t");
static_assert(sizeof(hsize_t) == sizeof(std::uint64_t), "h5.hpp stores dims as uint64_t");

namespace {

// HDF5 prints its error stack to stderr by default; we turn that off once and put the
// stack's innermost description into the exception text instead.
void init_library() {
  static const bool done = [] {
    H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// Collect the descriptions of the current error stack, innermost last.
herr_t collect_error(unsigned /*n*/, const H5E_error2_t* err, void* out) {
  auto* lines = static_cast<std::vector<std::string>*>(out);
  std::string line = err->desc != nullptr ? err->desc : "";
  char minor[160] = {0};
  if (H5Eget_msg(err->min_num, nullptr, minor, sizeof minor) > 0 && line.find(minor) == std::string::npos) {
    line += line.empty() ? minor : std::string(" (") + minor + ")";
  }
  if (!line.empty()) lines->push_back(std::move(line));
  return 0;
}

std::string hdf5_cause() {
  std::vector<std::string> lines;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect_error, &lines);
  H5Eclear2(H5E_DEFAULT);
  if (lines.empty()) return "unknown HDF5 error";
  // Upward walk: innermost first. The innermost says why; the outermost says what failed.
  std::string cause = lines.front();
  if (lines.size() > 1 && lines.back() != lines.front()) cause = lines.back() + ": " + cause;
  return cause;
}

[[noreturn]] void fail(std::string_view what, std::string_view path, std::string_view file,
                       std::string_view cause) {
  std::string msg = "HDF5: cannot ";
  msg += what;
  msg += " '";
  msg += path;
  msg += "' in file '";
  msg += file;
  msg += "': ";
  msg += cause;
  throw Error(msg);
}

[[noreturn]] void fail_hdf5(std::string_view what, std::string_view path, std::string_view file) {
  fail(what, path, file, hdf5_cause());
}

// The names of the `count` attributes or links of `id` in name order, through an HDF5
// get-name-by-index call (H5Aget_name_by_idx, H5Lget_name_by_idx share the signature): the
// first call gives the length, the second fills the name. `what` names the failure.
using NameByIndex = ssize_t (*)(hid_t, const char*, H5_index_t, H5_iter_order_t, hsize_t, char*, size_t, hid_t);
std::vector<std::string> names_by_index(hid_t id, hsize_t count, NameByIndex get, std::string_view what,
                                        std::string_view path, std::string_view file) {
  std::vector<std::string> names;
  names.reserve(count);
  for (hsize_t i = 0; i < count; ++i) {
    const ssize_t len = get(id, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) fail_hdf5(what, path, file);
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    get(id, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    names.push_back(std::move(name));
  }
  return names;
}

// File-level failures name only the file.
[[noreturn]] void fail_file(std::string_view what, std::string_view file, std::string_view cause) {
  throw Error("HDF5: cannot " + std::string(what) + " '" + std::string(file) + "': " + std::string(cause));
}

// Close any kind of HDF5 id; ids made invalid by a strong file close are skipped.
void close_id(hid_t id) noexcept {
  if (id < 0 || H5Iis_valid(id) <= 0) return;
  switch (H5Iget_type(id)) {
    case H5I_FILE: H5Fclose(id); break;
    case H5I_GROUP: H5Gclose(id); break;
    case H5I_DATASET: H5Dclose(id); break;
    case H5I_ATTR: H5Aclose(id); break;
    case H5I_DATATYPE: H5Tclose(id); break;
    case H5I_DATASPACE: H5Sclose(id); break;
    case H5I_GENPROP_LST: H5Pclose(id); break;
    default: H5Idec_ref(id); break;
  }
  H5Eclear2(H5E_DEFAULT);
}

// Scoped temporary id (dataspaces, types, property lists, attributes).
struct Id {
  hid_t id = -1;
  explicit Id(hid_t i) : id(i) {}
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { close_id(id); }
  operator hid_t() const { return id; }  // NOLINT: implicit on purpose, C API calls
  bool ok() const { return id >= 0; }
};

hid_t native(Type t) {
  switch (t) {
    case Type::f64: return H5T_NATIVE_DOUBLE;
    case Type::f32: return H5T_NATIVE_FLOAT;
    case Type::i8: return H5T_NATIVE_INT8;
    case Type::u8: return H5T_NATIVE_UINT8;
    case Type::i16: return H5T_NATIVE_INT16;
    case Type::u16: return H5T_NATIVE_UINT16;
    case Type::i32: return H5T_NATIVE_INT32;
    case Type::u32: return H5T_NATIVE_UINT32;
    case Type::i64: return H5T_NATIVE_INT64;
    case Type::u64: return H5T_NATIVE_UINT64;
  }
  return -1;
}

// Map a stored datatype to the wrapper's Type; false if it is none of them.
bool classify(hid_t type, Type& out) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (cls == H5T_FLOAT) {
    if (size == 8) { out = Type::f64; return true; }
    if (size == 4) { out = Type::f32; return true; }
    return false;
  }
  if (cls != H5T_INTEGER) return false;
  const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
  switch (size) {
    case 1: out = is_signed ? Type::i8 : Type::u8; return true;
    case 2: out = is_signed ? Type::i16 : Type::u16; return true;
    case 4: out = is_signed ? Type::i32 : Type::u32; return true;
    case 8: out = is_signed ? Type::i64 : Type::u64; return true;
    default: return false;
  }
}

std::string join_path(const std::string& parent, std::string_view name) {
  if (!name.empty() && name.front() == '/') return std::string(name);
  std::string p = parent;
  if (p.empty() || p.back() != '/') p += '/';
  p += name;
  return p;
}

Dims space_dims(hid_t space, Dims* maxdims = nullptr) {
  if (H5Sget_simple_extent_type(space) != H5S_SIMPLE) {
    if (maxdims != nullptr) maxdims->clear();
    return {};
  }
  const int rank = H5Sget_simple_extent_ndims(space);
  Dims dims(static_cast<std::size_t>(std::max(rank, 0)));
  Dims maxd(dims.size());
  if (rank > 0) {
    H5Sget_simple_extent_dims(space, reinterpret_cast<hsize_t*>(dims.data()),
                              reinterpret_cast<hsize_t*>(maxd.data()));
  }
  if (maxdims != nullptr) *maxdims = maxd;
  return dims;
}

std::uint64_t count_of(const Dims& dims) {
  std::uint64_t n = 1;
  for (auto d : dims) n *= d;
  return n;
}

std::string dims_text(const Dims& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i ? " x " : "") + std::to_string(dims[i]);
  return s + "]";
}

// Read a dataset (whole) into a typed array, refusing a stored type different from T.
template <class T>
Array<T> read_dataset(hid_t ds, const std::string& path, const std::string& file) {
  Id space(H5Dget_space(ds));
  Id ftype(H5Dget_type(ds));
  if (!space.ok() || !ftype.ok()) fail_hdf5("inspect dataset", path, file);
  Type stored{};
  if (!classify(ftype, stored) || stored != type_of<T>()) {
    fail("read dataset", path, file,
         std::string("it is stored as ") +
             (classify(ftype, stored) ? std::string(type_name(stored)) : std::string("a non-numeric type")) +
             ", requested " + std::string(type_name(type_of<T>())));
  }
  Array<T> out;
  out.dims = space_dims(space);
  out.data.resize(static_cast<std::size_t>(count_of(out.dims)));
  if (!out.data.empty() &&
      H5Dread(ds, native(type_of<T>()), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()) < 0) {
    fail_hdf5("read dataset", path, file);
  }
  return out;
}

// Open (or check) an attribute for reading.
hid_t open_attr(hid_t loc, std::string_view name, const std::string& path, const std::string& file) {
  const std::string n(name);
  const htri_t exists = H5Aexists(loc, n.c_str());
  if (exists <= 0) {
    H5Eclear2(H5E_DEFAULT);
    fail("read attribute", path + "@" + n, file, "no such attribute");
  }
  const hid_t a = H5Aopen(loc, n.c_str(), H5P_DEFAULT);
  if (a < 0) fail_hdf5("open attribute", path + "@" + n, file);
  return a;
}

// Create (replacing an existing one) an attribute of a given memory type and space.
void write_attr(hid_t loc, std::string_view name, hid_t type, hid_t space, const void* data,
                const std::string& path, const std::string& file) {
  const std::string n(name);
  if (H5Aexists(loc, n.c_str()) > 0 && H5Adelete(loc, n.c_str()) < 0) {
    fail_hdf5("replace attribute", path + "@" + n, file);
  }
  H5Eclear2(H5E_DEFAULT);
  Id a(H5Acreate2(loc, n.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!a.ok()) fail_hdf5("create attribute", path + "@" + n, file);
  if (data != nullptr && H5Awrite(a, type, data) < 0) fail_hdf5("write attribute", path + "@" + n, file);
}

template <class T>
std::vector<T> read_attr_array(hid_t loc, std::string_view name, Type want, const std::string& path,
                               const std::string& file, bool allow_float) {
  Id a(open_attr(loc, name, path, file));
  Id type(H5Aget_type(a));
  Id space(H5Aget_space(a));
  const H5T_class_t cls = H5Tget_class(type);
  if (!(cls == H5T_INTEGER || (allow_float && cls == H5T_FLOAT))) {
    fail("read attribute", path + "@" + std::string(name), file,
         std::string("it is not ") + (allow_float ? "numeric" : "an integer"));
  }
  std::vector<T> out;
  if (H5Sget_simple_extent_type(space) == H5S_NULL) return out;
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  out.resize(static_cast<std::size_t>(std::max<hssize_t>(n, 0)));
  if (!out.empty() && H5Aread(a, native(want), out.data()) < 0) {
    fail_hdf5("read attribute", path + "@" + std::string(name), file);
  }
  return out;
}

}  // namespace

std::string_view type_name(Type t) {
  switch (t) {
    case Type::f64: return "f64";
    case Type::f32: return "f32";
    case Type::i8: return "i8";
    case Type::u8: return "u8";
    case Type::i16: return "i16";
    case Type::u16: return "u16";
    case Type::i32: return "i32";
    case Type::u32: return "u32";
    case Type::i64: return "i64";
    case Type::u64: return "u64";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------
// Object: ownership and attributes

Object::Object(Object&& other) noexcept
    : id_(std::exchange(other.id_, -1)), file_(std::move(other.file_)), path_(std::move(other.path_)) {}

Object& Object::operator=(Object&& other) noexcept {
  if (this != &other) {
    close();
    id_ = std::exchange(other.id_, -1);
    file_ = std::move(other.file_);
    path_ = std::move(other.path_);
  }
  return *this;
}

Object::~Object() { close(); }

void Object::close() noexcept {
  close_id(id_);
  id_ = -1;
}

std::string Object::child_path(std::string_view name) const { return join_path(path_, name); }

void Object::set_attr(std::string_view name, double value) const {
  Id space(H5Screate(H5S_SCALAR));
  write_attr(id_, name, H5T_NATIVE_DOUBLE, space, &value, path_, file_);
}

void Object::set_attr(std::string_view name, std::int64_t value) const {
  Id space(H5Screate(H5S_SCALAR));
  write_attr(id_, name, H5T_NATIVE_INT64, space, &value, path_, file_);
}

void Object::set_attr(std::string_view name, std::uint64_t value) const {
  Id space(H5Screate(H5S_SCALAR));
  write_attr(id_, name, H5T_NATIVE_UINT64, space, &value, path_, file_);
}

void Object::set_attr(std::string_view name, std::string_view value) const {
  // Variable-length UTF-8 string: h5py reads it as str, h5dump prints it plainly.
  Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  Id space(H5Screate(H5S_SCALAR));
  const std::string text(value);
  const char* ptr = text.c_str();
  write_attr(id_, name, type, space, &ptr, path_, file_);
}

void Object::set_attr(std::string_view name, std::span<const double> values) const {
  const hsize_t n = values.size();
  Id space(n == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr));
  write_attr(id_, name, H5T_NATIVE_DOUBLE, space, n == 0 ? nullptr : values.data(), path_, file_);
}

void Object::set_attr(std::string_view name, std::span<const std::int64_t> values) const {
  const hsize_t n = values.size();
  Id space(n == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr));
  write_attr(id_, name, H5T_NATIVE_INT64, space, n == 0 ? nullptr : values.data(), path_, file_);
}

bool Object::has_attr(std::string_view name) const {
  const htri_t r = H5Aexists(id_, std::string(name).c_str());
  if (r < 0) fail_hdf5("query attribute", path_ + "@" + std::string(name), file_);
  return r > 0;
}

std::vector<std::string> Object::attr_names() const {
  H5O_info_t info;
  if (H5Oget_info2(id_, &info, H5O_INFO_NUM_ATTRS) < 0) fail_hdf5("list attributes of", path_, file_);
  return names_by_index(id_, info.num_attrs, &H5Aget_name_by_idx, "list attributes of", path_, file_);
}

double Object::attr_double(std::string_view name) const {
  auto v = read_attr_array<double>(id_, name, Type::f64, path_, file_, true);
  if (v.size() != 1) fail("read attribute", path_ + "@" + std::string(name), file_, "it is not a scalar");
  return v[0];
}

std::int64_t Object::attr_int(std::string_view name) const {
  auto v = read_attr_array<std::int64_t>(id_, name, Type::i64, path_, file_, false);
  if (v.size() != 1) fail("read attribute", path_ + "@" + std::string(name), file_, "it is not a scalar");
  return v[0];
}

std::uint64_t Object::attr_uint(std::string_view name) const {
  auto v = read_attr_array<std::uint64_t>(id_, name, Type::u64, path_, file_, false);
  if (v.size() != 1) fail("read attribute", path_ + "@" + std::string(name), file_, "it is not a scalar");
  return v[0];
}

std::vector<double> Object::attr_doubles(std::string_view name) const {
  return read_attr_array<double>(id_, name, Type::f64, path_, file_, true);
}

std::vector<std::int64_t> Object::attr_ints(std::string_view name) const {
  return read_attr_array<std::int64_t>(id_, name, Type::i64, path_, file_, false);
}

std::string Object::attr_string(std::string_view name) const {
  Id a(open_attr(id_, name, path_, file_));
  Id type(H5Aget_type(a));
  const std::string where = path_ + "@" + std::string(name);
  if (H5Tget_class(type) != H5T_STRING) fail("read attribute", where, file_, "it is not a string");
  if (H5Tis_variable_str(type) > 0) {
    Id mem(H5Tcopy(H5T_C_S1));
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(type));
    char* ptr = nullptr;
    if (H5Aread(a, mem, &ptr) < 0) fail_hdf5("read attribute", where, file_);
    std::string out = ptr != nullptr ? ptr : "";
    H5free_memory(ptr);
    return out;
  }
  const std::size_t size = H5Tget_size(type);
  std::string out(size, '\0');
  if (size > 0 && H5Aread(a, type, out.data()) < 0) fail_hdf5("read attribute", where, file_);
  out.resize(std::strlen(out.c_str()));
  return out;
}

// ---------------------------------------------------------------------------------------
// Dataset

Dims Dataset::dims() const {
  Id space(H5Dget_space(id_));
  if (!space.ok()) fail_hdf5("inspect dataset", path_, file_);
  return space_dims(space);
}

Type Dataset::type() const {
  Id t(H5Dget_type(id_));
  Type out{};
  if (!t.ok() || !classify(t, out)) fail("inspect dataset", path_, file_, "unsupported element type");
  return out;
}

bool Dataset::extendible() const {
  Id space(H5Dget_space(id_));
  Dims maxd;
  space_dims(space, &maxd);
  return !maxd.empty() && maxd[0] == H5S_UNLIMITED;
}

template <class T>
void Dataset::append(std::span<const T> values) const {
  Id space(H5Dget_space(id_));
  Dims maxd;
  Dims cur = space_dims(space, &maxd);
  if (maxd.empty() || maxd[0] != H5S_UNLIMITED) fail("append to dataset", path_, file_, "it is not extendible");
  Id ftype(H5Dget_type(id_));
  Type stored{};
  if (!classify(ftype, stored) || stored != type_of<T>()) {
    fail("append to dataset", path_, file_,
         "its element type is " + std::string(classify(ftype, stored) ? type_name(stored) : "non-numeric") +
             ", appended " + std::string(type_name(type_of<T>())));
  }
  const std::uint64_t row_len = cur.size() > 1 ? cur[1] : 1;
  if (row_len == 0 || values.size() % row_len != 0) {
    fail("append to dataset", path_, file_,
         std::to_string(values.size()) + " values are not whole rows of " + std::to_string(row_len));
  }
  const std::uint64_t n_rows = values.size() / row_len;
  if (n_rows == 0) return;
  Dims next = cur;
  next[0] += n_rows;
  if (H5Dset_extent(id_, reinterpret_cast<const hsize_t*>(next.data())) < 0) fail_hdf5("extend dataset", path_, file_);
  Id fspace(H5Dget_space(id_));
  Dims start(cur.size(), 0);
  start[0] = cur[0];
  Dims count = next;
  count[0] = n_rows;
  if (H5Sselect_hyperslab(fspace, H5S_SELECT_SET, reinterpret_cast<const hsize_t*>(start.data()), nullptr,
                          reinterpret_cast<const hsize_t*>(count.data()), nullptr) < 0) {
    fail_hdf5("select rows of dataset", path_, file_);
  }
  const hsize_t n_values = values.size();
  Id mspace(H5Screate_simple(1, &n_values, nullptr));
  if (H5Dwrite(id_, native(type_of<T>()), mspace, fspace, H5P_DEFAULT, values.data()) < 0) {
    fail_hdf5("append to dataset", path_, file_);
  }
}

template <class T>
Array<T> Dataset::read() const {
  return read_dataset<T>(id_, path_, file_);
}

// ---------------------------------------------------------------------------------------
// Group

Group Group::create_group(std::string_view name) const {
  const std::string p = child_path(name);
  Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t g = H5Gcreate2(id_, std::string(name).c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) fail_hdf5("create group", p, file_);
  return Group(g, file_, p);
}

Group Group::open_group(std::string_view name) const {
  const std::string p = child_path(name);
  if (!contains(name)) fail("open group", p, file_, "no such group");
  const hid_t g = H5Gopen2(id_, std::string(name).c_str(), H5P_DEFAULT);
  if (g < 0) fail_hdf5("open group", p, file_);
  return Group(g, file_, p);
}

Group Group::require_group(std::string_view name) const {
  return contains(name) ? open_group(name) : create_group(name);
}

bool Group::contains(std::string_view name) const {
  // H5Lexists fails (rather than returning false) when an intermediate link is missing:
  // check each component of a relative path in turn.
  std::string prefix;
  std::size_t pos = 0;
  const std::string n(name);
  while (pos <= n.size()) {
    const std::size_t slash = n.find('/', pos);
    const std::string part = n.substr(pos, slash == std::string::npos ? std::string::npos : slash - pos);
    if (!part.empty()) {
      prefix += (prefix.empty() ? "" : "/") + part;
      const htri_t r = H5Lexists(id_, prefix.c_str(), H5P_DEFAULT);
      if (r <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
    }
    if (slash == std::string::npos) break;
    pos = slash + 1;
  }
  return !prefix.empty();
}

void Group::remove(std::string_view name) const {
  if (H5Ldelete(id_, std::string(name).c_str(), H5P_DEFAULT) < 0) fail_hdf5("remove link", child_path(name), file_);
}

bool Group::is_group(std::string_view name) const {
  if (!contains(name)) return false;
  Id obj(H5Oopen(id_, std::string(name).c_str(), H5P_DEFAULT));
  if (!obj.ok()) fail_hdf5("open object", child_path(name), file_);
  return H5Iget_type(obj) == H5I_GROUP;
}

std::vector<std::string> Group::members() const {
  H5G_info_t info;
  if (H5Gget_info(id_, &info) < 0) fail_hdf5("list members of group", path_, file_);
  std::vector<std::string> names =
      names_by_index(id_, info.nlinks, &H5Lget_name_by_idx, "list members of group", path_, file_);
  std::sort(names.begin(), names.end());
  return names;
}

template <class T>
Dataset Group::write(std::string_view name, const T* data, const Dims& dims) const {
  const std::string p = child_path(name);
  const std::uint64_t n = count_of(dims);
  if (n > 0 && data == nullptr) fail("write dataset", p, file_, "no data for " + dims_text(dims));
  Id space(dims.empty() ? H5Screate(H5S_SCALAR)
                        : H5Screate_simple(static_cast<int>(dims.size()),
                                           reinterpret_cast<const hsize_t*>(dims.data()), nullptr));
  if (!space.ok()) fail_hdf5("describe dataset", p, file_);
  Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t ds = H5Dcreate2(id_, std::string(name).c_str(), native(type_of<T>()), space, lcpl,
                              H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) fail_hdf5("create dataset", p, file_);
  Dataset out(ds, file_, p);
  if (n > 0 && H5Dwrite(ds, native(type_of<T>()), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    fail_hdf5("write dataset", p, file_);
  }
  return out;
}

template <class T>
Dataset Group::write(std::string_view name, std::span<const T> data, std::uint64_t rows,
                     std::uint64_t cols) const {
  if (rows * cols != data.size()) {
    fail("write dataset", child_path(name), file_,
         std::to_string(data.size()) + " values do not fill " + std::to_string(rows) + " x " +
             std::to_string(cols));
  }
  return write(name, data.data(), Dims{rows, cols});
}

template <class T>
Array<T> Group::read(std::string_view name) const {
  return open_dataset(name).read<T>();
}

Dataset Group::open_dataset(std::string_view name) const {
  const std::string p = child_path(name);
  if (!contains(name)) fail("open dataset", p, file_, "no such dataset");
  const hid_t ds = H5Dopen2(id_, std::string(name).c_str(), H5P_DEFAULT);
  if (ds < 0) fail_hdf5("open dataset", p, file_);
  return Dataset(ds, file_, p);
}

Dataset Group::write_string(std::string_view name, std::string_view text) const {
  const std::string p = child_path(name);
  Id type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  Id space(H5Screate(H5S_SCALAR));
  Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t ds = H5Dcreate2(id_, std::string(name).c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) fail_hdf5("create dataset", p, file_);
  Dataset out(ds, file_, p);
  const std::string copy(text);
  const char* ptr = copy.c_str();
  if (H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, &ptr) < 0) fail_hdf5("write dataset", p, file_);
  return out;
}

std::string Group::read_string(std::string_view name) const {
  Dataset ds = open_dataset(name);
  Id type(H5Dget_type(ds.id_));
  if (H5Tget_class(type) != H5T_STRING || H5Tis_variable_str(type) <= 0) {
    fail("read dataset", ds.path(), file_, "it is not a variable-length string");
  }
  Id mem(H5Tcopy(H5T_C_S1));
  H5Tset_size(mem, H5T_VARIABLE);
  H5Tset_cset(mem, H5Tget_cset(type));
  char* ptr = nullptr;
  if (H5Dread(ds.id_, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, &ptr) < 0) fail_hdf5("read dataset", ds.path(), file_);
  std::string out = ptr != nullptr ? ptr : "";
  H5free_memory(ptr);
  return out;
}

Dataset Group::create_series(std::string_view name, Type type, std::uint64_t cols,
                             std::uint64_t chunk_rows) const {
  const std::string p = child_path(name);
  if (chunk_rows == 0) fail("create series", p, file_, "chunk_rows must be at least 1");
  const int rank = cols == 0 ? 1 : 2;
  const std::array<hsize_t, 2> dims{0, cols};
  const std::array<hsize_t, 2> maxd{H5S_UNLIMITED, cols};
  const std::array<hsize_t, 2> chunk{chunk_rows, cols};
  Id space(H5Screate_simple(rank, dims.data(), maxd.data()));
  Id dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (!space.ok() || !dcpl.ok() || H5Pset_chunk(dcpl, rank, chunk.data()) < 0) {
    fail_hdf5("describe series", p, file_);
  }
  Id lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t ds = H5Dcreate2(id_, std::string(name).c_str(), native(type), space, lcpl, dcpl, H5P_DEFAULT);
  if (ds < 0) fail_hdf5("create series", p, file_);
  return Dataset(ds, file_, p);
}

// ---------------------------------------------------------------------------------------
// File

namespace {
hid_t strong_close_fapl() {
  // Strong close: H5Fclose closes every object of the file still open, so commit() really
  // finishes the file before renaming it even if a Group handle is still alive somewhere.
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  return fapl;
}
}  // namespace

File::File(File&& other) noexcept
    : Group(std::move(other)), final_(std::move(other.final_)), temporary_(std::exchange(other.temporary_, false)) {}

File& File::operator=(File&& other) noexcept {
  if (this != &other) {
    if (temporary_) abandon();
    Group::operator=(std::move(other));
    final_ = std::move(other.final_);
    temporary_ = std::exchange(other.temporary_, false);
  }
  return *this;
}

File::~File() {
  if (temporary_) abandon();
}

File File::create(const std::filesystem::path& path) {
  init_library();
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  Id fapl(strong_close_fapl());
  const hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  if (f < 0) fail_file("create file", tmp.string(), hdf5_cause());
  return File(f, tmp.string(), path, true);
}

File File::open(const std::filesystem::path& path, Access access) {
  init_library();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail_file("open file", path.string(), "no such file");
  Id fapl(strong_close_fapl());
  const hid_t f = H5Fopen(path.c_str(), access == Access::read_only ? H5F_ACC_RDONLY : H5F_ACC_RDWR, fapl);
  if (f < 0) fail_file("open file", path.string(), hdf5_cause());
  return File(f, path.string(), path, false);
}

void File::flush() const {
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) fail_file("flush file", file_, hdf5_cause());
}

void File::commit() {
  if (!temporary_) fail_file("commit file", file_, "it was not created by File::create or is already committed");
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) fail_file("flush file", file_, hdf5_cause());
  const hid_t id = std::exchange(id_, -1);
  if (H5Fclose(id) < 0) fail_file("close file", file_, hdf5_cause());
  std::error_code ec;
  std::filesystem::rename(file_, final_, ec);
  if (ec) fail_file("commit file", file_, "rename to '" + final_.string() + "' failed: " + ec.message());
  temporary_ = false;
  file_ = final_.string();
}

void File::abandon() noexcept {
  close();
  if (temporary_) {
    std::error_code ec;
    std::filesystem::remove(file_, ec);
    temporary_ = false;
  }
}

bool is_hdf5(const std::filesystem::path& path) {
  init_library();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const htri_t r = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

// ---------------------------------------------------------------------------------------
// Explicit instantiations for every supported element type.

#define DEMLA_H5_INSTANTIATE(T)                                                                  \
  template Dataset Group::write<T>(std::string_view, const T*, const Dims&) const;              \
  template Dataset Group::write<T>(std::string_view, std::span<const T>, std::uint64_t,         \
                                   std::uint64_t) const;                                         \
  template Array<T> Group::read<T>(std::string_view) const;                                     \
  template Array<T> Dataset::read<T>() const;                                                    \
  template void Dataset::append<T>(std::span<const T>) const;

DEMLA_H5_INSTANTIATE(double)
DEMLA_H5_INSTANTIATE(float)
DEMLA_H5_INSTANTIATE(std::int8_t)
DEMLA_H5_INSTANTIATE(std::uint8_t)
DEMLA_H5_INSTANTIATE(std::int16_t)
DEMLA_H5_INSTANTIATE(std::uint16_t)
DEMLA_H5_INSTANTIATE(std::int32_t)
DEMLA_H5_INSTANTIATE(std::uint32_t)
DEMLA_H5_INSTANTIATE(std::int64_t)
DEMLA_H5_INSTANTIATE(std::uint64_t)

#undef DEMLA_H5_INSTANTIATE

}  // namespace demla::dem::h5
