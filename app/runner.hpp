// One run of a case: set-up, the time loop, outputs. Runner::step() shows
// every phase of a time step and every communication call in order.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mpi/comm.hpp"
#include "mpi/decomposition.hpp"
#include "src/boundary.hpp"
#include "src/cell_list.hpp"
#include "src/config.hpp"
#include "src/integrator.hpp"
#include "src/physics.hpp"
#include "src/probes.hpp"
#include "src/refine/refine.hpp"

namespace sph::app {

/// Exit codes of `splitsph run` (README "Exit codes and failures"). A
/// failure every rank sees alike (bad input, a blow-up, an agreed I/O error)
/// returns the code on every rank; a failure of one rank alone (its write
/// failed) prints its message from that rank and aborts the job with the
/// code (MPI_Abort; mpirun exits with it).
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,      ///< an unexpected error (a bug, out of memory)
  kExitBadInput = 2,      ///< case file, --set, SPLITSPH_FAULT, checkpoint given, too big for the machine
  kExitCheckpointed = 3,  ///< stopped early (signal, STOP file) after writing a checkpoint
  kExitBlowUp = 4,        ///< non-finite or out-of-range state; snapshots/blowup_NNNNNN.h5 written
  kExitIo = 5,            ///< an output could not be written
};

/// A blow-up, thrown on every rank together after the message was printed.
class BlowUpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunOptions {
  std::string case_file;
  std::string out_dir;  ///< default out/<case name>
  std::vector<std::string> overrides;
  int threads = 1;
  bool quiet = false;
  bool write_outputs = true;  ///< false: no files at all (tests, benchmarks)
  std::string restart;        ///< checkpoint to continue from, or "latest"
};

/// Wall-clock seconds per phase on this rank.
struct PhaseTimes {
  double neighbour = 0, pairs = 0, integration = 0, halo = 0, migration = 0, rebalance = 0, refine = 0,
         output = 0, probes = 0, merge = 0;
};

/// One run in Dim = 2 or 3 dimensions (explicitly instantiated for both in
/// runner.cpp; run_main picks the one the case's `dimension` names).
template <int D>
class Runner {
 public:
  static constexpr int Dim = D;
  using V = Vec<Dim>;

  Runner(const mpi::Comm& comm, const CaseConfig& cfg, const RunOptions& opt);
  ~Runner();
  /// Runs to time.end (or time.max_steps); writes every output. Returns 0
  /// when finished, kExitCheckpointed when stopped early by a signal or the
  /// stop file after writing a checkpoint.
  int run();

  // --- for tests and benchmarks ---
  void initialise();
  /// Continues from a checkpoint instead of the case's initial scene.
  void restore(const std::string& checkpoint);
  /// Writes checkpoints/checkpoint_NNNNNN.h5 (collective).
  void write_checkpoint();
  const std::string& out_dir() const { return out_; }
  void step();
  bool finished() const;
  const ParticleSet<Dim>& particles() const { return ps_; }
  const CaseConfig& config() const { return cfg_; }
  Decomposition<Dim>& decomposition() { return *decomp_; }
  double time() const { return time_; }
  std::uint64_t steps() const { return step_; }
  double dt() const { return dt_; }
  std::uint64_t wall_crossings() const { return wall_crossings_; }
  const PhaseTimes& times() const { return times_; }
  double particle_steps() const { return particle_steps_; }
  std::uint64_t particles_split() const { return particles_split_; }
  std::uint64_t particles_merged() const { return particles_merged_; }  ///< merged parents (global)
  double merge_energy_change() const { return merge_energy_change_; }   ///< kinetic energy, all waves [J]
  std::uint64_t rebalances() const { return rebalances_; }
  /// Front position Z [m] (global max), as written to surge_front.csv.
  double surge_front() const;
  /// Water height [m] at probe x (2D) or (x, y) (3D; y unused in 2D),
  /// global, as written to water_height.csv.
  double water_height(double x, double y = 0) const;
  /// The point probes (output.probes.points, in the case's order), as
  /// written to points.csv: the same on every rank, to the bit (collective).
  std::vector<ProbeValue<D>> point_probes() const;

