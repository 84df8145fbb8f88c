#include "io/hdf5_file.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "src/fault.hpp"

namespace sph::io {

namespace {

/// HDF5 prints its error stack to stderr by default; the exceptions carry the
/// message instead. (Not a thread-safe HDF5 build: one setting per process.)
void quiet_hdf5() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

/// The innermost entry of the current HDF5 error stack, then clears it.
std::string hdf5_detail() {
  std::string detail;
  auto innermost = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    if (n != 0) return 0;
    auto& s = *static_cast<std::string*>(out);
    char minor[160] = {};
    if (H5Eget_msg(e->min_num, nullptr, minor, sizeof minor) > 0) s = minor;
    if (e->desc != nullptr && *e->desc != '\0') s += s.empty() ? e->desc : std::string(" (") + e->desc + ")";
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail;
}

std::string q(std::string_view path) {
  std::string r;
  r.reserve(path.size() + 2);
  r.append(1, '\'').append(path).append(1, '\'');
  return r;
}

std::string in_file(std::string_view file) {
  return file.empty() ? std::string() : " in file '" + std::string(file) + "'";
}

/// `object` is a description with its own quotes: "'/particles/id'".
[[noreturn]] void fail(std::string_view file, std::string_view object, std::string_view operation) {
  std::string msg = "sph::io: cannot " + std::string(operation) + " " + std::string(object) + in_file(file);
  const std::string detail = hdf5_detail();
  if (!detail.empty()) msg += ": " + detail;
  throw Error(msg);
}

template <class R>
R check(R r, std::string_view file, std::string_view object, std::string_view operation) {
  if (r < 0) fail(file, object, operation);
  return r;
}

/// Error with no HDF5 stack behind it (a check of ours); `agreed`: thrown on
/// every rank after an agreement.
[[noreturn]] void fail_plain(std::string_view file, std::string_view object, const std::string& what,
                             bool agreed = false) {
  throw Error("sph::io: " + std::string(object) + in_file(file) + ": " + what, agreed);
}

LocalFailureHandler g_local_failure = nullptr;

/// A failure of this rank alone inside a collective call: the handler, else a throw.
[[noreturn]] void fail_local(std::string_view file, std::string_view object, const std::string& what) {
  const Error e("sph::io: " + std::string(object) + in_file(file) + ": " + what);
  if (g_local_failure != nullptr) g_local_failure(e);
  throw e;
}

/// SPLITSPH_FAULT=io:RANK[:NAME] (src/fault.hpp): true once, for the first
/// dataset write on that rank of the world communicator into a file whose
/// name contains NAME.
bool injected_write_failure(const std::string& file) {
  static bool used = false;
  if (used) return false;
  const FaultSpec& f = fault_spec();
  if (!f.io) return false;
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != f.io_rank || file.find(f.io_file) == std::string::npos) return false;
  used = true;
  return true;
}

template <Element T>
hid_t memory_type() {
  if constexpr (std::same_as<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::same_as<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else
    return H5T_NATIVE_UINT8;
}

hid_t file_type(ElementType t) {
  switch (t) {
    case ElementType::kFloat64:
      return H5T_IEEE_F64LE;
    case ElementType::kUInt64:
      return H5T_STD_U64LE;
    case ElementType::kUInt8:
      return H5T_STD_U8LE;
    case ElementType::kOther:
      break;
  }
  throw Error("sph::io: no HDF5 file type for ElementType::kOther");
}

/// Classifies an HDF5 datatype; `name` gets a readable spelling.
ElementType classify(hid_t type, std::string& name) {
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (cls) {
    case H5T_FLOAT:
      name = "float" + std::to_string(bits);
      return bits == 64 ? ElementType::kFloat64 : ElementType::kOther;
    case H5T_INTEGER: {
      const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
      name = (is_signed ? "int" : "uint") + std::to_string(bits);
      if (is_signed) return ElementType::kOther;
      return bits == 64 ? ElementType::kUInt64 : bits == 8 ? ElementType::kUInt8 : ElementType::kOther;
    }
    case H5T_STRING:
      name = "string";
      break;
    case H5T_COMPOUND:
      name = "compound";
      break;
    case H5T_ENUM:
      name = "enum";
      break;
    case H5T_ARRAY:
      name = "array";
      break;
    case H5T_VLEN:
      name = "vlen";
      break;
    default:
      name = "other";
      break;
  }
  return ElementType::kOther;
}

std::string shape_string(const std::vector<std::uint64_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

std::string expected_string(ElementType t, std::size_t components) {
  return std::string(to_string(t)) + (components == 1 ? " (N,)" : " (N, " + std::to_string(components) + ")");
}

}  // namespace

std::string_view to_string(ElementType t) {
  switch (t) {
    case ElementType::kFloat64:
      return "float64";
    case ElementType::kUInt64:
      return "uint64";
    case ElementType::kUInt8:
      return "uint8";
    case ElementType::kOther:
      break;
  }
  return "other";
}

std::string DatasetInfo::describe() const { return type_name + " " + shape_string(shape); }

// --- Id ------------------------------------------------------------------------

Id& Id::operator=(Id&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = std::exchange(o.id_, H5I_INVALID_HID);
    close_ = o.close_;
  }
  return *this;
}

herr_t Id::reset() noexcept {
  herr_t r = 0;
  if (id_ >= 0 && close_ != nullptr) r = close_(id_);
  id_ = H5I_INVALID_HID;
  return r;
}

// --- property lists, dataspaces ------------------------------------------------

PropertyList PropertyList::file_access(const mpi::Comm& comm) {
  quiet_hdf5();
  Id p(check(H5Pcreate(H5P_FILE_ACCESS), "", "file access list", "create"), H5Pclose);
  check(H5Pset_fapl_mpio(p.get(), comm.raw(), MPI_INFO_NULL), "", "file access list", "set MPI-IO driver on");
  check(H5Pset_coll_metadata_write(p.get(), true), "", "file access list",
        "set collective metadata writes on");
  return PropertyList(std::move(p));
}

PropertyList PropertyList::collective_transfer() {
  quiet_hdf5();
  Id p(check(H5Pcreate(H5P_DATASET_XFER), "", "transfer list", "create"), H5Pclose);
  check(H5Pset_dxpl_mpio(p.get(), H5FD_MPIO_COLLECTIVE), "", "transfer list", "set collective transfer on");
  return PropertyList(std::move(p));
}

PropertyList PropertyList::dataset_create() {
  quiet_hdf5();
  Id p(check(H5Pcreate(H5P_DATASET_CREATE), "", "dataset creation list", "create"), H5Pclose);
  check(H5Pset_fill_time(p.get(), H5D_FILL_TIME_NEVER), "", "dataset creation list", "set fill time on");
  return PropertyList(std::move(p));
}

Dataspace Dataspace::scalar() {
  quiet_hdf5();
  return Dataspace(Id(check(H5Screate(H5S_SCALAR), "", "scalar dataspace", "create"), H5Sclose));
}

Dataspace Dataspace::simple(std::span<const std::uint64_t> dims) {
  quiet_hdf5();
  std::vector<hsize_t> d(dims.begin(), dims.end());
  return Dataspace(
      Id(check(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), "",
               "dataspace " + shape_string(std::vector<std::uint64_t>(dims.begin(), dims.end())), "create"),
         H5Sclose));
}

