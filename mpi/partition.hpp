// METIS partitioning of the coarse block graph (no SPH here).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sph::mpi {

/// How the blocks are given to ranks (decomposition.partitioner): METIS on
/// the block graph, or ranges of a Hilbert curve through them (mpi/sfc.hpp).
enum class Partitioner { kMetis, kHilbert };

/// A regular grid of blocks: dims[d] blocks along axis d, periodic flags.
struct BlockGrid {
  std::vector<std::int64_t> dims;
  std::vector<bool> periodic;
  std::int64_t count() const {
    std::int64_t n = 1;
    for (auto d : dims) n *= d;
    return n;
  }
};

/// Partitions the blocks into nparts with METIS_PartGraphKway (face
/// adjacency, periodic wrap included; vertex weight = cost, edge weight =
/// the smaller cost of the two blocks + 1, i.e. the particles near the
/// interface). Returns nullopt (with the reason in *why) when METIS fails or
/// a part ends up without cost.
std::optional<std::vector<int>> partition_blocks(const BlockGrid& grid, const std::vector<double>& cost,
                                                 int nparts, std::string* why);

/// Slab decomposition along axis 0 with equal cost per slab (reference for
/// partition-quality comparisons, and the fallback of the first map).
std::vector<int> slab_partition(const BlockGrid& grid, const std::vector<double>& cost, int nparts);

/// Renames the parts of `fresh` so that they overlap `old` as much as possible
/// (greedy on the cost-weighted overlap matrix): fewer particles move.
std::vector<int> relabel_to_overlap(const std::vector<int>& old, const std::vector<int>& fresh,
                                    const std::vector<double>& cost, int nparts);

/// The first block -> rank map, as BlockDecomposition::initial_partition
/// makes it on rank 0: METIS (`metis` true) on the block costs, or
/// slab_partition where METIS is not used; *why is then the reason METIS
/// gave (empty when `metis` is false).
std::vector<int> first_map(const BlockGrid& grid, const std::vector<double>& cost, int nparts, bool metis,
                           std::string* why);

/// The map a rebalance adopts, as BlockDecomposition::rebalance makes it on
/// rank 0: METIS (`metis` true) on the new costs, relabelled to overlap
/// `old`, when that lowers the imbalance (map_imbalance); nullopt keeps
/// `old`, with *why the reason when METIS was not used (empty when it ran
/// but did not improve the balance).
std::optional<std::vector<int>> rebalanced_map(const BlockGrid& grid, const std::vector<int>& old,
                                               const std::vector<double>& cost, int nparts, bool metis,
                                               std::string* why);

/// max/mean of the per-part cost.
double map_imbalance(const std::vector<int>& map, const std::vector<double>& cost, int nparts);

}  // namespace sph::mpi
