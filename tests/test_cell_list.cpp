// Neighbour search: the cell list finds exactly the brute-force neighbour
// sets (r < 2 h_ij, h_ij = (h_i + h_j)/2) with smoothing lengths of levels
// 0-3 mixed, for any cell size, in dense and sparse mode, in (cell, id)
// order; and it tests few candidates per true neighbour on refined lattices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "src/cell_list.hpp"
#include "src/particles.hpp"
#include "tests/id_fields.hpp"

namespace {
using V = sph::Vec<2>;
constexpr double kAlpha = 0.7;  // daughter h / parent h (refinement.alpha default)

/// Lexicographic (cell, id) order of the candidates, each entry at most once.
void expect_cell_id_order(const sph::CellList<2>& cl, const std::vector<V>& x,
                          const std::vector<std::uint64_t>& id, const std::vector<std::uint32_t>& seq) {
  for (std::size_t k = 1; k < seq.size(); ++k) {
    const auto a = cl.cell_of(x[seq[k - 1]]);
    const auto b = cl.cell_of(x[seq[k]]);
    const bool before = a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]);
    ASSERT_TRUE(before || (a == b && id[seq[k - 1]] < id[seq[k]])) << "candidate " << k;
  }
}

void check(std::size_t n, double spread, std::uint32_t seed, double cell_over_hmax) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<V> x(n);
  std::vector<std::uint64_t> id(n);
  std::vector<double> h(n);
  const double h0 = 0.05;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = V(u(rng), u(rng));
    if (i % 97 == 0) x[i] *= spread;                           // a few far-flung particles
    h[i] = h0 * std::pow(kAlpha, static_cast<double>(i % 4));  // levels 0..3
    id[i] = (i * 2654435761u) % 1000003u;                      // unique, not in index order
  }
  // Level-0 and level-3 particles clustered: the h bound varies in space.
  for (std::size_t i = 0; i < n; i += 4) x[i][0] *= 0.5;
  // Duplicate a position: coincident particles must both be found.
  x[1] = x[0];
  const double hmax = *std::max_element(h.begin(), h.end());
  sph::CellList<2> cl;
  cl.build(x, id, h, n, V(-0.1, -0.1), cell_over_hmax * hmax);
  EXPECT_EQ(cl.dense(), spread <= 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    std::set<std::size_t> brute, found;
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double hij = 0.5 * (h[i] + h[j]);
      if ((x[i] - x[j]).squaredNorm() < 4 * hij * hij) brute.insert(j);
    }
    std::vector<std::uint32_t> seq;
    cl.for_each_candidate(x, h, i, [&](std::uint32_t j) {
      seq.push_back(j);
      if (j == i) return;
      const double hij = 0.5 * (h[i] + h[j]);
      if ((x[i] - x[j]).squaredNorm() < 4 * hij * hij) found.insert(j);
    });
    ASSERT_EQ(found, brute) << "particle " << i << ", cell " << cell_over_hmax << " h_max";
    expect_cell_id_order(cl, x, id, seq);
    // The bound is an upper bound of every neighbour's h.
    for (std::size_t j : brute) ASSERT_LE(h[j], cl.h_bound(x[i]));
  }
}

/// A square lattice of side L at spacing dx0/2^level per strip of x:
/// strips [0, L/4), [L/4, L/2), ... hold levels levels[0..3].
struct Scene {
  std::vector<V> x;
  std::vector<std::uint64_t> id;
  std::vector<double> h;
  std::vector<int> level;
};
Scene lattice(const std::vector<int>& levels, double L, double dx0, double alpha = kAlpha) {
  Scene s;
  const double w = L / static_cast<double>(levels.size());
  for (std::size_t k = 0; k < levels.size(); ++k) {
    const int lev = levels[k];
    const double dx = dx0 / std::pow(2.0, lev);
    const auto nx = static_cast<int>(std::lround(w / dx)), ny = static_cast<int>(std::lround(L / dx));
    for (int a = 0; a < nx; ++a)
      for (int b = 0; b < ny; ++b) {
        s.x.emplace_back(static_cast<double>(k) * w + (a + 0.5) * dx, (b + 0.5) * dx);
        s.h.push_back(1.3 * dx0 * std::pow(alpha, lev));
        s.level.push_back(lev);
        s.id.push_back(s.id.size());
      }
  }
  return s;
}

/// Candidates tested per true neighbour, for the particles of each level
/// that are at least `margin` from the scene's outer edge (a full support).
std::vector<double> candidates_per_neighbour(const Scene& s, double margin, double L) {
  double hmin = 1e300, hmax = 0;
  for (double hh : s.h) hmin = std::min(hmin, hh), hmax = std::max(hmax, hh);
  sph::CellList<2> cl;
  cl.build(s.x, s.id, s.h, s.x.size(), V(-1.0, -1.0), sph::CellList<2>::default_cell_size(hmin, hmax));
  std::vector<double> cand(4, 0), nb(4, 0);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const V& xi = s.x[i];
    if (xi.minCoeff() < margin || xi.maxCoeff() > L - margin) continue;
    const auto lev = static_cast<std::size_t>(s.level[i]);
    cl.for_each_candidate(s.x, s.h, i, [&](std::uint32_t j) {
      if (j == i) return;
      cand[lev] += 1;
      const double hij = 0.5 * (s.h[i] + s.h[j]);
      if ((xi - s.x[j]).squaredNorm() < 4 * hij * hij) nb[lev] += 1;
    });
  }
  std::vector<double> ratio(4, 0);
  for (std::size_t l = 0; l < 4; ++l) ratio[l] = nb[l] > 0 ? cand[l] / nb[l] : 0;
  return ratio;
}
}  // namespace

