// Refinement and coarsening in 3D (the cube pattern of docs/method.md, "3D"; the runner is
// still 2D): ids with 3 bits per level, the split into eight daughters at
// the corners of a cube (aligned and randomly rotated), its conservation of
// mass, linear and angular momentum and kinetic energy, the CSPM density,
// and the merge that undoes it.
//
// Tolerances as in test_refine / test_merge: compensated sums in the test,
// 1e-14 relative to sum|terms| for what a split conserves exactly per
// parent up to the rounding of x_n + o_d (angular momentum) and of the
// rotation; rotation matrices orthonormal to 1e-15.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "src/cell_list.hpp"
#include "src/refine/merge.hpp"
#include "src/refine/refine.hpp"
#include "tests/neumaier_sum.hpp"
#include "tests/test_eos.hpp"

namespace {

using V = sph::Vec<3>;
using PS = sph::ParticleSet<3>;
namespace ids = sph::ids;
namespace rf = sph::refine;

constexpr double kDx = 0.05;
constexpr double kHOverDx = 1.3;

using sph::testing::Sum;  // Neumaier (tests/neumaier_sum.hpp)

struct Totals {
  double mass, ke, scale_p, scale_L;
  V p, L;
};

Totals totals(const PS& ps) {
  Sum m, ke, sp, sL, p[3], L[3];
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const V& x = ps.x[i];
    const V& v = ps.v[i];
    m.add(ps.m[i]);
    ke.add(0.5 * ps.m[i] * v.squaredNorm());
    sp.add(ps.m[i] * v.norm());
    sL.add(ps.m[i] * x.norm() * v.norm());
    for (int d = 0; d < 3; ++d) p[d].add(ps.m[i] * v[d]);
    L[0].add(ps.m[i] * x[1] * v[2]);
    L[0].add(-ps.m[i] * x[2] * v[1]);
    L[1].add(ps.m[i] * x[2] * v[0]);
    L[1].add(-ps.m[i] * x[0] * v[2]);
    L[2].add(ps.m[i] * x[0] * v[1]);
    L[2].add(-ps.m[i] * x[1] * v[0]);
  }
  return {m.value(),
          ke.value(),
          sp.value(),
          sL.value(),
          V(p[0].value(), p[1].value(), p[2].value()),
          V(L[0].value(), L[1].value(), L[2].value())};
}

sph::TaitEos eos() { return sph::testing::water_eos(10); }

sph::Walls<3> open_box() {  // no walls: no ghosts needed
  sph::Walls<3> w;
  w.lower = V(0, 0, 0);
  w.upper = V(1, 1, 1);
  for (int d = 0; d < 3; ++d) w.type[d] = {sph::BoundaryType::Open, sph::BoundaryType::Open};
  return w;
}

/// Owned fluid on the lattice (i + 1/2) dx in [0, 0.5] x [0, 0.5] x [0, 0.3],
/// varied density and velocity, ids not in index order.
PS fluid(std::uint64_t seed, double rho_amp = 0.01) {
  PS ps;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const sph::TaitEos e = eos();
  const int nx = 10, ny = 10, nz = 6;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const std::size_t q = ps.size();
        ps.resize(q + 1);
        ps.x[q] = V((i + 0.5) * kDx, (j + 0.5) * kDx, (k + 0.5) * kDx);
        ps.id[q] = static_cast<std::uint64_t>(((i * ny + j) * nz + k) * 7919 % 100003);
        ps.rho[q] = e.rho0 * (1 + rho_amp * std::sin(7 * ps.x[q][0] + 3 * ps.x[q][1] + 5 * ps.x[q][2]));
        ps.m[q] = e.rho0 * kDx * kDx * kDx;
        ps.h[q] = kHOverDx * kDx;
        ps.level[q] = 0;
        ps.kind[q] = static_cast<std::uint8_t>(sph::Kind::Fluid);
        ps.v[q] = V(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
        ps.a[q] = V(u(rng), u(rng), u(rng));
        ps.drho[q] = u(rng);
        ps.p[q] = e.pressure(ps.rho[q]);
        ps.vh[q] = ps.v[q];
        ps.rhoh[q] = ps.rho[q];
        ps.cost[q] = 1;
      }
  ps.n_owned = ps.size();
  return ps;
}

