// One run of a case: set-up, the time loop, outputs. Runner::step() shows
// every phase of a time step and every communication call in order.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mpi/comm.hpp"
#include "mpi/decomposition.hpp"
#include "src/boundary.hpp"
#include "src/cell_list.hpp"
#include "src/config.hpp"
#include "src/integrator.hpp"
#include "src/physics.hpp"

namespace sph::app {

struct RunOptions {
  std::string case_file;
  std::string out_dir;  ///< default out/<case name>
  std::vector<std::string> overrides;
  int threads = 1;
  bool quiet = false;
  bool write_outputs = true;  ///< false: no files at all (tests, benchmarks)
};

/// Wall-clock seconds per phase on this rank.
struct PhaseTimes {
  double neighbour = 0, pairs = 0, integration = 0, halo = 0, migration = 0, rebalance = 0, refine = 0,
         output = 0, probes = 0;
};

class Runner {
 public:
  static constexpr int Dim = 2;
  using V = Vec<Dim>;

  Runner(const mpi::Comm& comm, const CaseConfig& cfg, const RunOptions& opt);
  ~Runner();
  /// Runs to time.end (or time.max_steps); writes every output.
  void run();

  // --- for tests and benchmarks ---
  void initialise();
  void step();
  bool finished() const;
  const ParticleSet<Dim>& particles() const { return ps_; }
  const CaseConfig& config() const { return cfg_; }
  mpi::BlockDecomposition<Dim>& decomposition() { return *decomp_; }
  double time() const { return time_; }
  std::uint64_t steps() const { return step_; }
  double dt() const { return dt_; }
  std::uint64_t wall_crossings() const { return wall_crossings_; }
  const PhaseTimes& times() const { return times_; }
  double particle_steps() const { return particle_steps_; }
  /// Front position Z [m] (global max), as written to surge_front.csv.
  double surge_front() const;
  /// Water height [m] at probe x (global), as written to water_height.csv.
  double water_height(double x) const;

 private:
  void evaluate();  ///< halo, ghosts, cell list, pair loop; sets dt_next_
  void write_diagnostics();
  void write_probes();
  void write_snapshot();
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
  std::unique_ptr<mpi::BlockDecomposition<Dim>> decomp_;
  ParticleSet<Dim> ps_;
  CellList<Dim> cells_;
  PairLoop<Dim> loop_;

  double time_ = 0, dt_ = 0, dt_next_ = 0;
  std::uint64_t step_ = 0;
  double particle_steps_ = 0;
  std::uint64_t wall_crossings_ = 0;
  std::uint64_t global_particles_ = 0;
  double next_snapshot_ = 0;
  std::uint64_t snapshot_index_ = 0;
  double imbalance_ = 1;
  PhaseTimes times_;
  std::chrono::steady_clock::time_point start_, last_progress_;

  struct Outputs;
  std::unique_ptr<Outputs> io_;
};

/// `splitsph run`: returns the process exit code.
int run_main(const mpi::Comm& comm, const RunOptions& opt);

}  // namespace sph::app
