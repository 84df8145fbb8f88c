// The space-filling-curve partition (mpi/sfc.hpp): the Hilbert keys visit
// every cell of a power-of-two grid once, each step to a face neighbour;
// the equal-cost cuts balance to within one block; the shifted cuts of a
// rebalance meet their bound and move less than new equal-cost cuts.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mpi/sfc.hpp"

namespace {

using sph::mpi::BlockGrid;

BlockGrid grid(std::vector<std::int64_t> dims) {
  BlockGrid g;
  g.periodic.assign(dims.size(), false);
  g.dims = std::move(dims);
  return g;
}

/// Every key of a 2^b grid once, consecutive keys face neighbours.
void expect_a_hilbert_walk(const BlockGrid& g) {
  const sph::mpi::HilbertCurve c(g);
  const std::int64_t n = g.count();
  ASSERT_EQ(c.end(), static_cast<std::uint64_t>(n));
  std::vector<std::int64_t> at(static_cast<std::size_t>(n), -1);
  for (std::int64_t k = 0; k < n; ++k) {
    const std::uint64_t key = c.key_of_block(k);
    ASSERT_LT(key, c.end());
    ASSERT_EQ(at[key], -1) << "key " << key << " twice";
    at[key] = k;
  }
  const auto coords = [&](std::int64_t k) {
    std::array<std::int64_t, 3> x{};
    for (std::size_t d = g.dims.size(); d-- > 0;) {
      x[d] = k % g.dims[d];
      k /= g.dims[d];
    }
    return x;
  };
  for (std::int64_t i = 1; i < n; ++i) {
    const auto a = coords(at[static_cast<std::size_t>(i - 1)]), b = coords(at[static_cast<std::size_t>(i)]);
    std::int64_t dist = 0;
    for (std::size_t d = 0; d < 3; ++d) dist += std::abs(a[d] - b[d]);
    ASSERT_EQ(dist, 1) << "keys " << i - 1 << " and " << i << " are not face neighbours";
  }
}

TEST(Hilbert, VisitsEveryCellOnceByFaceSteps2D) {
  expect_a_hilbert_walk(grid({2, 2}));
  expect_a_hilbert_walk(grid({16, 16}));
  expect_a_hilbert_walk(grid({64, 64}));
}

TEST(Hilbert, VisitsEveryCellOnceByFaceSteps3D) {
  expect_a_hilbert_walk(grid({2, 2, 2}));
  expect_a_hilbert_walk(grid({8, 8, 8}));
  expect_a_hilbert_walk(grid({32, 32, 32}));
}

TEST(Hilbert, NonCubicGridsGetDistinctKeysOnTheEnclosingCube) {
  const BlockGrid g = grid({29, 12, 5});
  const sph::mpi::HilbertCurve c(g);
  EXPECT_EQ(c.bits(), 5);
  std::vector<std::uint64_t> keys;
  for (std::int64_t k = 0; k < g.count(); ++k) keys.push_back(c.key_of_block(k));
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end());
  EXPECT_LT(keys.back(), c.end());
}

TEST(Hilbert, OwnerOfKeyIsTheRangeItFallsIn) {
  const sph::mpi::CutKeys cuts{0, 10, 10, 25, 100};  // range 1 empty
  EXPECT_EQ(sph::mpi::owner_of_key(cuts, 0), 0);
  EXPECT_EQ(sph::mpi::owner_of_key(cuts, 9), 0);
  EXPECT_EQ(sph::mpi::owner_of_key(cuts, 10), 2);
  EXPECT_EQ(sph::mpi::owner_of_key(cuts, 24), 2);
  EXPECT_EQ(sph::mpi::owner_of_key(cuts, 25), 3);
  EXPECT_EQ(sph::mpi::owner_of_key(cuts, 99), 3);
}

/// A column of water: blocks of cost 30 in the lower left, empty elsewhere.
std::vector<double> column(const BlockGrid& g, std::int64_t wx, std::int64_t wy) {
  std::vector<double> cost(static_cast<std::size_t>(g.count()), 0.0);
  for (std::int64_t i = 0; i < wx; ++i)
    for (std::int64_t j = 0; j < wy; ++j) cost[static_cast<std::size_t>(i * g.dims[1] + j)] = 30;
  return cost;
}