rf::Params params(rf::Pattern pat = rf::Pattern::Aligned) {
  rf::Params p;
  p.epsilon = 0.55;  // the paper's (epsilon, alpha)
  p.alpha = 0.7;
  p.merge_every = 10;
  p.d_ref0 = kDx;
  p.max_level = 3;
  p.velocity_threshold = 3.0;
  p.pattern = pat;
  p.seed = 77;
  p.merge = true;
  p.merge_velocity_threshold = 1.5;
  p.merge_min_steps = 10;
  double h = kHOverDx * kDx;
  for (int k = 0; k <= p.max_level; ++k, h = p.alpha * h) {
    p.h_levels.push_back(h);
    p.h_level_k.push_back(k);
  }
  return p;
}

/// The interior particles (at least h from every face of the block).
std::vector<std::uint32_t> interior(const PS& ps) {
  std::vector<std::uint32_t> out;
  const double m = kHOverDx * kDx;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const V& x = ps.x[i];
    if (x[0] > m && x[0] < 0.5 - m && x[1] > m && x[1] < 0.5 - m && x[2] > m && x[2] < 0.3 - m)
      out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

PS split_copy(const PS& base, const std::vector<std::uint32_t>& parents, const rf::Params& p) {
  PS ps = base;
  double hmin = 1e300, hmax = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) hmin = std::min(hmin, ps.h[i]), hmax = std::max(hmax, ps.h[i]);
  sph::CellList<3> cells;
  cells.build(ps.x, ps.id, ps.h, ps.size(), V(0, 0, 0), sph::CellList<3>::default_cell_size(hmin, hmax));
  const auto st = rf::split(ps, cells, parents, p, open_box(), eos());
  EXPECT_EQ(st.split, parents.size());
  return ps;
}

std::map<std::uint64_t, std::size_t> by_id(const PS& ps) {
  std::map<std::uint64_t, std::size_t> m;
  for (std::size_t i = 0; i < ps.n_owned; ++i) m[ps.id[i]] = i;
  return m;
}

}  // namespace

TEST(Refine3D, IdsHoldEightDaughtersPerLevel) {
  for (std::uint64_t origin : {0ull, 5ull, (1ull << 35) - 1}) {
    std::uint64_t id = origin;
    std::set<std::uint64_t> seen;
    for (unsigned lev = 0; lev < 7; ++lev) {
      for (unsigned d = 0; d < 8; ++d) {
        const std::uint64_t c = ids::daughter<3>(id, d);
        EXPECT_EQ(ids::level_of(c), lev + 1);
        EXPECT_EQ(ids::sibling_index<3>(c), d);
        EXPECT_EQ(ids::parent<3>(c), id);
        EXPECT_EQ(c & ids::kOriginMask<3>, origin);
        EXPECT_EQ(c >> ids::kGhostShift, 0u);  // clear of the ghost code
        EXPECT_TRUE(seen.insert(c).second);
      }
      id = ids::daughter<3>(id, (lev * 5 + 3) % 8);
    }
  }
}

TEST(Refine3D, RotationsAreOrthonormalAndReproducible) {
  const rf::Params p = params(rf::Pattern::RandomRotation);
  for (std::uint64_t id : {1ull, 2ull, 12345ull, 99999ull}) {
    const auto R = rf::rotation_3d(p, id);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double dot = 0;
        for (int k = 0; k < 3; ++k) dot += R[3 * a + k] * R[3 * b + k];
        EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-15);
      }
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    EXPECT_NEAR(det, 1.0, 1e-15);
    EXPECT_EQ(rf::rotation_3d(p, id), R);
    EXPECT_NE(rf::rotation_3d(p, id + 1), R);
  }
  const auto off = rf::daughter_offsets<3>(p, 42, 0);
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(off[k].norm(), 0.5 * p.epsilon * kDx * std::sqrt(3.0), 1e-16);
    EXPECT_EQ(V(off[k] + off[7 - k]), V(V::Zero()));  // corner 7 - k is the exact negation of corner k
  }
}

