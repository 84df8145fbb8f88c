// The distributed domain: a block grid over the tank (a block is a whole
// number of neighbour cells), the block -> rank map (every rank holds the
// same one; METIS builds it), and the halo / migration plans through
// sph::mpi::CommPlan.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "mpi/comm.hpp"
#include "mpi/partition.hpp"
#include "mpi/plan.hpp"
#include "mpi/sfc.hpp"
#include "src/decomposition.hpp"

namespace sph::mpi {

/// What the block grid is built from: the tank box, its periodic axes, the
/// interaction range and the block size in neighbour cells.
template <int Dim>
struct BlockGeometry {
  Vec<Dim> lower = Vec<Dim>::Zero(), upper = Vec<Dim>::Zero();  ///< tank box
  std::array<bool, Dim> periodic{};
  double min_cell = 1;  ///< smallest neighbour-cell side allowed (2 h_max)
  int block_cells = 2;  ///< neighbour cells per block side
  /// Not the grid's, but chosen with it: how its blocks are given to ranks.
  Partitioner partitioner = Partitioner::kMetis;
};

/// floor(v) as an integer clamped to [lo, hi]; NaN gives lo. (A cast of a
/// non-finite or huge double is undefined behaviour; clamp first.)
inline std::int64_t clamped_floor(double v, std::int64_t lo, std::int64_t hi) {
  const double f = std::floor(v);
  if (!(f >= static_cast<double>(lo))) return lo;
  if (f >= static_cast<double>(hi)) return hi;
  return static_cast<std::int64_t>(f);
}

/// The block grid over the tank and the block of a point: the one layout
/// the run (BlockDecomposition) and the dry run (`splitsph plan`,
/// app/plan_cmd.cpp) build. Non-periodic axes: blocks of block_cells *
/// min_cell, the last one reaching past the tank; periodic axes: whole
/// blocks around the axis, each at least that long.
template <int Dim>
struct BlockLayout {
  using V = Vec<Dim>;
  BlockGrid grid;
  V lower = V::Zero();       ///< the tank's lower corner
  V block_size = V::Zero();  ///< [m] per axis

  /// Throws std::runtime_error when a periodic axis is shorter than one block.
  explicit BlockLayout(const BlockGeometry<Dim>& g);
  /// The block of x (row-major, the last axis fastest), clamped to the grid.
  std::int64_t block_of(const V& x) const {
    std::int64_t k = 0;
    for (int d = 0; d < Dim; ++d) {
      const auto D = grid.dims[static_cast<std::size_t>(d)];
      k = k * D + clamped_floor((x[d] - lower[d]) / block_size[d], 0, D - 1);
    }
    return k;
  }
};

template <int Dim>
class BlockDecomposition final : public Decomposition<Dim> {
 public:
  using V = Vec<Dim>;
  using typename Decomposition<Dim>::Enumerator;
  using Geometry = BlockGeometry<Dim>;

  BlockDecomposition(const Comm& comm, const Geometry& g);

  int rank() const override { return comm_.rank(); }
  int size() const override { return comm_.size(); }
  double min(double x) const override { return comm_.min(x); }
  double max(double x) const override { return comm_.max(x); }
  void sum(std::span<double> x) const override { comm_.sum(x); }
  std::uint64_t sum(std::uint64_t x) const override { return comm_.sum(x); }
  void sum(std::span<std::uint64_t> x) const override { comm_.sum(x); }
  std::vector<double> allgatherv(const std::vector<double>& x) const override;
  /// Neighbour-cell side per axis (blocks are block_cells cells); origin: the tank's lower corner.
  V cell_size() const override { return layout_.block_size / static_cast<double>(geom_.block_cells); }
  V origin() const override { return geom_.lower; }

  void initial_partition(const Enumerator& scene) override;
  bool owns(const V& x) const override { return owner_of(block_of(x)) == rank(); }
  MigrationStats migrate(ParticleSet<Dim>& ps) override;
  void exchange_halo(ParticleSet<Dim>& ps, double range, unsigned uses) override;
  void refresh_halo(ParticleSet<Dim>& ps, unsigned uses) override;
  double imbalance(const ParticleSet<Dim>& ps) const override;
  RebalanceStats rebalance(ParticleSet<Dim>& ps, double trigger, bool force) override;

