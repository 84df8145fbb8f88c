// What the block decomposition would do with given block loads, without a
// particle or a message (`splitsph plan`, app/plan_cmd.cpp): the per-rank
// figures of a map, the halo counted from the particles per part of a block,
// and the memory BlockDecomposition holds per rank (mpi/decomposition.hpp).
// The maps themselves come from the run's own code (first_map,
// rebalanced_map in mpi/partition.hpp) on the run's own grid (BlockLayout).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "mpi/decomposition.hpp"

namespace sph::mpi {

struct Spread {
  double min = 0, mean = 0, max = 0;
};

/// Per-rank figures of a block -> rank map.
struct MapFigures {
  Spread blocks;     ///< blocks per rank (empty blocks included)
  Spread particles;  ///< particles per rank
  int empty_ranks = 0;
  double imbalance = 1;  ///< max/mean of the cost per rank (map_imbalance)
};
MapFigures map_figures(const std::vector<int>& map, const std::vector<double>& particles,
                       const std::vector<double>& cost, int nparts);

/// A block cut, along each axis, into the parts whose particles reach the
/// same neighbours in exchange_halo, which copies a particle to every other
/// rank owning a block within `range` of it (a box of half-width range;
/// range <= the block side, so only the 3^Dim neighbour blocks): the slab of
/// width range at a face reaches the neighbour across it. Blocks of
/// block_cells = 2 cells of side range have two parts per axis, the halves.
template <int Dim>
class BlockParts {
 public:
  struct Axis {
    int n = 0;                      ///< parts along the axis (1 to 3)
    std::array<double, 3> start{};  ///< where each part starts, a fraction of the block side
    std::array<int, 3> lo{}, hi{};  ///< whether it reaches the lower (-1) / upper (+1) neighbour
  };
  BlockParts(const BlockLayout<Dim>& layout, double range);
  /// Parts per block (the product over the axes).
  int per_block() const { return n_; }
  /// The part of its block (layout.block_of(x)) that x lies in: row-major
  /// over the axes' parts.
  int part_of(const Vec<Dim>& x) const;
  const Axis& axis(int d) const { return axes_[static_cast<std::size_t>(d)]; }
  const BlockLayout<Dim>& layout() const { return layout_; }

 private:
  const BlockLayout<Dim>& layout_;
  std::array<Axis, Dim> axes_;
  int n_ = 1;
};

/// The halo copies each rank receives from exchange_halo, from the particles
/// counted per part of their block (`parts_count[k * per_block() + p]`): a
/// part's particles are copied once to each other rank and periodic image
/// among the owners of the neighbours it reaches. It is the run's count, but
/// for the periodic images of a rank's own particles (which the run also
/// copies) and for a particle on a part's edge, where rounding may decide
/// otherwise.
struct HaloCount {
  std::vector<double> received;   ///< per rank: halo copies
  std::vector<double> internode;  ///< per rank: of those, copies from ranks on other nodes
  double total = 0;               ///< sum of received
};
/// `ranks_per_node` > 0: rank r runs on node r / ranks_per_node (ranks
/// numbered node by node, as mpirun and srun place them by default); 0: no
/// node figures.
template <int Dim>
HaloCount count_halo(const BlockParts<Dim>& parts, const std::vector<int>& map,
                     const std::vector<float>& parts_count, int nparts, int ranks_per_node);

/// What BlockDecomposition holds on a rank, by its containers' sizes [bytes].
/// `every_rank` is the peak on any rank, a rebalance: the block map and the
/// border flags (4 + 1 B per block), the block costs and their allreduce
/// (8 B per block, and up to 8 B more for the MPI library's reduction
/// buffer), the new map (4 B per block), the migration's per-particle
/// scratch (6 B per owned particle) and the halo plan (its index lists and
/// its send and receive buffers, entry_bytes(kEval) per copy). Rank 0 adds
/// the partition: the METIS graph (idx_t per block for the weights, the
/// offsets and the parts, two per adjacency entry for the neighbours and
/// their weights, and the parts copied to a map), then the relabelling's
/// overlap matrix (8 B per pair of ranks). METIS's own work space is not
/// in it: `splitsph plan` measures that.
struct MemoryAccount {
  double per_block_every_rank = 0;  ///< bytes per block of the grid on every rank (METIS)
  double block_bytes = 0;           ///< every rank: the per-block containers [bytes]
  double box_blocks = 0;            ///< hilbert: the largest owner box [blocks]
  double every_rank = 0;            ///< the peak on any rank
  double metis_graph = 0;           ///< rank 0: the graph METIS is given
  double curve_sort = 0;            ///< rank 0, hilbert: the curve's sort (instead of the graph)
  double overlap_matrix = 0;        ///< rank 0: relabel_to_overlap's nparts^2 matrix
  double root = 0;                  ///< every_rank + the larger of the two
};
/// `owned`, `halo`: the largest rank's owned particles and halo copies.
/// With the Hilbert partitioner (mpi/sfc.hpp) every rank holds 5 B per
/// block of its owner box, `box_blocks` the largest (the owners and the
/// border flags), and the cut keys (the costs of a rebalance are 16 B per
/// owned particle, sent to rank 0 merged by block), and rank 0's
/// partition is the curve's sort instead of the METIS graph (curve_sort: 8
/// B per block for the scene's costs, 48 B per block with cost, `nonempty`,
/// and the cut keys); there is no overlap matrix.
template <int Dim>
MemoryAccount memory_account(const BlockGrid& grid, int nparts, double owned, double halo,
                             Partitioner partitioner = Partitioner::kMetis, double nonempty = 0,
                             double box_blocks = 0);

/// Entries of the METIS graph's adjacency (face neighbours, periodic wrap,
/// each block's neighbours distinct): what partition_blocks builds.
std::int64_t adjacency_entries(const BlockGrid& grid);

}  // namespace sph::mpi