std::vector<std::uint64_t> Dataspace::dims() const {
  const int n = check(H5Sget_simple_extent_ndims(hid()), "", "dataspace", "get rank of");
  std::vector<hsize_t> d(static_cast<std::size_t>(n));
  if (n > 0) check(H5Sget_simple_extent_dims(hid(), d.data(), nullptr), "", "dataspace", "get extent of");
  return {d.begin(), d.end()};
}

void Dataspace::select_rows(std::uint64_t begin, std::uint64_t count) {
  if (count == 0) {
    select_none();
    return;
  }
  const auto d = dims();
  std::vector<hsize_t> start(d.size(), 0), n(d.begin(), d.end());
  start.at(0) = begin;
  n.at(0) = count;
  check(H5Sselect_hyperslab(hid(), H5S_SELECT_SET, start.data(), nullptr, n.data(), nullptr), "", "dataspace",
        "select rows of");
}

void Dataspace::select_none() { check(H5Sselect_none(hid()), "", "dataspace", "clear selection of"); }

// --- Dataset -------------------------------------------------------------------

Dataspace Dataset::space() const {
  return Dataspace(Id(check(H5Dget_space(hid()), file_, q(path_), "get dataspace of"), H5Sclose));
}

DatasetInfo Dataset::info() const {
  DatasetInfo r;
  r.shape = space().dims();
  Id type(check(H5Dget_type(hid()), file_, q(path_), "get type of"), H5Tclose);
  r.type = classify(type.get(), r.type_name);
  return r;
}

