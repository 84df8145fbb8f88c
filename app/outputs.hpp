// The files of a run, in its output folder: parameters.yaml,
// diagnostics.csv, probes/*.csv, snapshots/ with snapshots.xdmf,
// checkpoints/ (written and pruned) and run.json; and what a restart does to
// them (each CSV cut back to the checkpoint, the XDMF index listing the
// earlier snapshots again). What goes into a row is measured elsewhere
// (app/measurements.hpp); this unit knows the names, columns and formats.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "app/run_state.hpp"
#include "io/checkpoint.hpp"
#include "mpi/comm.hpp"
#include "src/config.hpp"
#include "src/particles.hpp"

namespace sph::app {

/// What run.json reports beyond the run's state (all global, from the
/// caller's reductions).
struct RunSummary {
  RunState totals;     ///< run_totals() of the state
  PhaseTimes phases;   ///< this job's phase seconds, max over ranks
  double wall = 0;     ///< this job's wall-clock seconds
  double max_rss = 0;  ///< peak resident memory, max over ranks [bytes]
  int threads = 1;
};

/// The CSV files of a run.
enum class CsvFile {
  kDiagnostics,  ///< diagnostics.csv
  kSurgeFront,   ///< probes/surge_front.csv
  kWaterHeight,  ///< probes/water_height.csv
  kPoints,       ///< probes/points.csv
};

template <int Dim>
class Outputs {
 public:
  /// `dir`: the output folder. `enabled` false: no file at all (tests,
  /// benchmarks), every call below returns at once. `level_columns`:
  /// diagnostics.csv's particles_level_0 .. level_columns - 1.
  Outputs(const mpi::Comm& comm, const CaseConfig& cfg, std::string dir, bool enabled, int level_columns);
  ~Outputs();

  bool enabled() const { return enabled_; }
  const std::string& dir() const { return dir_; }

  /// Collective. A new run: the folders, parameters.yaml, each CSV with its
  /// header, the XDMF index (when snapshots are on).
  void open();
  /// Collective. A restart from a checkpoint at (step, time): each CSV keeps
  /// the rows up to it (diagnostics.csv by step, the probes by time; what
  /// the interrupted run wrote after its checkpoint goes) and continues;
  /// the XDMF index lists again the snapshots [0, snapshots) that exist.
  void reopen(std::uint64_t step, double time, std::uint64_t snapshots);

  /// One row of a CSV (any rank may call; rank 0 writes); nothing when that
  /// file is not open (its probes off, outputs disabled).
  void row(CsvFile which, std::span<const double> values);

  /// Collective. snapshots/snapshot_NNNNNN.h5 (NNNNNN = index) of the owned
  /// particles, listed in snapshots.xdmf. Returns the particles written.
  std::uint64_t snapshot(const ParticleSet<Dim>& ps, double time, std::uint64_t step, std::uint64_t index);
  /// Collective. snapshots/blowup_NNNNNN.h5 (NNNNNN = step): the path, or ""
  /// when outputs are disabled.
  std::string blowup_snapshot(const ParticleSet<Dim>& ps, double time, std::uint64_t step);
  /// Collective. Flushes the CSVs, writes checkpoints/checkpoint_NNNNNN.h5
  /// (NNNNNN = index) and keeps the newest output.checkpoint_keep.
  void checkpoint(const ParticleSet<Dim>& ps, std::uint64_t index, const io::CheckpointState& st);
  /// Rank 0 writes run.json: the case, ranks, threads, every run.json field
  /// of the state (run_state_fields()), the derived rates, the phase
  /// seconds, the versions and the resolved parameters.
  void summary(const RunSummary& s) const;

 private:
  std::vector<std::string> diagnostics_columns() const;
  void open_files(bool append);

  const mpi::Comm& comm_;
  CaseConfig cfg_;
  std::string dir_;
  bool enabled_;
  int level_columns_;
  struct Files;
  std::unique_ptr<Files> files_;
};

extern template class Outputs<2>;
extern template class Outputs<3>;

}  // namespace sph::app
