// `splitsph plan`: a dry run of the domain decomposition (docs/user-guide.md,
// "The command line"; docs/hpc.md, "Before a cluster run: splitsph plan").
//
//   splitsph plan CASE.yaml --ranks N [--set key=value ...] [--json]
//                 [--from SNAPSHOT.h5 [--then LATER.h5]] [--replicate K | AxB[xC]]
//                 [--wave-box LOWER,UPPER] [--wave-factor F]
//                 [--cores-per-node C [--nodes M]] [--no-metis]
//
// Builds the block grid the run of CASE on N ranks would build
// (app/block_geometry.hpp, mpi::BlockLayout), weighs its blocks by the
// particles of the case's scene (enumerated, not stored) or of a snapshot
// (positions streamed in pieces), partitions it as the run would
// (mpi::first_map: METIS, or slabs), and reports blocks and particles per
// rank, the imbalance, the halo (counted from the particles per part of a
// block, the part whose particles reach the same neighbours:
// mpi::count_halo), the decomposition's memory per rank
// (mpi::memory_account) and the partition time. A second state, a splitting
// wave (the particles of a box multiplied by F) or a later snapshot, is
// rebalanced as the run would (mpi::rebalanced_map): the imbalance after it
// and the fraction of the particles it moves. With --cores-per-node, the
// halo per node for each ranks-per-node x threads-per-rank choice. Nothing
// is allocated per particle.
#pragma once

#include <string>
#include <vector>

#include "mpi/comm.hpp"
#include "mpi/dry_run.hpp"
#include "mpi/sfc.hpp"
#include "src/config.hpp"

namespace sph::app {

struct PlanOptions {
  std::string case_file;
  std::vector<std::string> overrides;  ///< --set key.path=value
  int ranks = 0;
  bool json = false;
  std::string from;              ///< a snapshot (or checkpoint) whose positions replace the scene
  std::string then;              ///< a later snapshot: the second state (needs --from)
  std::string replicate;         ///< "K" (tiled on the grid closest to a cube) or "AxB[xC]"; "" = 1
  std::vector<double> wave_box;  ///< lower then upper corner; empty = the default region
  double wave_factor = 0;        ///< particles per particle in the wave's box; 0 = 2^dimension
  int cores_per_node = 0;        ///< > 0: the ranks-per-node x threads-per-rank table
  int nodes = 0;                 ///< for that table; 0 = max(1, ranks / cores_per_node)
  /// What the run does when METIS fails: the slab partition, and a rebalance
  /// that keeps the old map (for scenes whose METIS graph does not fit here).
  bool no_metis = false;
};

/// One map of the plan and its figures.
struct PlanMap {
  std::vector<int> map;                 ///< block -> rank
  std::string partitioner = "metis";    ///< or "slab", "hilbert"
  mpi::CutKeys cuts;                    ///< hilbert: the cut keys (mpi/sfc.hpp)
  std::vector<std::int64_t> box_cells;  ///< hilbert: each rank's owner box (mpi::own_box_cells)
  std::string why;                      ///< why METIS was not used
  double seconds = 0;                   ///< the partition's wall time
  mpi::MapFigures fig;
  std::vector<double> owned;  ///< particles per rank
  std::vector<double> halo;   ///< halo copies per rank (mpi::count_halo)
  double halo_total = 0, halo_max = 0;
};

/// The second state, rebalanced from the first map.
struct PlanSecond {
  std::string source;
  double particles = 0;
  double imbalance_before = 1, imbalance_after = 1;
  bool triggered = false;  ///< over decomposition.rebalance_trigger (and more than one rank)
  bool adopted = false;    ///< the rebalance's map replaces the first
  std::string why;         ///< why METIS was not used
  double seconds = 0;
  double moved = 0;  ///< particles of the second state whose owner changed
  double halo_total = 0;
  std::vector<double> block_particles;  ///< the second state's particles per block
  std::vector<int> map;                 ///< the map after the rebalance (the first map when kept)
};

/// One ranks-per-node x threads-per-rank choice of --cores-per-node.
struct PlanHybrid {
  int ranks_per_node = 0, threads_per_rank = 0, ranks = 0;
  PlanMap m;
  mpi::Spread halo_node, internode_node;  ///< halo copies per node; of those, from other nodes
  double internode_total = 0;
};

struct PlanReport {
  std::string source;  ///< "the case's scene" or the snapshot's path
  std::vector<int> tiles;
  std::size_t copies = 1;
  int ranks = 0, block_cells = 0;
  double range = 0;
  mpi::BlockGrid grid;
  std::vector<double> block_size;
  double particles = 0, nonempty_blocks = 0, load_seconds = 0;
  PlanMap first;
  double cube_bound = 0;  ///< halo per owned particle of a cube of the mean owned particles
  mpi::MemoryAccount memory;
  double metis_peak_bytes = 0;  ///< the growth of the peak RSS over the first partition
  PlanSecond second;
  int cores_per_node = 0, nodes = 0;
  std::vector<PlanHybrid> hybrid;
};

/// The plan of a case (loaded, with its --set applied) without printing it;
/// throws ConfigError or io::Error on bad input. Serial.
PlanReport make_plan(const CaseConfig& cfg, const PlanOptions& opt);

/// Returns the exit code (0; 2 for bad input, with the message on stderr).
/// Runs on rank 0 alone; other ranks return 0 at once.
int plan_main(const mpi::Comm& comm, const PlanOptions& opt);

}  // namespace sph::app