std::optional<std::uint64_t> Dataset::file_offset() const {
  const haddr_t at = H5Dget_offset(hid());
  if (at == HADDR_UNDEF) {
    H5Eclear2(H5E_DEFAULT);  // not an error: no contiguous storage
    return std::nullopt;
  }
  return static_cast<std::uint64_t>(at);
}

std::uint64_t Dataset::storage_bytes() const { return H5Dget_storage_size(hid()); }

std::uint64_t Dataset::row_size() const {
  const auto d = space().dims();
  if (d.empty()) fail_plain(file_, q(path_), "is a scalar dataset, expected rows");
  std::uint64_t n = 1;
  for (std::size_t i = 1; i < d.size(); ++i) n *= d[i];
  return n;
}

namespace {

/// Collective transfer of this rank's rows [begin, begin + n_values / row_size).
void transfer(const Dataset& ds, bool write, std::uint64_t begin, std::uint64_t row_size,
              std::size_t n_values, hid_t mem_type, void* buf) {
  const char* op = write ? "write" : "read";
  if (row_size == 0 || n_values % row_size != 0)
    fail_plain(ds.file_name(), q(ds.path()),
               std::string(op) + " of " + std::to_string(n_values) +
                   " values: not a whole number of rows of " + std::to_string(row_size));
  const std::uint64_t rows = n_values / row_size;
  Dataspace file_space = ds.space();
  const std::uint64_t n_total = file_space.dims().at(0);
  if (begin + rows > n_total)
    fail_plain(ds.file_name(), q(ds.path()),
               std::string(op) + " of rows [" + std::to_string(begin) + ", " + std::to_string(begin + rows) +
                   ") past its " + std::to_string(n_total) + " rows");
  file_space.select_rows(begin, rows);
  const std::uint64_t mem_dim = std::max<std::uint64_t>(n_values, 1);
  Dataspace mem_space = Dataspace::simple(std::span(&mem_dim, 1));
  if (rows == 0) mem_space.select_none();
  // A rank without rows still joins the collective call; HDF5 wants a buffer.
  unsigned char dummy[8] = {};
  if (rows == 0) buf = dummy;
  if (write && injected_write_failure(ds.file_name()))
    fail_local(ds.file_name(), q(ds.path()),
               "cannot write rows of dataset: fault injected by SPLITSPH_FAULT");
  const PropertyList xfer = PropertyList::collective_transfer();
  const herr_t r = write ? H5Dwrite(ds.hid(), mem_type, mem_space.hid(), file_space.hid(), xfer.hid(), buf)
                         : H5Dread(ds.hid(), mem_type, mem_space.hid(), file_space.hid(), xfer.hid(), buf);
  if (r < 0) {
    const std::string detail = hdf5_detail();
    fail_local(ds.file_name(), q(ds.path()),
               "cannot " + std::string(op) + " rows of dataset" + (detail.empty() ? "" : ": " + detail));
  }
}

void check_type(const Dataset& ds, ElementType want) {
  const DatasetInfo info = ds.info();
  if (info.type != want)
    fail_plain(ds.file_name(), q(ds.path()),
               "has element type " + info.type_name + ", expected " + std::string(to_string(want)));
}

}  // namespace

template <Element T>
void Dataset::write_rows(std::uint64_t begin, std::span<const T> data) const {
  check_type(*this, element_type_of<T>());
  transfer(*this, true, begin, row_size(), data.size(), memory_type<T>(), const_cast<T*>(data.data()));
}

