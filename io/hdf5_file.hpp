// One parallel HDF5 layer for snapshots and checkpoints: RAII owners of HDF5
// identifiers, files opened collectively through the MPI-IO driver, scalar
// attributes, and global datasets whose rows are spread over the ranks.
//
// Every HDF5 return code is checked; a failure throws io::Error naming the
// file, the object and the operation, with HDF5's innermost message. HDF5's
// own error printing is turned off.
//
// Collective calls: in parallel HDF5 every call that creates, opens or changes
// metadata (files, groups, datasets, attributes) and every dataset transfer
// here must be made by all ranks of the file's communicator, in the same
// order, with the same names and attribute values. A rank with no rows still
// calls. Closing order: groups and datasets before their file.
#pragma once

#include <hdf5.h>

#include <concepts>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "mpi/comm.hpp"

namespace sph::io {

/// An I/O failure. `agreed()`: every rank of the communicator throws it
/// (the ranks agreed on the failure first, so all of them unwind together);
/// otherwise this rank alone may have failed while the others wait in a
/// collective call, and the caller must end the job (app::run_main aborts
/// with exit code 5).
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what, bool agreed = false) : std::runtime_error(what), agreed_(agreed) {}
  bool agreed() const { return agreed_; }

 private:
  bool agreed_ = false;
};

/// What a rank does when it alone fails inside a collective transfer (a
/// dataset write or read that failed on this rank): the other ranks are
/// then inside the collective call, and unwinding would close the file, a
/// collective call of its own, so the job would hang. The handler is called
/// with the error before anything unwinds and must not return (app::run_main
/// prints the message and calls MPI_Abort with exit code 5). Without a
/// handler (unit tests) the error is thrown.
using LocalFailureHandler = void (*)(const Error&);
void set_local_failure_handler(LocalFailureHandler h);

/// Element types of global datasets (stored little-endian).
template <class T>
concept Element = std::same_as<T, double> || std::same_as<T, std::uint64_t> || std::same_as<T, std::uint8_t>;

enum class ElementType { kFloat64, kUInt64, kUInt8, kOther };

template <Element T>
constexpr ElementType element_type_of() {
  if constexpr (std::same_as<T, double>)
    return ElementType::kFloat64;
  else if constexpr (std::same_as<T, std::uint64_t>)
    return ElementType::kUInt64;
  else
    return ElementType::kUInt8;
}
/// "float64", "uint64", "uint8", "other".
std::string_view to_string(ElementType t);

/// Shape and element type of a stored dataset.
struct DatasetInfo {
  std::vector<std::uint64_t> shape;  ///< empty for a scalar dataset
  ElementType type = ElementType::kOther;
  std::string type_name;  ///< as stored: "float64", "int32", "string", ...
  /// "float64 (100, 2)"
  std::string describe() const;
};

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Id() { reset(); }
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept;
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; returns the close call's status (negative on failure).
  herr_t reset() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

class PropertyList {
 public:
  /// File access through the MPI-IO driver on comm (collective metadata writes).
  static PropertyList file_access(const mpi::Comm& comm);
  /// Dataset transfer with H5FD_MPIO_COLLECTIVE.
  static PropertyList collective_transfer();
  /// Contiguous dataset, no fill values written (every row is written once).
  static PropertyList dataset_create();

  hid_t hid() const { return id_.get(); }

 private:
  explicit PropertyList(Id id) : id_(std::move(id)) {}
  Id id_;
};

class Dataspace {
 public:
  static Dataspace scalar();
  static Dataspace simple(std::span<const std::uint64_t> dims);
  /// Selects rows [begin, begin + count) of a 1D or N x k space (count may be 0).
  void select_rows(std::uint64_t begin, std::uint64_t count);
  void select_none();
  std::vector<std::uint64_t> dims() const;

  hid_t hid() const { return id_.get(); }
  explicit Dataspace(Id id) : id_(std::move(id)) {}

 private:
  Id id_;
};

class Group;

/// A scalar attribute's value as stored: signed integers as int64, unsigned
/// ones as uint64, floats as double, strings as text.
using AttributeValue = std::variant<std::int64_t, std::uint64_t, double, std::string>;

/// An HDF5 object that carries attributes: a file's root group, a group or a
/// dataset.
class Object {
 public:
  hid_t hid() const { return id_.get(); }
  const std::string& file_name() const { return file_; }
  /// Absolute path inside the file ("/", "/particles", "/particles/id").
  const std::string& path() const { return path_; }

  /// Scalar attributes; writing replaces an existing attribute of that name.
  void write_attribute(std::string_view name, double value) const;
  void write_attribute(std::string_view name, std::uint64_t value) const;
  void write_attribute(std::string_view name, int value) const;
  void write_attribute(std::string_view name, std::string_view value) const;
  void write_attribute(std::string_view name, const char* value) const {
    write_attribute(name, std::string_view(value));
  }
  bool has_attribute(std::string_view name) const;
  /// T is double, std::uint64_t, int or std::string; integer attributes read
  /// as any integer T whose range holds the value, float only as double.
  template <class T>
  T read_attribute(std::string_view name) const;
  /// The names of this object's attributes, sorted.
  std::vector<std::string> attribute_names() const;
  /// A scalar attribute of any number type or a string, as stored (an
  /// attribute of another class or with more than one value throws).
  AttributeValue read_attribute_value(std::string_view name) const;

