// Checkpoints: one HDF5 file per checkpoint, written collectively by all
// ranks (global datasets at exscan offsets, the same layer and field list as
// snapshots: every field with FieldUse kCheckpoint, at full precision), so
// that any number of ranks can read it back (even slabs, then migration
// through the domain map). Written to a temporary name, flushed, closed and
// renamed; a crash never leaves a half file under a checkpoint's name.
//
// File layout:
//   /                     attributes: format ("splitsph-checkpoint"),
//                         format_version (int), code_version, case_name,
//                         parameters (resolved case, YAML text), dimension,
//                         ranks_written, particles (uint64), the caller's
//                         scalars (CheckpointState::scalars: one float64 or
//                         uint64 attribute each, under its own name), and
//                         attribute_checksums (text: a line "NAME 0xHASH" per
//                         other root attribute, sorted by name, then
//                         "attribute_checksums 0xHASH" of the lines before)
//   /particles/<field>    every kCheckpoint field of ParticleSet, with the
//                         attribute checksum (uint64): io/checksum.hpp
//
// Verification (format_version 5 on): every root attribute against its
// line, none missing and none added; every dataset's data lies inside the
// file and has the size its shape needs; after the read, every dataset's
// checksum, summed over the ranks' slabs (so any rank count verifies a file
// written on any other). A mismatch is an io::Error naming the file and the
// attribute or dataset, agreed on every rank. Older formats carry no
// checksums: they are read unverified (CheckpointState::verified false).
//
// The io layer does not know what the scalars mean: the run passes them as
// a list of names and values (app/run_state.hpp holds the run's list and
// names them as run.json does).
//
// Compatibility: a checkpoint is read when its format_version is between
// kOldestCheckpointFormatVersion and kCheckpointFormatVersion, whatever
// code_version wrote it; code_version is recorded for people and never
// compared. A scalar whose name changed since an older format carries its
// old name (CheckpointScalar::format3_name). Bump kCheckpointFormatVersion
// when the layout or the meaning of a stored value changes.
//
// Fault injection: if the environment variable
// SPLITSPH_CHECKPOINT_DELAY_SECONDS is set (a number >= 0), write_checkpoint
// sleeps that long on every rank after writing the datasets into the .tmp
// file and before flushing, closing and renaming it (rank 0 says so on
// stderr), so that a test can SIGKILL a run in the middle of a checkpoint
// write and check that the previous checkpoint is intact and that
// latest_checkpoint() ignores the .tmp. Any other value is an io::Error.
#pragma once

#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "io/hdf5_file.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"

namespace sph::io {

/// 2: waves, ..., mass_left added; 3: merging; 4: the run's scalars named as
/// in run.json (time -> simulated_time, step -> steps, waves ->
/// refinement_waves, particles_moved -> particles_moved_by_rebalance); 5:
/// checksums (attribute_checksums, each dataset's checksum).
inline constexpr int kCheckpointFormatVersion = 5;
/// The first format_version with checksums.
inline constexpr int kFirstChecksummedFormatVersion = 5;
/// The oldest format_version read_checkpoint() still reads (its scalars by
/// their format3_name).
inline constexpr int kOldestCheckpointFormatVersion = 3;
/// Environment variable of the fault injection above.
inline constexpr const char* kCheckpointDelayVariable = "SPLITSPH_CHECKPOINT_DELAY_SECONDS";

/// One scalar of the run's state: a root attribute `name` holding a float64
/// or a uint64.
struct CheckpointScalar {
  std::string name;
  std::variant<double, std::uint64_t> value;
  /// Reading only: the attribute's name in a format_version 3 file, where it
  /// was another (empty: the same name).
  std::string format3_name;
};

/// Everything besides the particle fields that a run needs to continue bit
/// for bit.
struct CheckpointState {
  std::string case_name;
  std::string parameters;  ///< resolved parameters (YAML text)
  std::string code_version;
  std::vector<CheckpointScalar> scalars;          ///< names unique, none a layout attribute above
  int format_version = kCheckpointFormatVersion;  ///< read_checkpoint(): the file's
  /// read_checkpoint(): the file carried checksums and they all matched
  /// (false for a format without them, which is read unverified).
  bool verified = false;
};

/// Collective. Writes `path` (via path + ".tmp" and a rename on rank 0),
/// creating missing parent folders. The owned entries [0, n_owned) of `ps`
/// are written; an empty st.code_version writes sph::version(). H5Fflush
/// (which syncs the file through MPI-IO) before the close; no rank returns
/// before the rename is done. On failure every rank throws and the .tmp is
/// removed. A scalar name that is empty, repeated or one of the layout's own
/// attributes is a std::invalid_argument before anything is written.
template <int Dim>
void write_checkpoint(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& ps,
                      const CheckpointState& st);

/// Collective. Validates the file (its root attributes' checksums, format,
/// format_version, dimension, case_name == expected_case, every scalar of
/// `scalars` present with its type, every dataset present with the right
/// shape and type and its data inside the file, counts consistent), reads an
/// even slab of the particles into `ps` (owned entries only) and verifies
/// every dataset's checksum. `scalars` names the scalars to read and their types (the
/// values are ignored); the result holds them in the same order with the
/// file's values. Throws io::Error naming the file and what is wrong, on
/// every rank (never a hang on some ranks): rank 0 checks the file alone
/// first, the ranks agree, then all read. An empty `expected_case` accepts
/// any case. Non-checkpoint fields of `ps` are zero.
template <int Dim>
CheckpointState read_checkpoint(const mpi::Comm& comm, const std::string& path,
                                const std::string& expected_case, ParticleSet<Dim>& ps,
                                const std::vector<CheckpointScalar>& scalars);

/// Every checkpoint_<digits>.h5 in `dir` (regular files; *.tmp and other
/// names ignored), newest (highest number) first, as dir/name; empty if none
/// or no such folder. No check of their contents. Plain file system, no MPI.
std::vector<std::string> checkpoint_files(const std::string& dir);

/// "checkpoint_NNNNNN.h5" (at least six digits) for checkpoint number `index`.
std::string checkpoint_name(std::uint64_t index);

/// The newest complete checkpoint in `dir` (checkpoint_<digits>.h5, newest
/// by number, that opens as HDF5 and has the format attribute; *.tmp and
/// other names ignored), as dir/name, or "" if none (or no such folder).
/// Plain file system and HDF5's POSIX driver, no MPI; call on any rank.
std::string latest_checkpoint(const std::string& dir);

/// Removes all but the newest `keep` complete checkpoints in `dir` (rank 0
/// only): every checkpoint_<digits>.h5 numbered below the oldest one kept
/// goes; damaged files newer than that and *.tmp stay. keep <= 0 removes
/// nothing. A removal that fails is a warning on stderr, never a throw (it
/// runs on rank 0 alone, mid-run).
void prune_checkpoints(const std::string& dir, int keep);

}  // namespace sph::io