template <Element T>
void Dataset::read_rows(std::uint64_t begin, std::span<T> out) const {
  check_type(*this, element_type_of<T>());
  transfer(*this, false, begin, row_size(), out.size(), memory_type<T>(), out.data());
}

void set_local_failure_handler(LocalFailureHandler h) { g_local_failure = h; }

// --- Location ------------------------------------------------------------------

std::string Location::child_path(std::string_view name) const {
  if (!name.empty() && name.front() == '/') return std::string(name);
  return path_ == "/" ? "/" + std::string(name) : path_ + "/" + std::string(name);
}

bool Location::exists(std::string_view name) const {
  if (name.empty()) return false;
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = name.find('/', pos + 1);
    const std::string prefix(name.substr(0, slash));
    if (prefix != "/") {
      const htri_t e = check(H5Lexists(hid(), prefix.c_str(), H5P_DEFAULT), file_, q(child_path(prefix)),
                             "check existence of");
      if (e == 0) return false;
    }
    if (slash == std::string_view::npos) return true;
    pos = slash;
  }
}

Group Location::create_group(std::string_view name) const {
  const std::string n(name), p = child_path(name);
  return Group(Id(check(H5Gcreate2(hid(), n.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file_, q(p),
                        "create group"),
                  H5Gclose),
               file_, p);
}

Group Location::open_group(std::string_view name) const {
  const std::string n(name), p = child_path(name);
  if (!exists(name)) fail_plain(file_, q(p), "group not found");
  return Group(Id(check(H5Gopen2(hid(), n.c_str(), H5P_DEFAULT), file_, q(p), "open group"), H5Gclose), file_,
               p);
}

Dataset Location::create_dataset(std::string_view name, ElementType type,
                                 std::span<const std::uint64_t> shape) const {
  const std::string n(name), p = child_path(name);
  const Dataspace space = Dataspace::simple(shape);
  const PropertyList dcpl = PropertyList::dataset_create();
  return Dataset(Id(check(H5Dcreate2(hid(), n.c_str(), file_type(type), space.hid(), H5P_DEFAULT, dcpl.hid(),
                                     H5P_DEFAULT),
                          file_, q(p), "create dataset"),
                    H5Dclose),
                 file_, p);
}

Dataset Location::open_dataset(std::string_view name) const {
  const std::string n(name), p = child_path(name);
  if (!exists(name)) fail_plain(file_, q(p), "dataset not found");
  H5O_info_t oinfo;
  check(H5Oget_info_by_name(hid(), n.c_str(), &oinfo, H5P_DEFAULT), file_, q(p), "get object info of");
  if (oinfo.type != H5O_TYPE_DATASET) fail_plain(file_, q(p), "is not a dataset");
  return Dataset(Id(check(H5Dopen2(hid(), n.c_str(), H5P_DEFAULT), file_, q(p), "open dataset"), H5Dclose),
                 file_, p);
}

DatasetInfo Location::dataset_info(std::string_view name) const { return open_dataset(name).info(); }

std::uint64_t Location::file_size() const {
  Id file(check(H5Iget_file_id(hid()), file_, q(path_), "get the file of"), H5Fclose);
  hsize_t size = 0;
  check(H5Fget_filesize(file.get(), &size), file_, q(path_), "get the size of the file of");
  return size;
}

namespace {

std::string attr_object(const Object& loc, std::string_view name) {
  return "attribute " + q(name) + " of " + q(loc.path());
}

void write_attr(const Object& loc, std::string_view name, hid_t ftype, hid_t mtype, const void* buf) {
  const std::string n(name), obj = attr_object(loc, name);
  if (check(H5Aexists(loc.hid(), n.c_str()), loc.file_name(), obj, "check existence of") > 0)
    check(H5Adelete(loc.hid(), n.c_str()), loc.file_name(), obj, "delete old");
  const Dataspace space = Dataspace::scalar();
  Id attr(check(H5Acreate2(loc.hid(), n.c_str(), ftype, space.hid(), H5P_DEFAULT, H5P_DEFAULT),
                loc.file_name(), obj, "create"),
          H5Aclose);
  check(H5Awrite(attr.get(), mtype, buf), loc.file_name(), obj, "write");
  check(attr.reset(), loc.file_name(), obj, "close");
}

}  // namespace

void Object::write_attribute(std::string_view name, double value) const {
  write_attr(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
void Object::write_attribute(std::string_view name, std::uint64_t value) const {
  write_attr(*this, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}
void Object::write_attribute(std::string_view name, int value) const {
  write_attr(*this, name, H5T_STD_I32LE, H5T_NATIVE_INT, &value);
}
void Object::write_attribute(std::string_view name, std::string_view value) const {
  const std::string obj = attr_object(*this, name);
  Id type(check(H5Tcopy(H5T_C_S1), file_, obj, "copy string type for"), H5Tclose);
  check(H5Tset_size(type.get(), value.size() + 1), file_, obj, "set string size of");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), file_, obj, "set string padding of");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), file_, obj, "set character set of");
  const std::string buf(value);
  write_attr(*this, name, type.get(), type.get(), buf.c_str());
}