TEST(Refine3D, SplitConservesMassMomentumEnergy) {
  const PS base = fluid(1);
  for (auto pat : {rf::Pattern::Aligned, rf::Pattern::RandomRotation}) {
    const rf::Params p = params(pat);
    const auto parents = interior(base);
    ASSERT_GT(parents.size(), 20u);
    const PS after = split_copy(base, parents, p);
    EXPECT_EQ(after.n_owned, base.n_owned + 7 * parents.size());
    const Totals a = totals(base), b = totals(after);
    EXPECT_LE(std::abs(b.mass - a.mass), 1e-14 * a.mass);
    EXPECT_LE((b.p - a.p).norm(), 1e-14 * a.scale_p);
    EXPECT_LE(std::abs(b.ke - a.ke), 1e-14 * a.ke);
    EXPECT_LE((b.L - a.L).norm(), 1e-14 * a.scale_L);
    // Daughters: m/8, h alpha h, level 1, at the cube's corners around the parent.
    const auto ia = by_id(base), ib = by_id(after);
    for (const std::uint32_t n : parents) {
      const auto off = rf::daughter_offsets<3>(p, base.id[n], 0);
      for (unsigned d = 0; d < 8; ++d) {
        const std::size_t j = ib.at(ids::daughter<3>(base.id[n], d));
        EXPECT_EQ(after.m[j], base.m[n] / 8);
        EXPECT_EQ(after.h[j], p.alpha * base.h[n]);
        EXPECT_EQ(after.level[j], 1);
        EXPECT_EQ(after.v[j], base.v[n]);
        EXPECT_EQ(after.x[j], V(base.x[n] + off[d]));
      }
      EXPECT_FALSE(ib.contains(base.id[n]));
    }
  }
}

TEST(Refine3D, CspmReproducesAUniformDensity) {
  const PS base = fluid(2, 0.0);  // rho = rho0 everywhere
  const rf::Params p = params(rf::Pattern::RandomRotation);
  const PS after = split_copy(base, interior(base), p);
  for (std::size_t i = 0; i < after.n_owned; ++i) {
    if (after.level[i] == 1) {
      EXPECT_NEAR(after.rho[i], eos().rho0, 1e-12 * eos().rho0);
    }
  }
}

TEST(Refine3D, MergeUndoesTheSplit) {
  const PS base = fluid(3);
  const rf::Params p = params(rf::Pattern::RandomRotation);
  PS ps = split_copy(base, interior(base), p);
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.calm[i] = p.merge_min_steps;
  const Totals a = totals(ps);
  const auto st = rf::merge(ps, p, open_box(), eos());
  const Totals b = totals(ps);
  EXPECT_EQ(st.merged, interior(base).size());
  EXPECT_EQ(ps.n_owned, base.n_owned);
  EXPECT_EQ(b.mass, a.mass);
  EXPECT_LE((b.p - a.p).norm(), 1e-14 * a.scale_p);
  const auto ia = by_id(base), ib = by_id(ps);
  for (const auto& [id, i] : ia) {
    ASSERT_TRUE(ib.contains(id));
    const std::size_t j = ib.at(id);
    EXPECT_EQ(ps.m[j], base.m[i]);
    EXPECT_EQ(ps.h[j], base.h[i]);
    EXPECT_LE((ps.x[j] - base.x[i]).norm(), 1e-15);
    EXPECT_LE((ps.v[j] - base.v[i]).norm(), 1e-15);
  }
}

