#pragma once
// Thin RAII wrapper over the HDF5 C API: files, groups, datasets and attributes as owning
// handles; 1-D / 2-D arrays of a fixed set of element types; extendible (chunked) datasets
// for time series; string and numeric attributes. Every failure throws h5::Error with the
// file name, the object path and HDF5's own description of what went wrong.
//
// This header does not include HDF5 (only h5.cpp does): handles are kept as the raw 64-bit
// hid_t values, and element types are named by the h5::Type enum.
//
// Atomic files: File::create(path) writes to "<path>.tmp"; commit() closes it and renames it
// to <path>. A File that is destroyed without commit() (an exception, a failed run) deletes
// its .tmp, so no half-written file is ever left under the final name.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace demla::dem::h5 {

// Any HDF5 failure: the message names the file, the object path and the cause.
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Element types the wrapper stores; each maps to one HDF5 native type in h5.cpp.
enum class Type : std::uint8_t { f64, f32, i8, u8, i16, u16, i32, u32, i64, u64 };

template <class T>
constexpr Type type_of() {
  if constexpr (std::is_same_v<T, double>) return Type::f64;
  else if constexpr (std::is_same_v<T, float>) return Type::f32;
  else if constexpr (std::is_integral_v<T> && std::is_signed_v<T> && sizeof(T) == 1) return Type::i8;
  else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T> && sizeof(T) == 1) return Type::u8;
  else if constexpr (std::is_integral_v<T> && std::is_signed_v<T> && sizeof(T) == 2) return Type::i16;
  else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T> && sizeof(T) == 2) return Type::u16;
  else if constexpr (std::is_integral_v<T> && std::is_signed_v<T> && sizeof(T) == 4) return Type::i32;
  else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T> && sizeof(T) == 4) return Type::u32;
  else if constexpr (std::is_integral_v<T> && std::is_signed_v<T> && sizeof(T) == 8) return Type::i64;
  else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T> && sizeof(T) == 8) return Type::u64;
  else static_assert(sizeof(T) == 0, "h5: unsupported element type");
}

// Human-readable element type name ("f64", "u8", ...), used in error messages.
std::string_view type_name(Type t);

using Dims = std::vector<std::uint64_t>;

// A dataset read back: its elements in row-major order and its shape.
template <class T>
struct Array {
  std::vector<T> data;
  Dims dims;
  std::uint64_t rows() const { return dims.empty() ? 0 : dims[0]; }
  std::uint64_t cols() const { return dims.size() < 2 ? 1 : dims[1]; }
};

// Base of every handle: owns one HDF5 id, knows the file and the path for error messages,
// and carries the attribute functions (files, groups and datasets all have attributes).
class Object {
 public:
  Object() = default;
  Object(const Object&) = delete;
  Object& operator=(const Object&) = delete;
  Object(Object&& other) noexcept;
  Object& operator=(Object&& other) noexcept;
  ~Object();

  bool valid() const { return id_ >= 0; }
  const std::string& file_name() const { return file_; }
  const std::string& path() const { return path_; }  // "/" for the root group

  // Attributes: scalar double / int64 / string and 1-D arrays of double / int64.
  // Setting an attribute that exists replaces it.
  void set_attr(std::string_view name, double value) const;
  void set_attr(std::string_view name, std::int64_t value) const;
  void set_attr(std::string_view name, int value) const { set_attr(name, std::int64_t{value}); }
  void set_attr(std::string_view name, std::uint64_t value) const;
  void set_attr(std::string_view name, bool value) const { set_attr(name, std::int64_t{value ? 1 : 0}); }
  void set_attr(std::string_view name, std::string_view value) const;
  void set_attr(std::string_view name, const char* value) const { set_attr(name, std::string_view{value}); }
  void set_attr(std::string_view name, std::span<const double> values) const;
  void set_attr(std::string_view name, std::span<const std::int64_t> values) const;

  bool has_attr(std::string_view name) const;
  std::vector<std::string> attr_names() const;  // in creation-index / name order
  double attr_double(std::string_view name) const;
  std::int64_t attr_int(std::string_view name) const;
  std::uint64_t attr_uint(std::string_view name) const;
  std::string attr_string(std::string_view name) const;
  std::vector<double> attr_doubles(std::string_view name) const;
  std::vector<std::int64_t> attr_ints(std::string_view name) const;

