#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <utility>
#include <variant>

#include "io/checksum.hpp"
#include "io/snapshot.hpp"
#include "src/version.hpp"

namespace sph::io {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kFormat = "splitsph-checkpoint";
constexpr const char* kDelayVariable = kCheckpointDelayVariable;

// The layout's own root attributes; a scalar of the state may not take one
// of these names.
constexpr std::string_view kLayoutAttributes[] = {"format",        "format_version", "code_version",
                                                  "case_name",     "parameters",     "dimension",
                                                  "ranks_written", "particles",      "attribute_checksums"};
/// The root attribute that holds the other root attributes' hashes, and each
/// particle dataset's checksum attribute (format_version 5 on).
constexpr std::string_view kAttributeChecksums = "attribute_checksums";
constexpr std::string_view kDatasetChecksum = "checksum";

std::string prefix(const std::string& path) { return "sph::io: checkpoint '" + path + "': "; }

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw Error(prefix(path) + what); }

std::string in_quotes(std::string_view s) {
  std::string r;
  r.reserve(s.size() + 2);
  r.append(1, '\'').append(s).append(1, '\'');
  return r;
}

/// The innermost message of HDF5's error stack (then cleared).
std::string hdf5_message() {
  std::string msg;
  auto innermost = [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
    if (n != 0) return 0;
    auto& s = *static_cast<std::string*>(out);
    if (e->desc != nullptr) s = e->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

/// A file opened read-only with HDF5's default (POSIX, one process) driver:
/// latest_checkpoint() and rank 0's check before the collective open use it,
/// so neither needs the other ranks.
class PlainFile : public Location {
 public:
  static std::optional<PlainFile> open(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported, not printed
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return std::nullopt;
    return PlainFile(Id(f, H5Fclose), path);
  }

 private:
  PlainFile(Id id, std::string file) : Location(std::move(id), std::move(file), "/") {}
};

/// Bytes of one element of a dataset's type.
std::uint64_t element_bytes(ElementType t) { return t == ElementType::kUInt8 ? 1 : 8; }

/// A dataset's data lies inside the file and takes the bytes its shape
/// needs: damaged metadata can point a read anywhere, and a read past the
/// end fails inside the collective transfer, where it cannot be agreed on.
void check_extent(const Location& root, const Dataset& ds, const DatasetInfo& info, const std::string& path) {
  std::uint64_t need = element_bytes(info.type);
  for (const std::uint64_t d : info.shape) need *= d;
  const std::uint64_t bytes = ds.storage_bytes();
  if (bytes != need)
    fail(path, "dataset " + in_quotes(ds.path()) + " stores " + std::to_string(bytes) + " bytes, its shape " +
                   info.describe() + " needs " + std::to_string(need) + " (damaged metadata)");
  if (need == 0) return;
  const std::optional<std::uint64_t> at = ds.file_offset();
  if (!at) fail(path, "dataset " + in_quotes(ds.path()) + " has no contiguous storage (damaged metadata?)");
  const std::uint64_t size = root.file_size();
  if (*at > size || need > size - *at)
    fail(path, "dataset " + in_quotes(ds.path()) + ": its data, " + std::to_string(need) +
                   " bytes from byte " + std::to_string(*at) + ", lies past the end of the file (" +
                   std::to_string(size) + " bytes; damaged metadata or a truncated file)");
}

/// The particle count of a checkpoint's datasets, checked against each other
/// and against the `particles` attribute; each dataset's data inside the
/// file; with `checksums`, each dataset's stored checksum into `stored`.
template <int Dim>
std::uint64_t check_datasets(const Location& root, const std::string& path, bool checksums,
                             std::vector<checksum::NamedChecksum>& stored) {
  if (!root.exists(kParticlesGroup)) fail(path, "missing group '/" + std::string(kParticlesGroup) + "'");
  const Group g = root.open_group(kParticlesGroup);
  std::optional<std::uint64_t> rows;
  std::string rows_from;
  for (const FieldDataset& d : particle_datasets<Dim>(kCheckpoint)) {
    const std::string where = g.child_path(d.name);
    if (d.optional && !g.exists(d.name)) continue;  // written only by runs that use it
    if (!g.exists(d.name)) fail(path, "missing dataset " + in_quotes(where));
    const Dataset ds = g.open_dataset(d.name);
    const DatasetInfo info = ds.info();
    const bool shape_ok = d.components == 1 ? info.shape.size() == 1
                                            : info.shape.size() == 2 &&
                                                  info.shape[1] == static_cast<std::uint64_t>(d.components);
    if (info.type != d.type || !shape_ok)
      fail(path, "dataset " + in_quotes(where) + " is " + info.describe() + ", expected " +
                     std::string(to_string(d.type)) +
                     (d.components == 1 ? " (N,)" : " (N, " + std::to_string(d.components) + ")"));
    if (!rows) {
      rows = info.shape[0];
      rows_from = where;
    } else if (*rows != info.shape[0]) {
      fail(path, "datasets disagree on the particle count: " + in_quotes(where) + " has " +
                     std::to_string(info.shape[0]) + " rows, " + in_quotes(rows_from) + " has " +
                     std::to_string(*rows));
    }
    check_extent(root, ds, info, path);
    if (checksums) {
      if (!ds.has_attribute(kDatasetChecksum))
        fail(path, "dataset " + in_quotes(where) + " has no attribute " + in_quotes(kDatasetChecksum));
      stored.push_back({d.name, ds.read_attribute<std::uint64_t>(kDatasetChecksum)});
    }
  }
  const auto particles = root.read_attribute<std::uint64_t>("particles");
  if (rows && particles != *rows)
    fail(path, "attribute 'particles' = " + std::to_string(particles) +
                   " disagrees with the datasets, which hold " + std::to_string(*rows) + " rows");
  return particles;
}

/// The text of attribute_checksums for the root attributes `attrs`.
std::string attribute_checksums_text(std::vector<std::pair<std::string, AttributeValue>> attrs) {
  std::sort(attrs.begin(), attrs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string body;
  for (const auto& [name, value] : attrs)
    body += name + " " + checksum::hex(checksum::attribute_hash(name, value)) + "\n";
  const std::string self(kAttributeChecksums);
  return body + self + " " + checksum::hex(checksum::attribute_hash(self, body)) + "\n";
}

/// Checks every root attribute against attribute_checksums: each listed one
/// present with its hash, none unlisted. Throws io::Error naming the first
/// attribute that differs.
void verify_root_attributes(const Location& root, const std::string& path) {
  const auto text = root.read_attribute<std::string>(kAttributeChecksums);
  const std::string self = std::string(kAttributeChecksums) + " ";
  const std::size_t last = text.rfind(self);
  const std::string body = last == std::string::npos ? std::string() : text.substr(0, last);
  if (last == std::string::npos || (last > 0 && text[last - 1] != '\n') ||
      text.substr(last) != self + checksum::hex(checksum::attribute_hash(kAttributeChecksums, body)) + "\n")
    fail(path, "attribute " + in_quotes(kAttributeChecksums) +
                   " fails its own checksum (the attribute was changed after the file was written)");
  std::vector<std::string> listed;
  for (std::size_t at = 0; at < body.size();) {
    const std::size_t end = body.find('\n', at), space = body.find(' ', at);
    if (end == std::string::npos || space == std::string::npos || space > end)
      fail(path, "attribute " + in_quotes(kAttributeChecksums) + " is malformed");
    const std::string name = body.substr(at, space - at), stored = body.substr(space + 1, end - space - 1);
    at = end + 1;
    listed.push_back(name);
    if (!root.has_attribute(name))
      fail(path, "attribute " + in_quotes(name) + " is missing (" + std::string(kAttributeChecksums) +
                     " lists it: removed or renamed after the file was written)");
    const std::string computed =
        checksum::hex(checksum::attribute_hash(name, root.read_attribute_value(name)));
    if (computed != stored)
      fail(path, "attribute " + in_quotes(name) + " fails its checksum (stored " + stored +
                     ", its value gives " + computed + "): changed after the file was written");
  }
  for (const std::string& name : root.attribute_names())
    if (name != kAttributeChecksums && std::find(listed.begin(), listed.end(), name) == listed.end())
      fail(path, "attribute " + in_quotes(name) + " is not in " + in_quotes(kAttributeChecksums) +
                     ": added or renamed after the file was written");
}

/// format_version, read first: a newer layout may well lack the others.
int check_format_version(const Location& root, const std::string& path) {
  if (!root.has_attribute("format_version")) fail(path, "missing attribute 'format_version'");
  const int version = root.read_attribute<int>("format_version");
  if (version < kOldestCheckpointFormatVersion || version > kCheckpointFormatVersion)
    fail(path, "format_version " + std::to_string(version) + " written by splitsph " +
                   (root.has_attribute("code_version") ? root.read_attribute<std::string>("code_version")
                                                       : std::string("(unknown)")) +
                   ", this splitsph " + std::string(sph::version()) + " reads format_version " +
                   std::to_string(kCheckpointFormatVersion) + " (and the older " +
                   std::to_string(kOldestCheckpointFormatVersion) + " to " +
                   std::to_string(kCheckpointFormatVersion - 1) + ") only");
  return version;
}

/// The scalars `wanted` (names and types) with the values stored in a file of
/// format_version `version`.
std::vector<CheckpointScalar> read_scalars(const Location& root, const std::string& path, int version,
                                           const std::vector<CheckpointScalar>& wanted) {
  std::vector<CheckpointScalar> out = wanted;
  for (CheckpointScalar& s : out) {
    const std::string& name = version == 3 && !s.format3_name.empty() ? s.format3_name : s.name;
    if (!root.has_attribute(name)) fail(path, "missing attribute " + in_quotes(name));
    if (std::holds_alternative<double>(s.value))
      s.value = root.read_attribute<double>(name);
    else
      s.value = root.read_attribute<std::uint64_t>(name);
  }
  return out;
}

/// What check_checkpoint() found: the stored state, the particle count, and
/// each dataset's stored checksum (empty for a format without them).
struct Checked {
  CheckpointState st;
  std::uint64_t particles = 0;
  std::vector<checksum::NamedChecksum> stored;
};

/// Checks everything read_checkpoint() promises to check before the read, in
/// the order a reader would want to hear about it (the checksums of the root
/// attributes first: a damaged value is reported as damage, not as another
/// case or format), and returns what it found. Only reads metadata; throws
/// io::Error naming `path`. Compatibility: see the header.
template <int Dim>
Checked check_checkpoint(const Location& root, const std::string& path, const std::string& expected_case,
                         const std::vector<CheckpointScalar>& wanted) {
  Checked r;
  CheckpointState& st = r.st;
  st.verified = root.has_attribute(kAttributeChecksums);
  if (st.verified) verify_root_attributes(root, path);
  if (!root.has_attribute("format")) fail(path, "missing attribute 'format': not a splitsph checkpoint");
  const auto format = root.read_attribute<std::string>("format");
  if (format != kFormat)
    fail(path, "not a splitsph checkpoint: attribute 'format' is " + in_quotes(format) + ", expected " +
                   in_quotes(kFormat));
  st.format_version = check_format_version(root, path);
  for (const std::string_view name : kLayoutAttributes)
    if (name != kAttributeChecksums && !root.has_attribute(name))
      fail(path, "missing attribute " + in_quotes(name));
  if (st.format_version >= kFirstChecksummedFormatVersion && !st.verified)
    fail(path, "missing attribute " + in_quotes(kAttributeChecksums) + " (format_version " +
                   std::to_string(st.format_version) + " always has it)");
  const int dim = root.read_attribute<int>("dimension");
  if (dim != Dim)
    fail(path, "dimension " + std::to_string(dim) + " (a " + std::to_string(dim) +
                   "D checkpoint), this run is " + std::to_string(Dim) + "D");
  st.case_name = root.read_attribute<std::string>("case_name");
  if (!expected_case.empty() && st.case_name != expected_case)
    fail(path,
         "written by case " + in_quotes(st.case_name) + ", this run is case " + in_quotes(expected_case));
  st.parameters = root.read_attribute<std::string>("parameters");
  st.code_version = root.read_attribute<std::string>("code_version");
  (void)root.read_attribute<int>("ranks_written");  // any rank count may read it; checked for its type
  st.scalars = read_scalars(root, path, st.format_version, wanted);
  r.particles = check_datasets<Dim>(root, path, st.verified, r.stored);
  return r;
}

/// The scalars' names are unique and none is a layout attribute's (the same
/// verdict on every rank: all pass the same list).
void check_scalar_names(const std::vector<CheckpointScalar>& scalars) {
  std::vector<std::string_view> seen(std::begin(kLayoutAttributes), std::end(kLayoutAttributes));
  for (const CheckpointScalar& s : scalars) {
    if (s.name.empty()) throw std::invalid_argument("sph::io::write_checkpoint: a scalar without a name");
    if (std::find(seen.begin(), seen.end(), s.name) != seen.end())
      throw std::invalid_argument("sph::io::write_checkpoint: scalar name " + in_quotes(s.name) +
                                  " repeated or taken by the layout");
    seen.push_back(s.name);
  }
}

/// Rank 0's check with the POSIX driver: distinguishes a missing file, a
/// file that is not HDF5, and one HDF5 cannot open (truncated, damaged).
/// Returns the error message, empty when the checkpoint is sound.
template <int Dim>
std::string precheck(const std::string& path, const std::string& expected_case,
                     const std::vector<CheckpointScalar>& wanted) {
  try {
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(path, "no such file");
    if (!fs::is_regular_file(path, ec)) fail(path, "not a regular file");
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
#if H5_VERSION_GE(1, 12, 0)
    const htri_t hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
    const htri_t hdf5 = H5Fis_hdf5(path.c_str());
#endif
    if (hdf5 <= 0) {
      H5Eclear2(H5E_DEFAULT);
      fail(path, "not an HDF5 file (no HDF5 signature)");
    }
    const std::optional<PlainFile> file = PlainFile::open(path);
    if (!file) {
      const std::string detail = hdf5_message();
      const bool truncated = detail.find("truncated") != std::string::npos;
      fail(path, std::string(truncated ? "truncated file (a copy or write that did not finish?)"
                                       : "damaged HDF5 file, cannot be opened") +
                     (detail.empty() ? "" : ": HDF5 says: " + detail));
    }
    (void)check_checkpoint<Dim>(*file, path, expected_case, wanted);
  } catch (const Error& e) {
    // Our own checks name the file; an HDF5 call that failed on the file's
    // metadata says so first.
    const std::string what = e.what();
    if (what.starts_with(prefix(path))) return what;
    constexpr std::string_view io = "sph::io: ";
    return prefix(path) + "damaged HDF5 file, its metadata cannot be read: " +
           (what.starts_with(io) ? what.substr(io.size()) : what);
  }
  return {};
}

/// Collective. Compares each dataset's checksum over the slabs just read
/// into `ps` with the stored one; throws the same io::Error on every rank
/// for the first that differs (in the field list's order: id first, whose
/// damage changes every dataset's sum).
template <int Dim>
void verify_datasets(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& ps,
                     const std::vector<checksum::NamedChecksum>& stored) {
  std::vector<checksum::NamedChecksum> sums = checksum::particle_checksums(ps, kCheckpoint);
  std::vector<std::uint64_t> v;
  for (const auto& s : sums) v.push_back(s.value);
  checksum::sum_over_ranks(comm, v);
  for (std::size_t i = 0; i < sums.size(); ++i) {
    const auto it = std::find_if(stored.begin(), stored.end(),
                                 [&](const checksum::NamedChecksum& s) { return s.name == sums[i].name; });
    if (it == stored.end()) continue;  // an optional field the file does not hold (read as zeros)
    if (it->value != v[i])
      throw Error(prefix(path) + "dataset " +
                      in_quotes("/" + std::string(kParticlesGroup) + "/" + sums[i].name) +
                      " fails its checksum (stored " + checksum::hex(it->value) + ", its data gives " +
                      checksum::hex(v[i]) + "): its data changed after the file was written",
                  true);
  }
}

/// Seconds to sleep inside write_checkpoint (fault injection), 0 if unset.
double injected_delay(const mpi::Comm& comm) {
  const char* text = std::getenv(kDelayVariable);
  double delay = 0;
  bool bad = false;
  if (text != nullptr && *text != '\0') {
    char* end = nullptr;
    delay = std::strtod(text, &end);
    bad = *end != '\0' || !std::isfinite(delay) || delay < 0;
  }
  if (comm.any(bad))
    throw Error(std::string("sph::io: write_checkpoint: ") + kDelayVariable + "=" +
                    (text != nullptr && bad ? in_quotes(text) : std::string("... on another rank")) +
                    " is not a number of seconds >= 0",
                true);
  return delay;
}

/// Makes a rename durable: fsync of the folder (best effort; not every file
/// system supports it, and the checkpoint itself is already on disk).
void sync_folder(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  const int fd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  (void)::fsync(fd);
  (void)::close(fd);
}

/// checkpoint_<digits>.h5 in `dir` (no .tmp, no other names), newest first.
std::vector<std::pair<std::uint64_t, std::string>> numbered_checkpoints(const std::string& dir) {
  std::vector<std::pair<std::uint64_t, std::string>> r;
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    constexpr std::string_view head = "checkpoint_", tail = ".h5";
    if (name.size() <= head.size() + tail.size() || !name.starts_with(head) || !name.ends_with(tail))
      continue;
    const std::string_view digits =
        std::string_view(name).substr(head.size(), name.size() - head.size() - tail.size());
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    std::uint64_t n = 0;
    const auto [p, err] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (err != std::errc() || p != digits.data() + digits.size()) continue;
    std::error_code fec;
    if (!it->is_regular_file(fec)) continue;
    r.emplace_back(n, it->path().string());
  }
  std::sort(r.begin(), r.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return r;
}

/// Opens as HDF5 (so neither truncated nor damaged) and says it is a checkpoint.
bool is_complete_checkpoint(const std::string& path) {
  try {
    const std::optional<PlainFile> file = PlainFile::open(path);
    if (!file) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    return file->has_attribute("format") && file->read_attribute<std::string>("format") == kFormat;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace

std::string checkpoint_name(std::uint64_t index) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "checkpoint_%06llu.h5", static_cast<unsigned long long>(index));
  return buf;
}

template <int Dim>
void write_checkpoint(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& ps,
                      const CheckpointState& st) {
  check_scalar_names(st.scalars);
  const double delay = injected_delay(comm);
  const std::string tmp = path + ".tmp";
  create_parent_directories(comm, path);
  const std::uint64_t particles = comm.sum(static_cast<std::uint64_t>(ps.n_owned));
  // The root attributes as the reader reads them back (an int as int64),
  // so that their hashes in attribute_checksums are the reader's.
  std::vector<std::pair<std::string, AttributeValue>> attrs = {
      {"format", std::string(kFormat)},
      {"format_version", std::int64_t{kCheckpointFormatVersion}},
      {"code_version", st.code_version.empty() ? std::string(sph::version()) : st.code_version},
      {"case_name", st.case_name},
      {"parameters", st.parameters},
      {"dimension", std::int64_t{Dim}},
      {"ranks_written", std::int64_t{comm.size()}},
      {"particles", particles}};
  for (const CheckpointScalar& sc : st.scalars)
    attrs.emplace_back(sc.name, std::visit([](auto v) { return AttributeValue(v); }, sc.value));
  // Each dataset's checksum: this rank's rows, summed over the ranks.
  std::vector<checksum::NamedChecksum> sums = checksum::particle_checksums(ps, kCheckpoint);
  {
    std::vector<std::uint64_t> v;
    for (const auto& c : sums) v.push_back(c.value);
    checksum::sum_over_ranks(comm, v);
    for (std::size_t i = 0; i < v.size(); ++i) sums[i].value = v[i];
  }
  try {
    File file = File::create(comm, tmp);
    for (const auto& [name, value] : attrs)
      std::visit(
          [&]<class T>(const T& v) {
            if constexpr (std::is_same_v<T, std::int64_t>)
              file.write_attribute(name, static_cast<int>(v));  // small: format_version, dimension, ranks
            else
              file.write_attribute(name, v);
          },
          value);
    file.write_attribute(kAttributeChecksums, attribute_checksums_text(attrs));
    {
      const Group g = file.create_group(kParticlesGroup);
      write_particle_fields(g, comm, ps, kCheckpoint);
      for (const auto& c : sums) g.open_dataset(c.name).write_attribute(kDatasetChecksum, c.value);
    }
    if (delay > 0) {
      if (comm.root())
        std::fprintf(stderr, "splitsph: %s: sleeping %g s before closing '%s'\n", kDelayVariable, delay,
                     tmp.c_str());
      std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    }
    // Collective; with the MPI-IO driver this also syncs the file to disk
    // (MPI_File_sync), so the rename below publishes complete data.
    if (H5Fflush(file.hid(), H5F_SCOPE_GLOBAL) < 0) fail(tmp, "cannot flush: " + hdf5_message());
    file.close();
  } catch (...) {
    // This rank's file is closed by the unwinding; leave no .tmp behind. (No
    // collective call here: the ranks may not all have failed.)
    if (comm.root()) {
      std::error_code ec;
      fs::remove(tmp, ec);
    }
    throw;
  }
  // Rank 0 renames; no rank returns before that is done (rename_on_root agrees
  // on the outcome with an allreduce, which is the barrier).
  rename_on_root(comm, tmp, path);
  if (comm.root()) sync_folder(path);
}

template <int Dim>
CheckpointState read_checkpoint(const mpi::Comm& comm, const std::string& path,
                                const std::string& expected_case, ParticleSet<Dim>& ps,
                                const std::vector<CheckpointScalar>& scalars) {
  // 1. Rank 0 checks the file alone; every rank throws its verdict. Nothing
  //    collective happens on a bad file, so nothing can hang.
  const std::string root_error = comm.root() ? precheck<Dim>(path, expected_case, scalars) : std::string();
  if (comm.any(!root_error.empty())) throw Error(comm.broadcast(root_error), true);

  // 2. Collective open and read. Each rank repeats the (metadata-only) checks
  //    to get the state; the ranks agree before the collective reads.
  std::optional<File> file;
  Checked c;
  std::string error;
  try {
    file.emplace(File::open(comm, path));
    c = check_checkpoint<Dim>(*file, path, expected_case, scalars);
  } catch (const Error& e) {
    error = e.what();
  }
  if (comm.any(!error.empty())) {
    if (error.empty()) error = prefix(path) + "reading failed on another rank";
    throw Error(error, true);
  }
  error.clear();
  try {
    const Slab slab = even_slab(comm, c.particles);
    {
      const Group g = file->open_group(kParticlesGroup);
      read_particle_fields(g, comm, ps, kCheckpoint, slab.begin, slab.end());
    }
    file->close();
  } catch (const Error& e) {
    error = e.what();
  }
  if (comm.any(!error.empty())) {
    if (error.empty()) error = prefix(path) + "reading failed on another rank";
    throw Error(error, true);
  }
  // 3. The datasets' checksums: every rank's slab, summed over the ranks.
  //    The sums and the stored values are the same on every rank, and so is
  //    the verdict.
  if (c.st.verified) verify_datasets(comm, path, ps, c.stored);
  return c.st;
}

std::vector<std::string> checkpoint_files(const std::string& dir) {
  std::vector<std::string> r;
  for (auto& [number, path] : numbered_checkpoints(dir)) r.push_back(std::move(path));
  return r;
}

std::string latest_checkpoint(const std::string& dir) {
  for (const auto& [number, path] : numbered_checkpoints(dir))
    if (is_complete_checkpoint(path)) return path;
  return {};
}

void prune_checkpoints(const std::string& dir, int keep) {
  if (keep <= 0) return;
  // Keep the newest `keep` complete checkpoints; remove every checkpoint
  // older than the oldest one kept (damaged ones among the newest stay, for
  // a person to look at). A damaged newest file never costs a good one.
  const auto all = numbered_checkpoints(dir);
  int kept = 0;
  std::size_t i = 0;
  for (; i < all.size() && kept < keep; ++i)
    if (is_complete_checkpoint(all[i].second)) ++kept;
  for (; i < all.size(); ++i) {
    // A warning, not a throw: this runs on rank 0 alone in the middle of a
    // run, and an old checkpoint that stays is no reason to stop it.
    std::error_code ec;
    fs::remove(all[i].second, ec);
    if (ec)
      std::fprintf(stderr, "splitsph: warning: prune_checkpoints: cannot remove '%s': %s\n",
                   all[i].second.c_str(), ec.message().c_str());
  }
}

#define SPH_IO_INSTANTIATE(D)                                                                           \
  template void write_checkpoint<D>(const mpi::Comm&, const std::string&, const ParticleSet<D>&,        \
                                    const CheckpointState&);                                            \
  template CheckpointState read_checkpoint<D>(const mpi::Comm&, const std::string&, const std::string&, \
                                              ParticleSet<D>&, const std::vector<CheckpointScalar>&);
SPH_IO_INSTANTIATE(2)
SPH_IO_INSTANTIATE(3)
#undef SPH_IO_INSTANTIATE

}  // namespace sph::io