bool Object::has_attribute(std::string_view name) const {
  const std::string n(name);
  return check(H5Aexists(hid(), n.c_str()), file_, attr_object(*this, name), "check existence of") > 0;
}

template <class T>
T Object::read_attribute(std::string_view name) const {
  const std::string n(name), obj = attr_object(*this, name);
  if (!has_attribute(name)) fail_plain(file_, obj, "not found");
  Id attr(check(H5Aopen(hid(), n.c_str(), H5P_DEFAULT), file_, obj, "open"), H5Aclose);
  Id space(check(H5Aget_space(attr.get()), file_, obj, "get dataspace of"), H5Sclose);
  const hssize_t npoints = check(H5Sget_simple_extent_npoints(space.get()), file_, obj, "count values of");
  if (npoints != 1) fail_plain(file_, obj, "holds " + std::to_string(npoints) + " values, expected one");
  Id type(check(H5Aget_type(attr.get()), file_, obj, "get type of"), H5Tclose);
  std::string type_name;
  classify(type.get(), type_name);
  const H5T_class_t cls = H5Tget_class(type.get());

  if constexpr (std::same_as<T, std::string>) {
    if (cls != H5T_STRING) fail_plain(file_, obj, "is " + type_name + ", expected a string");
    const htri_t variable = check(H5Tis_variable_str(type.get()), file_, obj, "query string kind of");
    if (variable > 0) {
      char* s = nullptr;
      check(H5Aread(attr.get(), type.get(), &s), file_, obj, "read");
      std::string r = s != nullptr ? s : "";
      H5free_memory(s);
      return r;
    }
    std::string r(H5Tget_size(type.get()), '\0');
    check(H5Aread(attr.get(), type.get(), r.data()), file_, obj, "read");
    r.resize(std::min(r.size(), r.find('\0')));
    return r;
  } else if constexpr (std::same_as<T, double>) {
    if (cls != H5T_FLOAT) fail_plain(file_, obj, "is " + type_name + ", expected a float");
    double r = 0;
    check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &r), file_, obj, "read");
    return r;
  } else {
    static_assert(std::integral<T>);
    if (cls != H5T_INTEGER) fail_plain(file_, obj, "is " + type_name + ", expected an integer");
    if (H5Tget_sign(type.get()) == H5T_SGN_2) {
      std::int64_t r = 0;
      check(H5Aread(attr.get(), H5T_NATIVE_INT64, &r), file_, obj, "read");
      if (!std::in_range<T>(r)) fail_plain(file_, obj, "value " + std::to_string(r) + " out of range");
      return static_cast<T>(r);
    }
    std::uint64_t r = 0;
    check(H5Aread(attr.get(), H5T_NATIVE_UINT64, &r), file_, obj, "read");
    if (!std::in_range<T>(r)) fail_plain(file_, obj, "value " + std::to_string(r) + " out of range");
    return static_cast<T>(r);
  }
}

template double Object::read_attribute<double>(std::string_view) const;
template std::uint64_t Object::read_attribute<std::uint64_t>(std::string_view) const;
template int Object::read_attribute<int>(std::string_view) const;
template std::int64_t Object::read_attribute<std::int64_t>(std::string_view) const;
template std::string Object::read_attribute<std::string>(std::string_view) const;