TEST(Hilbert, EqualCostCutsBalanceToWithinABlock) {
  const BlockGrid g = grid({150, 60});
  const auto cost = column(g, 100, 40);  // 4000 blocks
  for (const int P : {3, 16, 64, 256}) {
    const auto cuts = sph::mpi::first_cuts(g, cost, P);
    ASSERT_EQ(cuts.size(), static_cast<std::size_t>(P) + 1);
    const auto map = sph::mpi::map_of_cuts(sph::mpi::HilbertCurve(g), g, cuts);
    const double mean = 4000.0 * 30 / P;
    // The boundary nearest the target: within half a block of it, so a
    // range is within one block of the mean.
    EXPECT_LE(sph::mpi::map_imbalance(map, cost, P), 1 + 30 / mean + 1e-12) << P << " parts";
  }
}

TEST(Hilbert, ShiftedCutsMeetTheBoundAndMoveLittle) {
  const BlockGrid g = grid({150, 60});
  const auto cost = column(g, 100, 40);
  const int P = 64;
  const auto cuts = sph::mpi::first_cuts(g, cost, P);
  const sph::mpi::HilbertCurve curve(g);
  const auto map = sph::mpi::map_of_cuts(curve, g, cuts);
  // A splitting wave: the blocks of one rank (the middle one) cost 1.3 times more.
  auto wave = cost;
  for (std::size_t k = 0; k < wave.size(); ++k)
    if (map[k] == P / 2) wave[k] *= 1.3;
  const double before = sph::mpi::map_imbalance(map, wave, P);
  ASSERT_GT(before, 1.25);
  const auto shifted = sph::mpi::rebalanced_cuts(g, cuts, wave, P, 1.05);
  ASSERT_TRUE(shifted.has_value());
  const auto smap = sph::mpi::map_of_cuts(curve, g, *shifted);
  const auto emap =
      sph::mpi::map_of_cuts(curve, g, sph::mpi::equal_cost_cuts(sph::mpi::curve_load(curve, wave), P));
  double total = 0, moved = 0, moved_eq = 0;
  for (std::size_t k = 0; k < wave.size(); ++k) {
    total += wave[k];
    moved += smap[k] != map[k] ? wave[k] : 0;
    moved_eq += emap[k] != map[k] ? wave[k] : 0;
  }
  // 1 + 0.8 (trigger - 1) x the mean, exactly: a block (39) is far less than the mean (1900).
  EXPECT_LE(sph::mpi::map_imbalance(smap, wave, P), 1.04 + 1e-12);
  EXPECT_LT(moved, 0.5 * moved_eq) << "moved " << moved << ", equal-cost cuts " << moved_eq;
  // The wave's rank sheds 0.26 of a mean (1.3 -> 1.04), half each way along
  // the curve, through neighbours with about 0.035 of a mean to spare: cuts
  // moving 0.13, 0.095, 0.06, 0.025 of a mean on each side, 0.6 means = 1 %
  // of the total (measured 1.0 %; new equal-cost cuts: 7.4 %).
  EXPECT_LT(moved / total, 0.02) << moved / total << " against " << moved_eq / total;
  // A balanced load is kept: no cut moves.
  EXPECT_FALSE(sph::mpi::rebalanced_cuts(g, cuts, cost, P, 1.05).has_value());
}

TEST(Hilbert, ShiftedCutsFromOneRankSpreadTheLoad) {
  // A restart's first rebalance: every block on rank 0.
  const BlockGrid g = grid({40, 40, 40});
  std::vector<double> cost(static_cast<std::size_t>(g.count()), 1.0);
  const int P = 100;
  const auto fresh = sph::mpi::rebalanced_cuts(g, sph::mpi::all_on_rank0(g, P), cost, P, 1.05);
  ASSERT_TRUE(fresh.has_value());
  const auto map = sph::mpi::map_of_cuts(sph::mpi::HilbertCurve(g), g, *fresh);
  // The bound 1 + 0.8 (trigger - 1), exactly: blocks of cost 1 fit it.
  EXPECT_LE(sph::mpi::map_imbalance(map, cost, P), 1.04 + 1e-12);
}

}  // namespace