  // --- inspection and tests ---
  /// The block -> rank map over the whole grid (with the Hilbert
  /// partitioner made from the cuts: O(blocks), for tests and inspection).
  std::vector<int> map() const;
  /// The owner of block k: the map's entry (METIS), or the owner box's, else
  /// the cut keys' binary search (Hilbert).
  int owner_of(std::int64_t k) const;
  /// Hilbert: the box of blocks whose owners this rank holds (empty with METIS).
  const BlockBox& owner_box() const { return box_; }
  /// The Hilbert partition's cut keys (mpi/sfc.hpp); empty with METIS.
  const CutKeys& cuts() const { return cuts_; }
  /// Adopts a map (identical on every rank) and moves particles accordingly
  /// (METIS partitioner only: std::logic_error with the Hilbert one).
  MigrationStats set_map(ParticleSet<Dim>& ps, const std::vector<int>& map);
  const BlockGrid& grid() const { return layout_.grid; }
  const BlockLayout<Dim>& layout() const { return layout_; }
  std::int64_t block_of(const V& x) const { return layout_.block_of(x); }
  /// Per-block cost (measured work of the owned particles, see
  /// particle_cost), summed over ranks.
  std::vector<double> block_cost(const ParticleSet<Dim>& ps) const;
  /// Replaces METIS by a failing stub (tests of the fallback).
  void inject_partition_failure(bool on) { fail_partition_ = on; }

 private:
  /// After a new map or new cuts: the peers, and with the Hilbert
  /// partitioner the owner box (rebuild_box).
  void update_peers();
  /// Hilbert: the owner box, the bounding box of this rank's blocks widened
  /// by `pad` blocks, and the owner of each of its blocks (from the cuts).
  void rebuild_box(int pad);
  /// Calls f(k) for every block of this rank.
  template <class F>
  void for_each_own_block(F&& f) const;
  /// Whether exchange_halo scans the particles of block k (update_border).
  bool border_of(std::int64_t k) const;
  /// border_[k] (METIS; box_border_ per owner-box cell with Hilbert): block
  /// k is another rank's, or a block within `range` of it (in whole blocks
  /// per axis) is another rank's or a periodic image: the blocks whose
  /// particles exchange_halo scans. Cached until the map or the reach changes.
  void update_border(double range);
  MigrationStats migrate_to_owners(ParticleSet<Dim>& ps, bool all_peers);
  /// The map of a rebalance, from rank 0 to every rank: true when one is adopted (into *map).
  bool rebalanced(const std::vector<double>& cost, std::vector<int>* map);
  /// The Hilbert rebalance: each rank's costs per block of its particles
  /// gathered on rank 0 (no per-block vector over the grid on any rank),
  /// rank 0's new cuts to every rank, map_ rewritten in place; true when
  /// new cuts are adopted (the particles then still to migrate).
  bool rebalanced_curve(const ParticleSet<Dim>& ps, double trigger);

  const Comm& comm_;
  Geometry geom_;
  BlockLayout<Dim> layout_;
  std::vector<int> map_;               ///< METIS: the owner of every block (empty with Hilbert)
  std::optional<HilbertCurve> curve_;  ///< partitioner hilbert
  CutKeys cuts_;                       ///< partitioner hilbert: rank p owns the keys [cuts_[p], cuts_[p + 1])
  BlockBox box_;                       ///< partitioner hilbert: the blocks whose owners this rank holds
  std::vector<int> box_owner_;         ///< per box cell: its owner
  std::vector<char> box_border_;       ///< per box cell: border_of (1 for other ranks' blocks)
  int box_pad_ = 0;                    ///< the box's widening [blocks]
  std::vector<int> peers_;             ///< ranks owning blocks adjacent to ours (symmetric)
  CommPlan<Dim> halo_;
  double range_ = 0;
  std::vector<char> border_;
  bool border_valid_ = false;
  std::vector<char> scan_;    ///< exchange_halo: the owned particles in border blocks
  std::vector<int> owner_;    ///< migrate_to_owners: owner of each owned particle
  std::vector<char> remove_;  ///< migrate_to_owners: sent particles
  CommPlan<Dim> migrate_plan_;
  std::vector<int> mig_peers_;
  std::vector<std::pair<int, int>> dest_;  ///< exchange_halo: one particle's (rank, image) pairs
  std::array<std::int64_t, Dim> border_reach_{};
  bool fail_partition_ = false;
};

}  // namespace sph::mpi
