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
//                         ranks_written, particles (uint64), and the scalars
//                         of CheckpointState below (one attribute each)
//   /particles/<field>    every kCheckpoint field of ParticleSet
//
// Compatibility: a checkpoint is read when its format_version equals
// kCheckpointFormatVersion, whatever code_version wrote it; code_version is
// recorded for people and never compared. Bump kCheckpointFormatVersion when
// the layout or the meaning of a stored value changes.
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
#include <vector>

#include "io/hdf5_file.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"

namespace sph::io {

inline constexpr int kCheckpointFormatVersion = 3;  ///< 2: waves, ..., mass_left added; 3: merging
/// Environment variable of the fault injection above.
inline constexpr const char* kCheckpointDelayVariable = "SPLITSPH_CHECKPOINT_DELAY_SECONDS";

/// Everything besides the particle fields that a run needs to continue bit
/// for bit.
struct CheckpointState {
  std::string case_name;
  std::string parameters;  ///< resolved parameters (YAML text)
  std::string code_version;
  double time = 0;
  double dt = 0;  ///< the next step's dt
  std::uint64_t step = 0;
  double particle_steps = 0;
  std::uint64_t wall_crossings = 0;
  std::uint64_t snapshot_index = 0;  ///< next snapshot's number
  double next_snapshot = 0;
  double last_snapshot_time = -1;
  std::uint64_t checkpoint_index = 0;  ///< next checkpoint's number
  double next_checkpoint = 0;
  std::uint64_t particles_split = 0;
  std::uint64_t rebalances = 0;
  std::uint64_t particles_moved = 0;
  double refine_seconds = 0, rebalance_seconds = 0;  ///< accumulated cost so far
  std::uint64_t waves = 0;                           ///< refinement waves that split something
  std::uint64_t splits_refused_near_wall = 0;
  std::uint64_t rebalance_pending = 0;  ///< 1: a wave's rebalance waits for the next evaluation
  std::uint64_t particles_left = 0;     ///< through open sides (global)
  double mass_left = 0;                 ///< their mass (global) [kg/m]
  /// The last rebalance's figures (run.json last_rebalance).
  double last_rebalance_before = 1, last_rebalance_after = 1, last_rebalance_seconds = 0;
  std::uint64_t last_rebalance_moved = 0;
  /// Coarsening (refinement.merge): counts and sums so far (global).
  std::uint64_t particles_merged = 0, merge_waves = 0, merges_by_adoption = 0;
  std::uint64_t next_origin = 0;  ///< the next fresh original id of an adopted group
  double merge_seconds = 0, merge_energy_change = 0, merge_angular_change = 0;
  double merge_energy_wave_max = 0, merge_angular_wave_max = 0;
};

/// Collective. Writes `path` (via path + ".tmp" and a rename on rank 0),
/// creating missing parent folders. The owned entries [0, n_owned) of `ps`
/// are written; an empty st.code_version writes sph::version(). H5Fflush
/// (which syncs the file through MPI-IO) before the close; no rank returns
/// before the rename is done. On failure every rank throws and the .tmp is
/// removed.
template <int Dim>
void write_checkpoint(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& ps,
                      const CheckpointState& st);

/// Collective. Validates the file (format, format_version, dimension,
/// case_name == expected_case, code compatibility, every dataset present with
/// the right shape and type, counts consistent) and reads an even slab of the
/// particles into `ps` (owned entries only). Throws io::Error naming the file
/// and what is wrong, on every rank (never a hang on some ranks): rank 0
/// checks the file alone first, the ranks agree, then all read. An empty
/// `expected_case` accepts any case. Non-checkpoint fields of `ps` are zero.
template <int Dim>
CheckpointState read_checkpoint(const mpi::Comm& comm, const std::string& path,
                                const std::string& expected_case, ParticleSet<Dim>& ps);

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