 protected:
  Object(std::int64_t id, std::string file, std::string path)
      : id_(id), file_(std::move(file)), path_(std::move(path)) {}
  std::string child_path(std::string_view name) const;
  void close() noexcept;

  std::int64_t id_ = -1;
  std::string file_;
  std::string path_;

  friend class Group;
};

// A dataset handle: shape, element type, attributes; rows appended to an extendible one.
class Dataset : public Object {
 public:
  Dataset() = default;
  Dims dims() const;
  Type type() const;
  bool extendible() const;  // created by Group::create_series

  // Append whole rows to an extendible dataset: values.size() must be a multiple of the row
  // length (cols for a 2-D series, 1 for a 1-D one); otherwise nothing is written.
  template <class T>
  void append(std::span<const T> values) const;

  template <class T>
  Array<T> read() const;

 private:
  Dataset(std::int64_t id, std::string file, std::string path)
      : Object(id, std::move(file), std::move(path)) {}
  friend class Group;
};

// A group (the root group of a file is a File): children, datasets, sub-groups.
class Group : public Object {
 public:
  Group() = default;

  Group create_group(std::string_view name) const;
  Group open_group(std::string_view name) const;
  Group require_group(std::string_view name) const;  // open, or create if absent
  bool contains(std::string_view name) const;        // a link of that name exists
  void remove(std::string_view name) const;          // unlinks a child (its space is not reclaimed)
  bool is_group(std::string_view name) const;
  std::vector<std::string> members() const;  // child names, sorted

  // Contiguous datasets: write an array of any rank (row-major) and read it back.
  // Reading checks the stored element type equals T exactly (no silent conversion).
  template <class T>
  Dataset write(std::string_view name, const T* data, const Dims& dims) const;
  template <class T>
  Dataset write(std::string_view name, std::span<const T> data) const {
    return write(name, data.data(), Dims{data.size()});
  }
  template <class T>
  Dataset write(std::string_view name, const std::vector<T>& data) const {
    return write(name, data.data(), Dims{data.size()});
  }
  template <class T>
  Dataset write(std::string_view name, std::span<const T> data, std::uint64_t rows,
                std::uint64_t cols) const;

  template <class T>
  Array<T> read(std::string_view name) const;
  template <class T>
  std::vector<T> read_vector(std::string_view name) const { return read<T>(name).data; }

  Dataset open_dataset(std::string_view name) const;

  // A text as a scalar variable-length UTF-8 string dataset (no size limit, unlike an
  // attribute's 64 KiB).
  Dataset write_string(std::string_view name, std::string_view text) const;
  std::string read_string(std::string_view name) const;

  // Extendible dataset for a time series: 1-D if cols == 0, else rows x cols; unlimited
  // rows, chunked by chunk_rows.
  Dataset create_series(std::string_view name, Type type, std::uint64_t cols,
                        std::uint64_t chunk_rows = 1024) const;

 protected:
  Group(std::int64_t id, std::string file, std::string path)
      : Object(id, std::move(file), std::move(path)) {}
};

// An open file; also its root group. Moves, never copies.
class File : public Group {
 public:
  enum class Access { read_only, read_write };

  File() = default;
  File(File&& other) noexcept;
  File& operator=(File&& other) noexcept;
  ~File();

  // Create <path>.tmp (truncating a stale one); commit() publishes it as <path>.
  static File create(const std::filesystem::path& path);
  static File open(const std::filesystem::path& path, Access access = Access::read_only);

  const std::filesystem::path& final_path() const { return final_; }
  void flush() const;
  // Close (all objects of the file included) and rename <path>.tmp to <path>.
  void commit();
  // Close and delete the .tmp; the file never appears under its final name.
  void abandon() noexcept;

 private:
  File(std::int64_t id, std::string file, std::filesystem::path final_path, bool temporary)
      : Group(id, std::move(file), "/"), final_(std::move(final_path)), temporary_(temporary) {}
  std::filesystem::path final_;
  bool temporary_ = false;  // created by create(): lives under <final>.tmp until commit()
};

// Is `path` an HDF5 file (by its signature)? False for missing files.
bool is_hdf5(const std::filesystem::path& path);

}  // namespace demla::dem::h5
