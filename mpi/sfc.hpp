// The space-filling-curve partition (decomposition.partitioner: hilbert):
// the blocks ordered along a Hilbert curve, the curve cut into one range of
// keys per rank with equal cost (no SPH here). The owner of a block is the
// range its key falls in, found by binary search over the nparts + 1 cut
// keys; a rebalance moves the old cuts the least that brings every range
// under the tolerance, so that only particles near the cuts move.
#pragma once

#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "mpi/partition.hpp"

namespace sph::mpi {

/// The Hilbert curve of the power-of-two grid (side 2^bits on every axis)
/// enclosing a block grid of 2 or 3 axes (Skilling's transpose, "Programming
/// the Hilbert curve", AIP Conf. Proc. 707, 2004). Periodic axes are cut
/// like the others.
class HilbertCurve {
 public:
  /// Throws std::invalid_argument when the keys would not fit in 63 bits.
  explicit HilbertCurve(const BlockGrid& grid);
  int bits() const { return bits_; }
  /// One past the largest key.
  std::uint64_t end() const { return std::uint64_t{1} << (static_cast<unsigned>(dims_.size()) * bits_); }
  /// The key of the block at these coordinates (one per axis).
  std::uint64_t key(const std::int64_t* coords) const;
  /// The key of block k (row-major, the last axis fastest).
  std::uint64_t key_of_block(std::int64_t k) const;

 private:
  std::vector<std::int64_t> dims_;
  unsigned bits_ = 1;
};

/// nparts + 1 keys: rank p owns the keys [cuts[p], cuts[p + 1]); cuts[0] =
/// 0, cuts[nparts] = HilbertCurve::end(). Equal cuts: an empty range.
using CutKeys = std::vector<std::uint64_t>;

/// The range `key` falls in: the last p with cuts[p] <= key (O(log nparts)).
inline int owner_of_key(const CutKeys& cuts, std::uint64_t key) {
  std::size_t lo = 0, hi = cuts.size() - 1;  // cuts[lo] <= key < cuts[hi]
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (cuts[mid] <= key ? lo : hi) = mid;
  }
  return static_cast<int>(lo);
}

/// The blocks with cost, in curve order: their keys and the cost before
/// each (prefix[i] = the cost of the blocks before the i-th, prefix.size()
/// = keys + 1).
struct CurveLoad {
  std::vector<std::uint64_t> key;
  std::vector<double> prefix{0.0};
  std::uint64_t end = 1;
  double max_block = 0;  ///< the largest block's cost
  double total() const { return prefix.back(); }
};
CurveLoad curve_load(const HilbertCurve& curve, const std::vector<double>& cost);
/// The same from (key, cost) pairs in any order, a key given more than once
/// (a block whose particles are on several ranks) summed in the pairs'
/// order; pairs of cost 0 left out.
CurveLoad curve_load(std::vector<std::pair<std::uint64_t, double>> pairs, std::uint64_t end);

/// Cuts at equal cost: cut p at the block boundary whose cost before it is
/// closest to p / nparts of the total.
CutKeys equal_cost_cuts(const CurveLoad& load, int nparts);

/// The old cuts moved to make every range's cost at most (1 + tolerance) x
/// the mean, moving the least cost across them (the sum over the cuts of
/// the cost between a cut's old and new place, minimised exactly by a
/// convex recursion over the cuts, O(nparts log nparts)): a range gives
/// away only its excess, both ways along the curve, to the nearest ranges
/// with room (the bound lowered by half the largest block for this). Each
/// cut then goes to the nearest block boundary, and a sweep each way moves
/// the cuts of a range still over the bound inwards; a block costing more
/// than the bound stays whole, so the bound can then be missed.
CutKeys shifted_cuts(const CurveLoad& load, const CutKeys& old, double tolerance, int nparts);

/// max/mean of the cost per range.
double cuts_imbalance(const CurveLoad& load, const CutKeys& cuts);

/// The block -> rank map of the cuts (every block, empty ones included).
std::vector<int> map_of_cuts(const HilbertCurve& curve, const BlockGrid& grid, const CutKeys& cuts);

/// The first cuts of a run (BlockDecomposition::initial_partition): equal
/// cost on the scene's block costs.
CutKeys first_cuts(const BlockGrid& grid, const std::vector<double>& cost, int nparts);

/// The cuts a rebalance adopts (BlockDecomposition::rebalance): the shifted
/// cuts with tolerance 0.8 (trigger - 1) (1.04 x the mean at the default
/// trigger, room below it for the flow), or the equal-cost cuts where those
/// balance better and the shifted ones miss the tolerance by more than the
/// largest block; nullopt keeps `old` when neither lowers its imbalance.
std::optional<CutKeys> rebalanced_cuts(const BlockGrid& grid, const CutKeys& old,
                                       const std::vector<double>& cost, int nparts, double trigger);
/// The same from the blocks' costs along the curve.
std::optional<CutKeys> rebalanced_cuts(const CurveLoad& load, const CutKeys& old, int nparts, double trigger);

/// map_of_cuts written into `map` (sized to the grid's blocks), in place.
void fill_map_of_cuts(const HilbertCurve& curve, const CutKeys& cuts, std::vector<int>& map);

/// Cuts giving every block to rank 0 (a decomposition before its first partition).
CutKeys all_on_rank0(const BlockGrid& grid, int nparts);

/// A box of blocks on the grid: per axis the first block and the count
/// (row-major inside, the last axis fastest). With the Hilbert partitioner a
/// rank holds the owners of such a box around its own blocks instead of a
/// map over the whole grid (BlockDecomposition).
/// The widening of a rank's owner box beyond its own blocks [blocks]: the
/// halo's reach (one block: a block is at least the interaction range)
/// plus one for particles that left their rank's blocks since the last
/// migration (BlockDecomposition widens it when the reach grows).
inline constexpr int kOwnerBoxPad = 2;

struct BlockBox {
  std::vector<std::int64_t> lo, n;
  std::int64_t cells() const {
    std::int64_t c = n.empty() ? 0 : 1;
    for (auto m : n) c *= m;
    return c;
  }
  /// The box cell of the block at these coordinates, -1 outside the box.
  std::int64_t cell(const std::int64_t* c) const {
    std::int64_t i = 0;
    for (std::size_t d = 0; d < n.size(); ++d) {
      const std::int64_t o = c[d] - lo[d];
      if (o < 0 || o >= n[d]) return -1;
      i = i * n[d] + o;
    }
    return n.empty() ? -1 : i;
  }
};

/// The bounding box of the blocks whose key lies in [cuts[part],
/// cuts[part + 1]), widened by `pad` blocks per axis and clipped to the grid
/// (no cells when the part owns no block): what a rank's owner box covers.
BlockBox own_box(const HilbertCurve& curve, const BlockGrid& grid, const CutKeys& cuts, int part, int pad);
/// The cells of every part's own_box, from the map the cuts make (one pass
/// over the blocks: the dry run's figure for all parts at once).
std::vector<std::int64_t> own_box_cells(const BlockGrid& grid, const std::vector<int>& map, int nparts,
                                        int pad);

}  // namespace sph::mpi
