// One run of a case: set-up and the time loop. Runner::step() shows every
// phase of a time step and every communication call in order. The Runner
// delegates: the run's counters live in one RunState (app/run_state.hpp),
// the files in Outputs (app/outputs.hpp), the measurements written to them
// in app/measurements.hpp, the memory check, threads and stop requests in
// app/environment.hpp.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/exit_codes.hpp"
#include "app/measurements.hpp"
#include "app/run_state.hpp"
#include "mpi/comm.hpp"
#include "mpi/decomposition.hpp"
#include "src/boundary.hpp"
#include "src/cell_list.hpp"
#include "src/config.hpp"
#include "src/integrator.hpp"
#include "src/physics.hpp"
#include "src/probes.hpp"
#include "src/refine/merge.hpp"
#include "src/refine/refine.hpp"

namespace sph::app {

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

template <int Dim>
class Outputs;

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
  /// The run's state and counters (this rank's parts of the kRankSum ones).
  const RunState& state() const { return state_; }
  double time() const { return state_.simulated_time; }
  std::uint64_t steps() const { return state_.steps; }
  double dt() const { return state_.dt; }
  std::uint64_t wall_crossings() const { return state_.wall_crossings; }  ///< this rank's
  const PhaseTimes& times() const { return times_; }
  double particle_steps() const { return state_.particle_steps; }
  std::uint64_t particles_split() const { return state_.particles_split; }
  std::uint64_t particles_merged() const { return state_.particles_merged; }  ///< merged parents (global)
  double merge_energy_change() const {
    return state_.merge_energy_change;
  }  ///< kinetic energy, all waves [J]
  std::uint64_t rebalances() const { return state_.rebalances; }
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
  /// The merges' energy and angular-momentum changes of one wave, summed in
  /// parent-id order over all ranks (collective): [kinetic, angular z].
  std::array<double, 2> merge_changes(const std::vector<refine::MergeStats::Change>& mine) const;
  void rebalance(bool force);
  /// Open-side outflow, periodic wrap and wall guard after the drift: this
  /// rank's particles_left, mass_left and wall_crossings.
  void apply_boundaries();
  /// Particle shifting: the positions move by the evaluation's dr (v, rho
  /// unchanged: momentum is untouched); the drift of the next step starts
  /// from there.
  void shift_positions();
  void write_diagnostics();
  void write_probes();
  void write_snapshot();
  /// Whether output.checkpoint_every or output.checkpoint_wall_interval
  /// asks for a checkpoint now (collective: rank 0's clock decides).
  bool checkpoint_due() const;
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
  bool refining_ = false;
  refine::Params refine_;

  RunState state_;      ///< time, step, schedule and every counter
  double dt_next_ = 0;  ///< the last evaluation's dt limit (global)
  PhaseTimes times_;
  std::unique_ptr<Outputs<Dim>> outputs_;
  Diagnostics<Dim> diagnostics_{1};
  std::chrono::steady_clock::time_point start_, last_progress_, last_checkpoint_wall_;
};

extern template class Runner<2>;
extern template class Runner<3>;

/// `splitsph run`: returns the process exit code.
int run_main(const mpi::Comm& comm, const RunOptions& opt);

}  // namespace sph::app
