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
                                                  "ranks_written", "particles"};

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

/// The particle count of a checkpoint's datasets, checked against each other
/// and against the `particles` attribute.
template <int Dim>
std::uint64_t check_datasets(const Location& root, const std::string& path) {
  if (!root.exists(kParticlesGroup)) fail(path, "missing group '/" + std::string(kParticlesGroup) + "'");
  const Group g = root.open_group(kParticlesGroup);
  std::optional<std::uint64_t> rows;
  std::string rows_from;
  for (const FieldDataset& d : particle_datasets<Dim>(kCheckpoint)) {
    const std::string where = g.child_path(d.name);
    if (d.optional && !g.exists(d.name)) continue;  // written only by runs that use it
    if (!g.exists(d.name)) fail(path, "missing dataset " + in_quotes(where));
    const DatasetInfo info = g.dataset_info(d.name);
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
  }
  const auto particles = root.read_attribute<std::uint64_t>("particles");
  if (rows && particles != *rows)
    fail(path, "attribute 'particles' = " + std::to_string(particles) +
                   " disagrees with the datasets, which hold " + std::to_string(*rows) + " rows");
  return particles;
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
                   std::to_string(kOldestCheckpointFormatVersion) + ") only");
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

/// Checks everything read_checkpoint() promises to check, in the order a
/// reader would want to hear about it, and returns the stored state (the
/// scalars `wanted`) and the particle count. Only reads metadata; throws
/// io::Error naming `path`. Compatibility: see the header.
template <int Dim>
CheckpointState check_checkpoint(const Location& root, const std::string& path,
                                 const std::string& expected_case,
                                 const std::vector<CheckpointScalar>& wanted, std::uint64_t& particles) {
  if (!root.has_attribute("format")) fail(path, "missing attribute 'format': not a splitsph checkpoint");
  const auto format = root.read_attribute<std::string>("format");
  if (format != kFormat)
    fail(path, "not a splitsph checkpoint: attribute 'format' is " + in_quotes(format) + ", expected " +
                   in_quotes(kFormat));
  CheckpointState st;
  st.format_version = check_format_version(root, path);
  for (const std::string_view name : kLayoutAttributes)
    if (!root.has_attribute(name)) fail(path, "missing attribute " + in_quotes(name));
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
  particles = check_datasets<Dim>(root, path);
  return st;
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
    std::uint64_t particles = 0;
    (void)check_checkpoint<Dim>(*file, path, expected_case, wanted, particles);
  } catch (const Error& e) {
    return e.what();
  }
  return {};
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
  try {
    File file = File::create(comm, tmp);
    file.write_attribute("format", kFormat);
    file.write_attribute("format_version", kCheckpointFormatVersion);
    file.write_attribute("code_version",
                         st.code_version.empty() ? std::string(sph::version()) : st.code_version);
    file.write_attribute("case_name", st.case_name);
    file.write_attribute("parameters", st.parameters);
    file.write_attribute("dimension", Dim);
    file.write_attribute("ranks_written", comm.size());
    file.write_attribute("particles", particles);
    for (const CheckpointScalar& sc : st.scalars)
      std::visit([&](auto v) { file.write_attribute(sc.name, v); }, sc.value);
    {
      const Group g = file.create_group(kParticlesGroup);
      write_particle_fields(g, comm, ps, kCheckpoint);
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
  CheckpointState st;
  std::uint64_t particles = 0;
  std::string error;
  try {
    file.emplace(File::open(comm, path));
    st = check_checkpoint<Dim>(*file, path, expected_case, scalars, particles);
  } catch (const Error& e) {
    error = e.what();
  }
  if (comm.any(!error.empty())) {
    if (error.empty()) error = prefix(path) + "reading failed on another rank";
    throw Error(error, true);
  }
  error.clear();
  try {
    const Slab slab = even_slab(comm, particles);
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
  return st;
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