 private:
  /// Halo exchange (fields `uses`, within halo_range), pressure of the halo
  /// copies, wall ghosts, cell list: the neighbours of the owned particles.
  /// The phases' seconds go to the given counters (nullptr: the caller's).
  void gather_neighbours(double halo_range, unsigned uses, double* halo_seconds, double* cell_seconds);
  void evaluate();  ///< gather_neighbours, pair loop; sets dt_next_
  /// Stores the owned particles in the (cell, id) order of the last
  /// evaluation's cell list (after drop_copies): the pair loop reads the
  /// fields through that order, so neighbours lie close in memory. At the
  /// start of a run and every kSortEvery steps (a step's order drifts little;
  /// a sort costs about as much as 5 % of a step). The results do not
  /// depend on the storage order (the sums run in (cell, id) order); the
  /// diagnostics' sums do to round-off, and a restart keeps the order of the
  /// checkpoint, so it continues them to the bit.
  void sort_owned();
  static constexpr std::uint64_t kSortEvery = 16;
  /// The cell list's cell size from the global smallest and largest h of the
  /// owned particles (CellList::default_cell_size): the same on every rank
  /// and after a restart. Called whenever h can have changed.
  void update_cell_size();
  void refine_wave();  ///< refinement criterion, splits, then a rebalance if the load moved
  void merge_wave();   ///< calm counters, sibling merges, then a rebalance if the load moved
  void rebalance(bool force);
  void write_diagnostics();
  void write_probes();
  void write_snapshot();
  /// Blow-up check of the owned particles after the drift (one pass, one
  /// reduction), before any float-to-int cast of a position; throws
  /// BlowUpError on every rank after writing snapshots/blowup_NNNNNN.h5.
  void check_blowup(double dt);
  void progress(bool force);
  void write_summary(double wall);
  double next_stop() const;

  const mpi::Comm& comm_;
  CaseConfig cfg_;
  RunOptions opt_;
  std::string out_;
  TaitEos eos_;
  PhysicsParams phys_;
  Walls<Dim> walls_;
  V g_;
  double h_max_ = 0, range_ = 0;
  double cell_size_ = 1;  ///< update_cell_size()
  /// The run uses the decomposition through its interface (src/decomposition.hpp);
  /// only the constructor names the implementation (mpi::BlockDecomposition).
  std::unique_ptr<Decomposition<Dim>> decomp_;
  ParticleSet<Dim> ps_;
  CellList<Dim> cells_;
  PairLoop<Dim> loop_;

  double time_ = 0, dt_ = 0, dt_next_ = 0;
  std::uint64_t step_ = 0;
  double particle_steps_ = 0;
  std::uint64_t wall_crossings_ = 0;
  std::uint64_t particles_left_ = 0;  ///< through open sides (this rank's count)
  double mass_left_ = 0;
  std::uint64_t global_particles_ = 0;
  double next_snapshot_ = 0;
  double last_snapshot_time_ = -1;
  std::uint64_t checkpoint_index_ = 0;
  double next_checkpoint_ = 0;
  std::chrono::steady_clock::time_point last_checkpoint_wall_;
  double refine_seconds_before_ = 0, rebalance_seconds_before_ = 0;  ///< from a restart
  void open_outputs(bool append);
  bool stop_requested();
  std::string stop_path_;  ///< OUT/STOP
  std::uint64_t snapshot_index_ = 0;
  double imbalance_ = 1;
  bool refining_ = false;
  bool rebalance_pending_ = false;
  refine::Params refine_;
  std::uint64_t particles_split_ = 0, refused_wall_ = 0, waves_ = 0;
  std::uint64_t particles_merged_ = 0, merge_waves_ = 0;  ///< global
  /// Merged groups with siblings on more than one rank (global; depends on
  /// the decomposition, so not in checkpoints: counted since this job began).
  std::uint64_t merges_across_ranks_ = 0;
  std::uint64_t adopted_ = 0;      ///< of particles_merged_, groups of orphans (global)
  std::uint64_t next_origin_ = 0;  ///< the next fresh original id (refine::adopt); global
  double merge_energy_change_ = 0, merge_angular_change_ = 0;      ///< global sums over all merges
  double merge_energy_wave_max_ = 0, merge_angular_wave_max_ = 0;  ///< largest |change| of one wave
  double merge_seconds_before_ = 0;                                ///< from a restart
  int level_columns_ = 1;                     ///< diagnostics.csv particles_level_0 .. level_columns_ - 1
  std::vector<double> diag_sums_, diag_row_;  ///< write_diagnostics scratch (no allocation per row)
  std::uint64_t rebalances_ = 0, particles_moved_ = 0;
  RebalanceStats last_rebalance_;
  PhaseTimes times_;
  std::chrono::steady_clock::time_point start_, last_progress_;

  struct Outputs;
  std::unique_ptr<Outputs> io_;
};

extern template class Runner<2>;
extern template class Runner<3>;

/// `splitsph run`: returns the process exit code.
int run_main(const mpi::Comm& comm, const RunOptions& opt);

}  // namespace sph::app