std::vector<std::string> Object::attribute_names() const {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  hsize_t at = 0;
  check(H5Aiterate2(hid(), H5_INDEX_NAME, H5_ITER_INC, &at, collect, &names), file_, q(path_),
        "list the attributes of");
  std::sort(names.begin(), names.end());
  return names;
}

AttributeValue Object::read_attribute_value(std::string_view name) const {
  const std::string n(name), obj = attr_object(*this, name);
  H5T_class_t cls = H5T_NO_CLASS;
  bool is_signed = false;
  {
    if (!has_attribute(name)) fail_plain(file_, obj, "not found");
    Id attr(check(H5Aopen(hid(), n.c_str(), H5P_DEFAULT), file_, obj, "open"), H5Aclose);
    Id type(check(H5Aget_type(attr.get()), file_, obj, "get type of"), H5Tclose);
    cls = H5Tget_class(type.get());
    is_signed = cls == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_2;
  }
  switch (cls) {
    case H5T_STRING:
      return read_attribute<std::string>(name);
    case H5T_FLOAT:
      return read_attribute<double>(name);
    case H5T_INTEGER:
      if (is_signed) return read_attribute<std::int64_t>(name);
      return read_attribute<std::uint64_t>(name);
    default:
      fail_plain(file_, obj, "is neither a number nor a string");
  }
}

// --- File ----------------------------------------------------------------------

File File::create(const mpi::Comm& comm, const std::string& path) {
  const PropertyList fapl = PropertyList::file_access(comm);
  return File(
      Id(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.hid()), "", q(path), "create file"),
         H5Fclose),
      path);
}

File File::open(const mpi::Comm& comm, const std::string& path, Access access) {
  const PropertyList fapl = PropertyList::file_access(comm);
  const unsigned flags = access == Access::kReadOnly ? H5F_ACC_RDONLY : H5F_ACC_RDWR;
  return File(Id(check(H5Fopen(path.c_str(), flags, fapl.hid()), "", q(path), "open file"), H5Fclose), path);
}

void File::close() {
  if (!id_.valid()) return;
  const ssize_t open_objects =
      check(H5Fget_obj_count(
                hid(), H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR | H5F_OBJ_LOCAL),
            "", q(file_), "count open objects of file");
  if (open_objects > 0)
    fail_plain(
        "", "file " + q(file_),
        "cannot close: " + std::to_string(open_objects) + " groups, datasets or attributes still open");
  check(id_.reset(), "", q(file_), "close file");
}

// --- global datasets -----------------------------------------------------------

Slab exscan_slab(const mpi::Comm& comm, std::uint64_t local_rows) {
  return {comm.exscan(local_rows), local_rows, comm.sum(local_rows)};
}

Slab even_slab(const mpi::Comm& comm, std::uint64_t total) {
  const auto p = static_cast<std::uint64_t>(comm.size()), r = static_cast<std::uint64_t>(comm.rank());
  const std::uint64_t q = total / p, extra = total % p;
  return {r * q + std::min(r, extra), q + (r < extra ? 1 : 0), total};
}

template <Element T>
void write_rows(const Location& loc, const mpi::Comm& comm, std::string_view name, const Slab& slab,
                std::span<const T> data, std::size_t components) {
  const std::string p = q(loc.child_path(name));
  const bool bad = components == 0 || data.size() != slab.count * components;
  if (comm.any(bad))
    fail_plain(loc.file_name(), p,
               bad ? "write of " + std::to_string(data.size()) + " values, expected " +
                         std::to_string(slab.count) + " rows of " + std::to_string(components)
                   : std::string("another rank passed a wrong number of values"),
               true);
  std::vector<std::uint64_t> shape{slab.total};
  if (components != 1) shape.push_back(components);
  const Dataset ds = loc.create_dataset(name, element_type_of<T>(), shape);
  ds.write_rows(slab.begin, data);
}