TEST(CellList, MatchesBruteForceMixedLevels) {
  for (const double c : {0.3, 0.5, 1.0, 2.0}) check(2000, 1.0, 1, c);
}
TEST(CellList, MatchesBruteForceSparseMode) { check(1500, 1e4, 2, 0.5); }

TEST(CellList, EmptyAndOutsideQueries) {
  sph::CellList<2> cl;
  std::vector<V> x;
  std::vector<std::uint64_t> id;
  std::vector<double> h;
  cl.build(x, id, h, 0, V::Zero(), 0.1);
  int calls = 0;
  cl.for_each_range(V(0.5, 0.5), 1.0, [&](std::uint32_t, std::uint32_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  x = {V(0.1, 0.1)};
  id = {7};
  h = {0.05};
  cl.build(x, id, h, 1, V::Zero(), 0.05);
  cl.for_each_range(V(5.0, 5.0), 1.0, [&](std::uint32_t, std::uint32_t) { ++calls; });
  EXPECT_EQ(calls, 0);  // far outside the grid: nothing
  cl.for_each_range(V(0.15, 0.1), 0.06,
                    [&](std::uint32_t b, std::uint32_t e) { calls += static_cast<int>(e - b); });
  EXPECT_EQ(calls, 1);
  EXPECT_THROW(cl.build(x, id, h, 1, V::Zero(), 0.0), std::invalid_argument);
  h = {0.0};
  EXPECT_THROW(cl.build(x, id, h, 1, V::Zero(), 0.05), std::domain_error);
}

TEST(CellList, FewCandidatesPerNeighbourAtEveryLevel) {
  // The target of docs/performance.md, "Targets": <= 2.5 candidates tested per true neighbour for
  // any mix of levels 0-3 (the old cells of 2 h_max tested 2.9 at level 0
  // and ~5.7 per daughter). Scenes: each level alone, and strips of levels
  // 0, 1, 2, 3 side by side (every level next to another).
  const double L = 2.0, dx0 = 0.02, margin = 4 * 1.3 * dx0;
  // Levels 0-3 at alpha 0.7 (the default), and one level at alpha 0.5 (the
  // paper's other pair): the three cell-size regimes of default_cell_size.
  const std::vector<std::pair<std::vector<int>, double>> scenes{
      {{0, 0, 0, 0}, kAlpha}, {{1, 1, 1, 1}, kAlpha}, {{2, 2, 2, 2}, kAlpha}, {{3, 3, 3, 3}, kAlpha},
      {{0, 1, 2, 3}, kAlpha}, {{3, 0, 2, 1}, kAlpha}, {{0, 1, 0, 1}, kAlpha}, {{0, 1, 0, 1}, 0.5}};
  for (const auto& [levels, alpha] : scenes) {
    const Scene s = lattice(levels, L, dx0, alpha);
    const auto r = candidates_per_neighbour(s, margin, L);
    std::printf("  levels %d%d%d%d, alpha %.1f: candidates per neighbour by level: %.2f %.2f %.2f %.2f\n",
                levels[0], levels[1], levels[2], levels[3], alpha, r[0], r[1], r[2], r[3]);
    for (std::size_t l = 0; l < 4; ++l)
      if (r[l] > 0) {
        EXPECT_LE(r[l], 2.5) << "level " << l;
      }
  }
}

namespace {
using V3 = sph::Vec<3>;

/// 3D: brute force against the cell list, levels 0-3 mixed, two cell sizes.
void check3(std::size_t n, std::uint32_t seed, double cell_over_hmax) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<V3> x(n);
  std::vector<std::uint64_t> id(n);
  std::vector<double> h(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = V3(u(rng), u(rng), u(rng));
    h[i] = 0.08 * std::pow(kAlpha, static_cast<double>(i % 4));
    id[i] = (i * 2654435761u) % 1000003u;
  }
  const double hmax = *std::max_element(h.begin(), h.end());
  sph::CellList<3> cl;
  cl.build(x, id, h, n, V3::Constant(-0.1), cell_over_hmax * hmax);
  for (std::size_t i = 0; i < n; ++i) {
    std::set<std::size_t> brute, found;
    for (std::size_t j = 0; j < n; ++j) {
      const double hij = 0.5 * (h[i] + h[j]);
      if (j != i && (x[i] - x[j]).squaredNorm() < 4 * hij * hij) brute.insert(j);
    }
    cl.for_each_candidate(x, h, i, [&](std::uint32_t j) {
      const double hij = 0.5 * (h[i] + h[j]);
      if (j != i && (x[i] - x[j]).squaredNorm() < 4 * hij * hij) found.insert(j);
    });
    ASSERT_EQ(found, brute) << "particle " << i << ", cell " << cell_over_hmax << " h_max";
  }
}
}  // namespace

TEST(CellList, MatchesBruteForce3D) {
  for (const double c : {0.4, 1.0}) check3(1500, 3, c);
}

TEST(CellList, FewCandidatesPerNeighbour3D) {
  // A cubic lattice at one level (h = 1.3 dx): the 3D default cell size must
  // keep the candidates per true neighbour at or below 2.5 too.
  const double dx = 0.05, h = 1.3 * dx;
  std::vector<V3> x;
  std::vector<std::uint64_t> id;
  std::vector<double> hh;
  for (int a = 0; a < 30; ++a)
    for (int b = 0; b < 30; ++b)
      for (int c = 0; c < 30; ++c) {
        x.emplace_back((a + 0.5) * dx, (b + 0.5) * dx, (c + 0.5) * dx);
        id.push_back(id.size());
        hh.push_back(h);
      }
  sph::CellList<3> cl;
  cl.build(x, id, hh, x.size(), V3::Zero(), sph::CellList<3>::default_cell_size(h, h));
  double cand = 0, nb = 0;
  const double lo = 4 * h, hi = 30 * dx - 4 * h;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i].minCoeff() < lo || x[i].maxCoeff() > hi) continue;
    cl.for_each_candidate(x, hh, i, [&](std::uint32_t j) {
      if (j == i) return;
      cand += 1;
      if ((x[i] - x[j]).squaredNorm() < 4 * h * h) nb += 1;
    });
  }
  std::printf("  3D lattice: %.2f candidates per neighbour\n", cand / nb);
  EXPECT_LE(cand / nb, 2.5);
}