 protected:
  Object(Id id, std::string file, std::string path)
      : id_(std::move(id)), file_(std::move(file)), path_(std::move(path)) {}
  Id id_;
  std::string file_;
  std::string path_;
};

class Dataset : public Object {
 public:
  DatasetInfo info() const;
  Dataspace space() const;
  /// Where a contiguous dataset's data starts in the file (bytes), or nothing
  /// when it has no contiguous storage (chunked, compact, not allocated).
  std::optional<std::uint64_t> file_offset() const;
  /// Bytes of the file the dataset's data takes.
  std::uint64_t storage_bytes() const;

  /// Collective. This rank's rows [begin, begin + data.size() / row_size),
  /// row-major, row_size = product of the dataset's dims after the first.
  /// The element type must match the dataset's (no conversion).
  template <Element T>
  void write_rows(std::uint64_t begin, std::span<const T> data) const;
  /// Collective. Reads rows [begin, begin + out.size() / row_size) into out.
  template <Element T>
  void read_rows(std::uint64_t begin, std::span<T> out) const;

  Dataset(Id id, std::string file, std::string path)
      : Object(std::move(id), std::move(file), std::move(path)) {}

 private:
  std::uint64_t row_size() const;
};

/// A file's root group or a group: where datasets, groups and attributes live.
class Location : public Object {
 public:
  /// Absolute path of the child `name`.
  std::string child_path(std::string_view name) const;

  /// True if a link `name` (may contain '/') exists below this location.
  bool exists(std::string_view name) const;
  Group create_group(std::string_view name) const;
  Group open_group(std::string_view name) const;

  /// Creates a dataset of `type` with `shape` (1D: {N}; rows of k: {N, k}).
  Dataset create_dataset(std::string_view name, ElementType type, std::span<const std::uint64_t> shape) const;
  /// Throws if `name` does not exist or is not a dataset.
  Dataset open_dataset(std::string_view name) const;
  DatasetInfo dataset_info(std::string_view name) const;
  /// The size of the file this location is in (bytes, as HDF5 sees it).
  std::uint64_t file_size() const;

 protected:
  Location(Id id, std::string file, std::string path)
      : Object(std::move(id), std::move(file), std::move(path)) {}
};

class Group : public Location {
 public:
  Group(Id id, std::string file, std::string path)
      : Location(std::move(id), std::move(file), std::move(path)) {}
};

enum class Access { kReadOnly, kReadWrite };

/// A file opened collectively on a communicator with the MPI-IO driver.
class File : public Location {
 public:
  /// Collective. Creates (truncates) `path`.
  static File create(const mpi::Comm& comm, const std::string& path);
  /// Collective. Opens an existing file.
  static File open(const mpi::Comm& comm, const std::string& path, Access access = Access::kReadOnly);
  /// Collective. Flushes and closes; throws if that fails or if groups or
  /// datasets of this file are still open. The destructor closes quietly.
  void close();

 private:
  File(Id id, std::string file) : Location(std::move(id), std::move(file), "/") {}
};

/// This rank's rows of a global dataset: [begin, begin + count) of total.
struct Slab {
  std::uint64_t begin = 0;
  std::uint64_t count = 0;
  std::uint64_t total = 0;
  std::uint64_t end() const { return begin + count; }
};
/// Collective. Rows in rank order: begin = exscan of the local counts.
Slab exscan_slab(const mpi::Comm& comm, std::uint64_t local_rows);
/// A reader's split of `total` rows: contiguous, in rank order, the first
/// total % P ranks one row more than the others. No communication.
Slab even_slab(const mpi::Comm& comm, std::uint64_t total);

/// Collective. Creates dataset `name` with slab.total rows of `components`
/// values (components == 1: shape {N}; else {N, components}) and writes this
/// rank's slab.count rows from `data` (row-major, slab.count * components).
template <Element T>
void write_rows(const Location& loc, const mpi::Comm& comm, std::string_view name, const Slab& slab,
                std::span<const T> data, std::size_t components = 1);
/// Collective. As above with the slab from exscan_slab(data.size() / components).
template <Element T>
void write_rows(const Location& loc, const mpi::Comm& comm, std::string_view name, std::span<const T> data,
                std::size_t components = 1);

/// Collective. Checks that dataset `name` has element type T and shape {N}
/// (components == 1) or {N, components}, and 0 <= begin <= end <= N on every
/// rank, then reads rows [begin, end) into out ((end - begin) * components).
/// Returns N. Every rank throws if any rank's check fails.
template <Element T>
std::uint64_t read_rows(const Location& loc, const mpi::Comm& comm, std::string_view name,
                        std::uint64_t begin, std::uint64_t end, std::span<T> out, std::size_t components = 1);
template <Element T>
std::vector<T> read_rows(const Location& loc, const mpi::Comm& comm, std::string_view name,
                         std::uint64_t begin, std::uint64_t end, std::size_t components = 1);

/// Collective. Rank 0 creates the missing parent folders of `path`; every
/// rank throws if that fails.
void create_parent_directories(const mpi::Comm& comm, const std::string& path);
/// Collective, after `from` is closed. Rank 0 renames `from` to `to`,
/// replacing `to`; no rank returns before the rename is done; every rank
/// throws if it failed. With writing to `from` first, a crash never leaves a
/// half-written file under the name `to`.
void rename_on_root(const mpi::Comm& comm, const std::string& from, const std::string& to);

}  // namespace sph::io