template <Element T>
void write_rows(const Location& loc, const mpi::Comm& comm, std::string_view name, std::span<const T> data,
                std::size_t components) {
  const std::uint64_t rows = components == 0 ? 0 : data.size() / components;
  write_rows(loc, comm, name, exscan_slab(comm, rows), data, components);
}

template <Element T>
std::uint64_t read_rows(const Location& loc, const mpi::Comm& comm, std::string_view name,
                        std::uint64_t begin, std::uint64_t end, std::span<T> out, std::size_t components) {
  const Dataset ds = loc.open_dataset(name);
  const DatasetInfo info = ds.info();
  const bool shape_ok =
      components == 1 ? info.shape.size() == 1 : info.shape.size() == 2 && info.shape[1] == components;
  if (info.type != element_type_of<T>() || !shape_ok)
    fail_plain(
        ds.file_name(), q(ds.path()),
        "dataset has " + info.describe() + ", expected " + expected_string(element_type_of<T>(), components));
  const std::uint64_t n = info.shape[0];
  std::string local_error;
  if (begin > end || end > n)
    local_error = "rows [" + std::to_string(begin) + ", " + std::to_string(end) +
                  ") asked of a dataset with " + std::to_string(n) + " rows";
  else if (out.size() != (end - begin) * components)
    local_error = "read of " + std::to_string(end - begin) + " rows of " + std::to_string(components) +
                  " into a buffer of " + std::to_string(out.size());
  if (comm.any(!local_error.empty()))
    fail_plain(ds.file_name(), q(ds.path()),
               local_error.empty() ? std::string("another rank asked for an invalid row range") : local_error,
               true);
  ds.read_rows(begin, out);
  return n;
}

template <Element T>
std::vector<T> read_rows(const Location& loc, const mpi::Comm& comm, std::string_view name,
                         std::uint64_t begin, std::uint64_t end, std::size_t components) {
  std::vector<T> out(end >= begin ? (end - begin) * components : 0);
  read_rows(loc, comm, name, begin, end, std::span<T>(out), components);
  return out;
}

#define SPH_IO_INSTANTIATE(T)                                                                              \
  template void Dataset::write_rows<T>(std::uint64_t, std::span<const T>) const;                           \
  template void Dataset::read_rows<T>(std::uint64_t, std::span<T>) const;                                  \
  template void write_rows<T>(const Location&, const mpi::Comm&, std::string_view, const Slab&,            \
                              std::span<const T>, std::size_t);                                            \
  template void write_rows<T>(const Location&, const mpi::Comm&, std::string_view, std::span<const T>,     \
                              std::size_t);                                                                \
  template std::uint64_t read_rows<T>(const Location&, const mpi::Comm&, std::string_view, std::uint64_t,  \
                                      std::uint64_t, std::span<T>, std::size_t);                           \
  template std::vector<T> read_rows<T>(const Location&, const mpi::Comm&, std::string_view, std::uint64_t, \
                                       std::uint64_t, std::size_t);
SPH_IO_INSTANTIATE(double)
SPH_IO_INSTANTIATE(std::uint64_t)
SPH_IO_INSTANTIATE(std::uint8_t)
#undef SPH_IO_INSTANTIATE

// --- file-system steps done by rank 0 -----------------------------------------

namespace {

/// Rank 0's error message (empty: success) turned into a throw on every rank.
void throw_if_root_failed(const mpi::Comm& comm, const std::string& root_error) {
  if (!comm.any(!root_error.empty())) return;
  throw Error(comm.broadcast(root_error), true);
}

}  // namespace

void create_parent_directories(const mpi::Comm& comm, const std::string& path) {
  std::string error;
  if (comm.root()) {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (ec)
      error = "sph::io: cannot create folder '" + parent.string() + "' for '" + path + "': " + ec.message();
  }
  throw_if_root_failed(comm, error);
}

void rename_on_root(const mpi::Comm& comm, const std::string& from, const std::string& to) {
  std::string error;
  if (comm.root()) {
    std::error_code ec;
    std::filesystem::rename(from, to, ec);
    if (ec) error = "sph::io: cannot rename '" + from + "' to '" + to + "': " + ec.message();
  }
  throw_if_root_failed(comm, error);
}

}  // namespace sph::io