// The runner's sort of the owned particles (Runner::sort_owned): the cell
// list's order, restricted to the owned entries (consume_order), applied to
// every field in place (ParticleSet::permute_owned). Afterwards the owned
// entries are in (cell, id) order, each entry's fields are still its own
// (every field derived from the id, tests/id_fields.hpp), and the emptied
// list finds nothing.
TEST(CellList, ConsumeOrderSortsTheOwnedParticles) {
  using V2 = sph::Vec<2>;
  sph::ParticleSet<2> ps;
  ps.set_optional(true, true, true);  // every field, the optional ones too
  const std::size_t n = 3000, halo = 400;
  ps.resize(n + halo);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 10);
  for (std::size_t k = 0; k < n + halo; ++k) {
    const std::uint64_t id = sph::testing::make_id(k * 7 % (n + halo));
    int field = 0;
    ps.for_each_field([&]<class T>(const sph::FieldInfo&, std::vector<T>& f) {
      f[k] = sph::testing::expected<T>(id, field++);
    });
    ps.x[k] = V2(u(rng), u(rng));
    ps.h[k] = 0.1 + 0.05 * static_cast<double>(k % 3);
    ps.id[k] = id;
  }
  ps.n_owned = n;
  ps.n_halo = halo;
  std::map<std::uint64_t, std::pair<V2, double>> xh_of;  // id, position and h: not id-derived
  for (std::size_t k = 0; k < n; ++k) xh_of[ps.id[k]] = {ps.x[k], ps.h[k]};
  sph::CellList<2> cells;
  const double cell = sph::CellList<2>::default_cell_size(0.1, 0.2);
  cells.build(ps.x, ps.id, ps.h, ps.size(), V2(-1, -1), cell);
  const std::vector<std::uint32_t> want_order = cells.order();
  std::vector<std::uint64_t> want_ids;
  for (const std::uint32_t i : want_order)
    if (i < n) want_ids.push_back(ps.id[i]);
  ps.drop_copies();
  cells.consume_order(n, [&](std::vector<std::uint32_t>& perm) {
    ASSERT_EQ(perm.size(), n);
    ps.permute_owned(perm);
    for (const std::uint32_t p : perm) ASSERT_LT(p, n) << "a mark left in the permutation";
  });
  ASSERT_EQ(ps.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(ps.id[k], want_ids[k]) << "entry " << k;
    int field = 0, bad = 0;
    ps.for_each_field([&]<class T>(const sph::FieldInfo& info, const std::vector<T>& f) {
      if (info.name != "id" && info.name != "position" && info.name != "smoothing_length")
        bad += !sph::testing::same_bits(f[k], sph::testing::expected<T>(ps.id[k], field));
      ++field;
    });
    ASSERT_EQ(bad, 0) << "entry " << k << " (id " << ps.id[k] << ") lost fields";
    ASSERT_EQ(ps.x[k], xh_of.at(ps.id[k]).first);
    ASSERT_EQ(ps.h[k], xh_of.at(ps.id[k]).second);
  }
  EXPECT_EQ(cells.size(), 0u);
  std::size_t found = 0;
  cells.for_each_candidate(ps.x, ps.h, 0, [&](std::uint32_t) { ++found; });
  EXPECT_EQ(found, 0u) << "the emptied list must find nothing";
}
