// Neighbour search: the cell list finds exactly the brute-force neighbour
// sets (r < 2 h_ij, h_ij = (h_i + h_j)/2) with mixed smoothing lengths, in
// the documented (stencil cell, id) order, in dense and sparse mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "src/cell_list.hpp"

namespace {
using V = sph::Vec<2>;

void check(std::size_t n, double spread, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<V> x(n);
  std::vector<std::uint64_t> id(n);
  std::vector<double> h(n);
  const double h0 = 0.05;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = V(u(rng), u(rng));
    if (i % 97 == 0) x[i] *= spread;                            // a few far-flung particles
    h[i] = h0 * (i % 3 == 0 ? 0.5 : (i % 3 == 1 ? 0.7 : 1.0));  // levels 0, 1 and alpha = 0.7 / 0.5
    id[i] = (i * 2654435761u) % 1000003u;                       // unique, not in index order
  }
  // Duplicate a position: coincident particles must both be found.
  x[1] = x[0];
  const double hmax = *std::max_element(h.begin(), h.end());
  sph::CellList<2> cl;
  cl.build(x, id, n, V(-0.1, -0.1), V::Constant(2 * hmax));
  for (std::size_t i = 0; i < n; ++i) {
    std::set<std::size_t> brute, found;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double hij = 0.5 * (h[i] + h[j]);
      if ((x[i] - x[j]).squaredNorm() < 4 * hij * hij) brute.insert(j);
    }
    std::vector<std::uint32_t> seq;
    cl.for_each_candidate(i, [&](std::uint32_t j) {
      seq.push_back(j);
      if (j == i) return;
      const double hij = 0.5 * (h[i] + h[j]);
      if ((x[i] - x[j]).squaredNorm() < 4 * hij * hij) found.insert(j);
    });
    ASSERT_EQ(found, brute) << "particle " << i;
    // Inside each cell the candidates come by increasing id.
    for (std::size_t k = 1; k < seq.size(); ++k)
      if (cl.coord(seq[k]) == cl.coord(seq[k - 1])) {
        ASSERT_LT(id[seq[k - 1]], id[seq[k]]);
      }
  }
}
}  // namespace

TEST(CellList, MatchesBruteForceMixedH) { check(2000, 1.0, 1); }
TEST(CellList, MatchesBruteForceSparseMode) { check(1500, 1e4, 2); }
