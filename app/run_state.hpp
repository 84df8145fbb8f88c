// The run's state besides the particles: time, step, the output schedule and
// every counter, in one object (RunState) with one member list
// (run_state_fields()) that says, per member, its name and how it behaves.
// The checkpoint's root attributes, the restore and run.json all go through
// that list, so a counter has one name in all three and a new one is one
// member and one line of the list.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "io/checkpoint.hpp"
#include "src/decomposition.hpp"

namespace sph::app {

/// Wall-clock seconds per phase on this rank.
struct PhaseTimes {
  double neighbour = 0, pairs = 0, integration = 0, halo = 0, migration = 0, rebalance = 0, refine = 0,
         output = 0, probes = 0, merge = 0;
};

/// Every member is either the same on every rank (global) or this rank's
/// part of a sum (RunStateField::Scope::kRankSum); see run_state_fields().
struct RunState {
  // --- time and schedule
  double simulated_time = 0;  ///< [s]
  double dt = 0;              ///< the next step's dt [s]
  std::uint64_t steps = 0;
  double particle_steps = 0;           ///< sum over steps of the particles advanced
  std::uint64_t snapshot_index = 0;    ///< the next snapshot's number
  double next_snapshot = 0;            ///< [s]
  double last_snapshot_time = -1;      ///< [s]; -1: none yet
  std::uint64_t checkpoint_index = 0;  ///< the next checkpoint's number
  double next_checkpoint = 0;          ///< [s]
  // --- particles
  std::uint64_t particles = 0;       ///< global count now
  double imbalance = 1;              ///< max/mean cost over ranks, at the last diagnostics
  std::uint64_t wall_crossings = 0;  ///< this rank's part
  std::uint64_t particles_left = 0;  ///< through open sides; this rank's part
  double mass_left = 0;              ///< their mass [kg/m in 2D, kg in 3D]; this rank's part
  // --- refinement and coarsening
  std::uint64_t particles_split = 0, splits_refused_near_wall = 0;
  std::uint64_t refinement_waves = 0;  ///< waves that split something
  std::uint64_t particles_merged = 0;  ///< merged parents
  std::uint64_t merge_waves = 0;
  std::uint64_t merges_across_ranks = 0;  ///< groups with siblings on more than one rank
  std::uint64_t merges_by_adoption = 0;   ///< of particles_merged, groups of orphans
  std::uint64_t next_origin = 0;          ///< the next fresh original id (refine::adopt)
  double merge_energy_change = 0, merge_angular_momentum_change = 0;  ///< sums over all merges
  double merge_energy_change_wave_max = 0, merge_angular_momentum_change_wave_max = 0;  ///< |one wave|
  // --- decomposition
  bool rebalance_pending = false;  ///< a wave's rebalance waits for the next evaluation
  std::uint64_t rebalances = 0, particles_moved_by_rebalance = 0;
  double last_rebalance_imbalance_before = 1, last_rebalance_imbalance_after = 1;
  std::uint64_t last_rebalance_moved = 0;
  double last_rebalance_seconds = 0;
  // --- wall clock: seconds of the jobs before this one (from the checkpoint)
  double refine_seconds = 0, rebalance_seconds = 0, merge_seconds = 0;

  /// The figures of the last rebalance attempted (last_rebalance_*).
  void set_last_rebalance(const RebalanceStats& st);
};

/// One member of RunState and how it behaves.
struct RunStateField {
  /// Where the value lives across ranks.
  enum class Scope {
    kGlobal,   ///< the same on every rank
    kRankSum,  ///< each rank holds its part; the total is the sum (a restore puts it on rank 0)
  };
  /// What the value depends on, besides the physics: a restart test compares
  /// kPhysical values to the bit and leaves the others out.
  enum class Basis {
    kPhysical,       ///< the same on any number of ranks and across a restart
    kDecomposition,  ///< counts of the decomposition's work: differ with the rank count
    kWallClock,      ///< wall-clock seconds
    kJobs,           ///< depends on how the run was cut into jobs (the checkpoint's own number)
  };
  using Member = std::variant<double RunState::*, std::uint64_t RunState::*, bool RunState::*>;

  /// The one name: the checkpoint attribute's and run.json's key. A dot
  /// nests it in run.json ("last_rebalance.moved" is {"last_rebalance":
  /// {"moved": ...}}); the checkpoint attribute spells the dot as '_'.
  const char* name;
  Member member;
  Scope scope;
  Basis basis;
  bool checkpoint;  ///< stored in checkpoints and restored from them
  bool summary;     ///< written to run.json
  /// kWallClock and set: the member holds the seconds before this job; the
  /// value written adds this job's phase seconds (max over ranks).
  double PhaseTimes::*phase = nullptr;
  /// The attribute's name in checkpoints of format_version 3, where it was another.
  const char* format3_name = nullptr;

  /// The checkpoint attribute's name: `name` with '.' as '_'.
  std::string attribute() const;
};

/// RunState's members, in the order run.json lists them.
std::span<const RunStateField> run_state_fields();

/// A field's value as a double or a uint64 (bool: 0 or 1).
std::variant<double, std::uint64_t> get(const RunState& s, const RunStateField& f);
void set(RunState& s, const RunStateField& f, std::variant<double, std::uint64_t> v);

/// Collective: the state as the whole run sees it, on every rank: kRankSum
/// members summed over ranks (one reduction each, as the diagnostics do),
/// and the wall-clock members with this job's phase seconds (max over
/// ranks) added.
template <int Dim>
RunState run_totals(const RunState& local, const PhaseTimes& times, const Decomposition<Dim>& decomp);

/// The checkpointed members of `totals` (from run_totals), one scalar each.
std::vector<io::CheckpointScalar> checkpoint_scalars(const RunState& totals);
/// What read_checkpoint() is asked for: every checkpointed member's name and
/// type (and its format_version 3 name).
std::vector<io::CheckpointScalar> checkpoint_request();
/// The checkpointed members from the scalars read (in checkpoint_request()'s
/// order); kRankSum totals go to rank 0 (`root`), the other ranks' parts
/// are 0. Members not checkpointed keep their values.
void restore_from(RunState& s, const std::vector<io::CheckpointScalar>& scalars, bool root);

}  // namespace sph::app