TEST(Refine3D, MergeReportsEnergyAndAngularMomentumAndAdoptsOrphans) {
  const PS base = fluid(4);
  const rf::Params p = params();
  PS ps = split_copy(base, interior(base), p);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    if (ps.level[i] == 1) ps.v[i] += V(u(rng), u(rng), u(rng));
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.calm[i] = p.merge_min_steps;
  {
    PS q = ps;
    const Totals a = totals(q);
    const auto st = rf::merge(q, p, open_box(), eos());
    const Totals b = totals(q);
    ASSERT_GT(st.merged, 20u);
    EXPECT_LE(std::abs((b.ke - a.ke) - st.kinetic_change), 1e-12 * a.ke);
    const V dL(st.angular_change[0], st.angular_change[1], st.angular_change[2]);
    EXPECT_LE((b.L - a.L - dL).norm(), 1e-12 * a.scale_L);
  }
  // Orphans: every daughter moved off its siblings, by an offset of its own.
  const double hP = p.h_levels[0];
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    if (ps.level[i] == 1) {
      const unsigned d = ids::sibling_index<3>(ps.id[i]);
      V s = V::Zero();
      s[d % 3] = (d & 4 ? 1.2 : -1.2) * hP;
      ps.x[i] += s;
      ps.calm[i] = 2 * p.merge_min_steps;
    }
  const auto st = rf::merge(ps, p, open_box(), eos());
  EXPECT_EQ(st.merged, 0u);
  const std::size_t n_before = ps.n_owned;
  std::uint64_t next = 1u << 20;
  const Totals a = totals(ps);
  const auto ad = rf::adopt(ps, p, open_box(), eos(), rf::pack_orphans(ps, st.orphans), next);
  const Totals b = totals(ps);
  EXPECT_GT(ad.merged, 5u);
  EXPECT_EQ(b.mass, a.mass);
  EXPECT_LE((b.p - a.p).norm(), 1e-14 * a.scale_p);
  EXPECT_EQ(ps.n_owned, n_before - 7 * ad.merged);
  EXPECT_EQ(next, (1u << 20) + ad.merged);
}

TEST(Refine3D, WallGhostIdsOfABoxAreDistinct) {
  // A particle in a corner of a box with six walls has three single, three
  // edge and one corner image: seven distinct codes, each in the 5 bits above
  // kGhostShift (a bit per wall would need 6). Over four corners (all low,
  // all high, and two mixed) the images are of 20 kinds, 20 distinct codes.
  sph::Walls<3> w;
  w.lower = V(0, 0, 0);
  w.upper = V(1, 1, 1);
  for (int d = 0; d < 3; ++d) w.type[d] = {sph::BoundaryType::NoSlip, sph::BoundaryType::FreeSlip};
  std::set<std::uint64_t> codes;
  for (const V& x : {V(0.01, 0.01, 0.01), V(0.99, 0.99, 0.99), V(0.01, 0.99, 0.01), V(0.99, 0.01, 0.99)}) {
    PS ps = fluid(6);
    ps.resize(1);
    ps.n_owned = 1;
    ps.x[0] = x;
    ps.id[0] = ids::daughter<3>(ids::daughter<3>(12345, 7), 7);  // a level-2 daughter: high path bits
    sph::add_wall_ghosts(ps, w, 0.05, eos(), V(0, 0, -9.81));
    ASSERT_EQ(ps.n_ghost(), 7u);
    std::set<std::uint64_t> mine;
    for (std::size_t k = 1; k < ps.size(); ++k) {
      EXPECT_EQ(ps.id[k] & ids::kRealMask, ps.id[0]);
      const std::uint64_t code = ps.id[k] >> ids::kGhostShift;
      EXPECT_GT(code, 0u);
      EXPECT_LT(code, 32u);
      EXPECT_TRUE(mine.insert(code).second) << "code " << code << " twice";
      codes.insert(code);
    }
  }
  EXPECT_EQ(codes.size(), 20u);
}
