// Coarsening (src/refine/merge.hpp): a split undone by a merge gives every
// parent back (id, mass and h to the bit, position and velocity to
// round-off); mass exact, linear momentum to round-off, the kinetic-energy
// and angular-momentum changes equal to what merge() reports; the volume
// kept; groups that must not merge do not (drifted, incomplete, not calm,
// split further, merging into a zone); the same result when the set is cut
// between two "ranks" with halo copies; the calm counter; the id helpers.
//
// Tolerances. A merge sums four terms per quantity: the sum of m_d v_d
// carries ~4u of sum m|v| (u = 2^-53), so linear momentum agrees to 1e-14 of
// sum m|v| over a wave (compensated sums in the test). The reported
// kinetic-energy change -sum m_d |v_d - v|^2 / 2 is what the totals change
// by, up to the rounding of the totals themselves: 1e-12 of the total
// kinetic energy (the change is ~1e-2 of it here, differences of ~1e-14 of
// KE each). The same for angular momentum against sum m|x||v|.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <type_traits>
#include <vector>

#include "src/cell_list.hpp"
#include "src/kernel.hpp"
#include "src/refine/merge.hpp"
#include "src/refine/refine.hpp"
#include "tests/neumaier_sum.hpp"
#include "tests/test_eos.hpp"

namespace {

using V = sph::Vec<2>;
using PS = sph::ParticleSet<2>;
namespace ids = sph::ids;
namespace rf = sph::refine;

constexpr double kDx = 0.05;
constexpr double kHOverDx = 1.3;

using sph::testing::Sum;  // Neumaier (tests/neumaier_sum.hpp)

struct Totals {
  double mass, px, py, ke, L, volume, scale_p, scale_L;
};

Totals totals(const PS& ps) {
  Sum m, px, py, ke, L, vol, sp, sL;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const V& x = ps.x[i];
    const V& v = ps.v[i];
    m.add(ps.m[i]);
    px.add(ps.m[i] * v[0]);
    py.add(ps.m[i] * v[1]);
    ke.add(0.5 * ps.m[i] * v.squaredNorm());
    L.add(ps.m[i] * x[0] * v[1]);
    L.add(-ps.m[i] * x[1] * v[0]);
    vol.add(ps.m[i] / ps.rho[i]);
    sp.add(ps.m[i] * v.norm());
    sL.add(ps.m[i] * x.norm() * v.norm());
  }
  return {m.value(), px.value(), py.value(), ke.value(), L.value(), vol.value(), sp.value(), sL.value()};
}

sph::TaitEos eos() { return sph::testing::water_eos(10); }

sph::Walls<2> tank() {
  sph::Walls<2> w;
  w.lower = V(0, 0);
  w.upper = V(1, 1);
  w.type[0] = {sph::BoundaryType::NoSlip, sph::BoundaryType::NoSlip};
  w.type[1] = {sph::BoundaryType::NoSlip, sph::BoundaryType::FreeSlip};
  return w;
}

/// Owned fluid on the lattice (i + 1/2) dx over [0, 1] x [0, 0.6], slightly
/// varied density and velocity; ids not in index order.
PS fluid(std::uint64_t seed) {
  PS ps;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const sph::TaitEos e = eos();
  const int nx = 20, ny = 12;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const std::size_t k = ps.size();
      ps.resize(k + 1);
      ps.x[k] = V((i + 0.5) * kDx, (j + 0.5) * kDx);
      ps.id[k] = static_cast<std::uint64_t>((i * ny + j) * 7919 % 100003);
      ps.rho[k] = e.rho0 * (1 + 0.01 * std::sin(7 * ps.x[k][0] + 3 * ps.x[k][1]));
      ps.m[k] = e.rho0 * kDx * kDx;
      ps.h[k] = kHOverDx * kDx;
      ps.level[k] = 0;
      ps.kind[k] = static_cast<std::uint8_t>(sph::Kind::Fluid);
      ps.v[k] = V(0.3 * u(rng), 0.3 * u(rng));
      ps.a[k] = V(u(rng), u(rng));
      ps.drho[k] = u(rng);
      ps.p[k] = e.pressure(ps.rho[k]);
      ps.vh[k] = ps.v[k];
      ps.rhoh[k] = ps.rho[k];
      ps.cost[k] = 1;
    }
  ps.n_owned = ps.size();
  return ps;
}

rf::Params params() {
  rf::Params p;
  p.epsilon = 0.55;  // the paper's (epsilon, alpha)
  p.alpha = 0.7;
  p.seed = 12345;
  p.merge_every = 10;
  p.d_ref0 = kDx;
  p.max_level = 3;
  p.velocity_threshold = 3.0;
  p.merge = true;
  p.merge_velocity_threshold = 1.5;
  p.merge_min_steps = 10;
  double h = kHOverDx * kDx;  // the table make_params builds for one block
  for (int k = 0; k <= p.max_level; ++k, h = p.alpha * h) {
    p.h_levels.push_back(h);
    p.h_level_k.push_back(k);
  }
  return p;
}

/// Splits every `stride`-th owned particle of `ps` (level < max_level).
void split_some(PS& ps, const rf::Params& p, std::size_t stride, std::size_t offset = 0) {
  double hmax = 0, hmin = 1e300;
  for (std::size_t i = 0; i < ps.size(); ++i) hmax = std::max(hmax, ps.h[i]), hmin = std::min(hmin, ps.h[i]);
  std::vector<std::uint32_t> parents;
  for (std::size_t i = offset; i < ps.n_owned; i += stride)
    if (ps.level[i] < p.max_level) parents.push_back(static_cast<std::uint32_t>(i));
  const auto w = tank();
  sph::add_wall_ghosts(ps, w, 2 * hmax, eos(), V(V::Zero()));
  sph::CellList<2> cells;
  cells.build(ps.x, ps.id, ps.h, ps.size(), w.lower, sph::CellList<2>::default_cell_size(hmin, hmax));
  rf::split(ps, cells, parents, p, w, eos());
}

void make_calm(PS& ps, std::uint64_t steps) {
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.calm[i] = steps;
}

std::map<std::uint64_t, std::size_t> by_id(const PS& ps) {
  std::map<std::uint64_t, std::size_t> m;
  for (std::size_t i = 0; i < ps.n_owned; ++i) m[ps.id[i]] = i;
  return m;
}

}  // namespace

TEST(Merge, IdHelpersInvertDaughter) {
  for (std::uint64_t origin : {0ull, 1ull, 123456789ull, (1ull << 40) - 1}) {
    std::uint64_t id = origin;
    for (unsigned lev = 0; lev < 7; ++lev) {
      for (unsigned d = 0; d < 4; ++d) {
        const std::uint64_t c = ids::daughter(id, d);
        EXPECT_EQ(ids::level_of(c), lev + 1);
        EXPECT_EQ(ids::sibling_index(c), d);
        EXPECT_EQ(ids::parent(c), id);
      }
      id = ids::daughter(id, (lev * 3 + 1) % 4);
    }
  }
}

TEST(Merge, ParentHIsTheOriginalToTheBit) {
  const rf::Params p = params();
  double h = p.h_levels[0];
  for (int k = 1; k <= p.max_level; ++k) {
    const double hd = p.alpha * h;
    EXPECT_EQ(rf::parent_h(p, hd), h) << "level " << k;
    h = hd;
  }
}

TEST(Merge, UndoesASplit) {
  // Split a third of the particles, merge every group back: the original
  // set, particle by particle.
  const PS base = fluid(1);
  const rf::Params p = params();
  PS ps = base;
  split_some(ps, p, 3);
  ASSERT_GT(ps.n_owned, base.n_owned + 200);
  make_calm(ps, p.merge_min_steps);
  const auto st = rf::merge(ps, p, tank(), eos());
  EXPECT_EQ(ps.n_owned, base.n_owned);
  EXPECT_EQ(ps.size(), ps.n_owned);
  EXPECT_EQ(st.removed, 4 * st.merged);
  EXPECT_EQ(st.merged, (base.n_owned + 2) / 3);
  const auto a = by_id(base), b = by_id(ps);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [id, i] : a) {
    ASSERT_TRUE(b.contains(id)) << id;
    const std::size_t j = b.at(id);
    EXPECT_EQ(ps.m[j], base.m[i]);
    EXPECT_EQ(ps.h[j], base.h[i]);
    EXPECT_EQ(ps.level[j], 0);
    EXPECT_LE((ps.x[j] - base.x[i]).norm(), 1e-15);
    EXPECT_LE((ps.v[j] - base.v[i]).norm(), 1e-15);
    if (i % 3 == 0) {
      EXPECT_EQ(ps.calm[j], 0u);  // merged: counts afresh
    }
  }
}

TEST(Merge, ConservesMassAndMomentumReportsEnergyAndAngularMomentum) {
  const rf::Params p = params();
  PS ps = fluid(2);
  split_some(ps, p, 2);
  // The daughters' velocities diverge (as after a few steps of flow).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (ps.level[i] == 1) ps.v[i] += V(u(rng), u(rng));
    ps.rho[i] *= 1 + 1e-3 * u(rng);
  }
  make_calm(ps, p.merge_min_steps);
  const Totals before = totals(ps);
  const auto st = rf::merge(ps, p, tank(), eos());
  const Totals after = totals(ps);
  ASSERT_GT(st.merged, 100u);
  EXPECT_EQ(after.mass, before.mass);  // four equal powers-of-two fractions: exact
  EXPECT_LE(std::abs(after.px - before.px), 1e-14 * before.scale_p);
  EXPECT_LE(std::abs(after.py - before.py), 1e-14 * before.scale_p);
  EXPECT_LT(st.kinetic_change, 0);
  EXPECT_LE(std::abs((after.ke - before.ke) - st.kinetic_change), 1e-12 * before.ke);
  EXPECT_LE(std::abs((after.L - before.L) - st.angular_change[2]), 1e-12 * before.scale_L);
  EXPECT_LE(std::abs(after.volume - before.volume), 1e-14 * before.volume);
  std::printf("  %llu merges: dKE/KE %.2e, dL/sum m|x||v| %.2e, dV/V %.1e\n",
              static_cast<unsigned long long>(st.merged), st.kinetic_change / before.ke,
              st.angular_change[2] / before.scale_L, (after.volume - before.volume) / before.volume);
}

TEST(Merge, GroupsThatMustNotMerge) {
  const rf::Params p = params();
  PS base = fluid(3);
  split_some(base, p, 5);
  make_calm(base, p.merge_min_steps);
  const std::size_t n_split = base.n_owned;
  auto merged_with = [&](auto&& change) {
    PS ps = base;
    change(ps);
    return rf::merge(ps, p, tank(), eos()).merged;
  };
  const std::uint64_t all = merged_with([](PS&) {});
  ASSERT_GT(all, 10u);
  // Pick one group: the daughters of the first split parent.
  std::vector<std::size_t> g;
  const std::uint64_t P = ids::parent(base.id[n_split - 1]);
  for (std::size_t i = 0; i < base.n_owned; ++i)
    if (ids::level_of(base.id[i]) == 1 && ids::parent(base.id[i]) == P) g.push_back(i);
  ASSERT_EQ(g.size(), 4u);
  const double hP = p.h_levels[0];
  // One sibling not calm long enough.
  EXPECT_EQ(merged_with([&](PS& ps) { ps.calm[g[2]] = p.merge_min_steps - 1; }), all - 1);
  // One sibling drifted: more than h_P from the centre of mass.
  EXPECT_EQ(merged_with([&](PS& ps) { ps.x[g[1]][0] += 2.0 * hP; }),
            all - 1);  // >= 1.5 h_P - a from the centre
  // ... but a little drift is fine.
  EXPECT_EQ(merged_with([&](PS& ps) { ps.x[g[1]][0] += 0.2 * hP; }), all);
  // One sibling missing (removed, as if merged or lost).
  EXPECT_EQ(merged_with([&](PS& ps) {
              std::vector<char> rm(ps.n_owned, 0);
              rm[g[3]] = 1;
              ps.remove_owned(rm);
            }),
            all - 1);
  // One sibling split again: its level-2 daughters are not a level-1 sibling.
  EXPECT_EQ(merged_with([&](PS& ps) {
              std::vector<std::uint32_t> one{static_cast<std::uint32_t>(g[0])};
              double hmax = p.h_levels[0];
              const auto w = tank();
              sph::add_wall_ghosts(ps, w, 2 * hmax, eos(), V(V::Zero()));
              sph::CellList<2> cells;
              cells.build(ps.x, ps.id, ps.h, ps.size(), w.lower,
                          sph::CellList<2>::default_cell_size(p.alpha * p.alpha * hmax, hmax));
              rf::split(ps, cells, one, p, w, eos());
              make_calm(ps, p.merge_min_steps);
              for (std::size_t i = 0; i < ps.n_owned; ++i)  // the new level-2 group stays
                if (ids::level_of(ps.id[i]) == 2) ps.calm[i] = 0;
            }),
            all - 1);
  // Zone criterion: the merged particle would be inside a zone.
  rf::Params pz = p;
  pz.criterion = rf::Criterion::Zone;
  PS ps = base;
  V c = V::Zero();
  for (std::size_t i : g) c += 0.25 * ps.x[i];
  pz.zones = {rf::Zone{{c[0] - 1e-3, c[1] - 1e-3}, {c[0] + 1e-3, c[1] + 1e-3}}};
  EXPECT_EQ(rf::merge(ps, pz, tank(), eos()).merged, all - 1);
}

TEST(Merge, SameResultWhenCutBetweenTwoRanks) {
  // Rank A owns x < 0.5, rank B the rest; each holds halo copies of the other
  // side's particles within 2 h_max of the cut. Groups straddle the cut.
  const rf::Params p = params();
  PS all = fluid(4);
  split_some(all, p, 2, 1);
  make_calm(all, p.merge_min_steps);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (std::size_t i = 0; i < all.n_owned; ++i) all.x[i] += u(rng) * 0.05 * kDx * V(1, -1);
  const double cut = 10.5 * kDx, range = 2 * p.h_levels[0];  // through a column of parents
  auto rank_set = [&](bool left) {
    PS r;
    for (int pass = 0; pass < 2; ++pass)  // owned, then halo
      for (std::size_t i = 0; i < all.n_owned; ++i) {
        const bool mine = (all.x[i][0] < cut) == left;
        const bool near = std::abs(all.x[i][0] - cut) < range;
        if ((pass == 0 && mine) || (pass == 1 && !mine && near)) r.push_back_from(all, i);
      }
    std::size_t owned = 0;
    for (std::size_t i = 0; i < all.n_owned; ++i) owned += (all.x[i][0] < cut) == left;
    r.n_owned = owned;
    r.n_halo = r.size() - owned;
    // A halo copy holds the kMerge fields only (what the runner's exchange
    // sends): the rest is garbage here.
    r.for_each_field([&](const sph::FieldInfo& info, auto& f) {
      if (info.uses & sph::kMerge) return;
      using T = typename std::decay_t<decltype(f)>::value_type;
      for (std::size_t k = owned; k < r.size(); ++k) {
        if constexpr (std::is_same_v<T, double>)
          f[k] = std::numeric_limits<double>::quiet_NaN();
        else if constexpr (std::is_same_v<T, V>)
          f[k] = V::Constant(std::numeric_limits<double>::quiet_NaN());
        else
          f[k] = T{77};
      }
    });
    return r;
  };
  PS one = all, a = rank_set(true), b = rank_set(false);
  const auto s1 = rf::merge(one, p, tank(), eos());
  const auto sa = rf::merge(a, p, tank(), eos());
  const auto sb = rf::merge(b, p, tank(), eos());
  EXPECT_EQ(sa.merged + sb.merged, s1.merged);
  EXPECT_EQ(a.n_owned + b.n_owned, one.n_owned);
  std::map<std::uint64_t, int> sides;  // per group: bit 0 a sibling left of the cut, bit 1 right
  for (std::size_t i = 0; i < all.n_owned; ++i)
    if (ids::level_of(all.id[i]) == 1) sides[ids::parent(all.id[i])] |= all.x[i][0] < cut ? 1 : 2;
  EXPECT_GT(std::count_if(sides.begin(), sides.end(), [](const auto& kv) { return kv.second == 3; }), 3);
  const auto ref = by_id(one);
  for (const PS* r : {&a, &b})
    for (std::size_t i = 0; i < r->n_owned; ++i) {
      ASSERT_TRUE(ref.contains(r->id[i]));
      const std::size_t j = ref.at(r->id[i]);
      EXPECT_EQ(r->x[i], one.x[j]);
      EXPECT_EQ(r->v[i], one.v[j]);
      EXPECT_EQ(r->rho[i], one.rho[j]);
      EXPECT_EQ(r->m[i], one.m[j]);
      EXPECT_EQ(r->h[i], one.h[j]);
    }
}

TEST(Merge, CalmCounter) {
  rf::Params p = params();
  PS ps = fluid(5);
  split_some(ps, p, 4);
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.v[i] = V(i % 3 == 0 ? 2.0 : 1.0, 0);
  std::uint64_t ready = 0;
  for (int w = 0; w < 4; ++w) ready = rf::update_calm(ps, p, 3);  // 4 waves of 3 steps
  std::size_t expect = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const bool can = ids::level_of(ps.id[i]) >= 1 && i % 3 != 0;
    EXPECT_EQ(ps.calm[i], can ? 12u : 0u) << i;
    expect += can;
  }
  EXPECT_EQ(ready, expect);
  ps.v[1] = V(1.6, 0);  // above the merge threshold: the count starts again
  rf::update_calm(ps, p, 3);
  EXPECT_EQ(ps.calm[1], 0u);
}

namespace {

/// Daughters of many parents, shuffled so that no sibling group passes the
/// distance test but orphans of other groups lie close together: every
/// daughter moves by a fixed offset that depends on its sibling index.
PS scattered_orphans(std::uint64_t seed, const rf::Params& p) {
  PS ps = fluid(seed);
  split_some(ps, p, 1);  // every particle
  const double hP = p.h_levels[0];
  const V shift[4] = {V(1.2 * hP, 0), V(-1.2 * hP, 0), V(0, 1.2 * hP), V(0, -1.2 * hP)};
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    V& x = ps.x[i];
    x += shift[ids::sibling_index(ps.id[i])];
    x[0] = std::clamp(x[0], 0.01, 0.99);  // stay in the tank
    x[1] = std::clamp(x[1], 0.01, 0.99);
  }
  make_calm(ps, 2 * p.merge_min_steps);
  return ps;
}

}  // namespace

TEST(Merge, OrphansAreAdoptedConservingMassAndMomentum) {
  const rf::Params p = params();
  PS ps = scattered_orphans(6, p);
  const std::size_t n0 = ps.n_owned;
  const Totals before = totals(ps);
  const auto st = rf::merge(ps, p, tank(), eos());
  EXPECT_EQ(st.merged, 0u);          // no group passes the distance test
  EXPECT_EQ(st.orphans.size(), n0);  // all orphans
  std::uint64_t next = 1000000;      // above every original id here (< 100003)
  const auto all = rf::pack_orphans(ps, st.orphans);
  const auto ad = rf::adopt(ps, p, tank(), eos(), all, next);
  const Totals after = totals(ps);
  EXPECT_GT(ad.merged, n0 / 8);  // most orphans find three partners
  EXPECT_EQ(ps.n_owned, n0 - 3 * ad.merged);
  EXPECT_EQ(next, 1000000 + ad.merged);
  EXPECT_EQ(after.mass, before.mass);
  EXPECT_LE(std::abs(after.px - before.px), 1e-14 * before.scale_p);
  EXPECT_LE(std::abs(after.py - before.py), 1e-14 * before.scale_p);
  EXPECT_LE(std::abs((after.ke - before.ke) - ad.kinetic_change), 1e-12 * before.ke);
  EXPECT_LE(std::abs((after.L - before.L) - ad.angular_change[2]), 1e-12 * before.scale_L);
  EXPECT_LE(std::abs(after.volume - before.volume), 1e-14 * before.volume);
  std::map<std::uint64_t, int> seen;
  std::size_t fresh = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    EXPECT_EQ(++seen[ps.id[i]], 1) << "duplicate id " << ps.id[i];
    if (ps.id[i] >= 1000000 && ps.id[i] < next) {  // a fresh id
      ++fresh;
      EXPECT_EQ(ps.level[i], 0);
      EXPECT_EQ(ps.h[i], p.h_levels[0]);  // the parent's h, to the bit
      EXPECT_EQ(ps.m[i], 4 * (0.25 * eos().rho0 * kDx * kDx));
    }
  }
  EXPECT_EQ(fresh, ad.merged);
  std::printf("  %zu orphans -> %llu adopted groups, dKE/KE %.2e\n", n0,
              static_cast<unsigned long long>(ad.merged), ad.kinetic_change / before.ke);
}

TEST(Merge, AdoptionTheSameOnTwoRanks) {
  const rf::Params p = params();
  const PS all = scattered_orphans(7, p);
  const double cut = 0.5;
  auto owned_part = [&](bool left) {
    PS r;
    for (std::size_t i = 0; i < all.n_owned; ++i)
      if ((all.x[i][0] < cut) == left) r.push_back_from(all, i);
    r.n_owned = r.size();
    return r;
  };
  PS one = all, a = owned_part(true), b = owned_part(false);
  std::vector<std::uint64_t> ids_a, ids_b, ids_one;
  for (std::size_t i = 0; i < a.n_owned; ++i) ids_a.push_back(a.id[i]);
  for (std::size_t i = 0; i < b.n_owned; ++i) ids_b.push_back(b.id[i]);
  for (std::size_t i = 0; i < one.n_owned; ++i) ids_one.push_back(one.id[i]);
  // The all-gathered lists: rank order, which differs from one rank's order.
  std::vector<double> list = rf::pack_orphans(b, ids_b);
  const auto la = rf::pack_orphans(a, ids_a);
  list.insert(list.end(), la.begin(), la.end());
  std::uint64_t n1 = 500000, na = 500000, nb = 500000;
  const auto s1 = rf::adopt(one, p, tank(), eos(), rf::pack_orphans(one, ids_one), n1);
  const auto sa = rf::adopt(a, p, tank(), eos(), list, na);
  const auto sb = rf::adopt(b, p, tank(), eos(), list, nb);
  EXPECT_EQ(na, n1);
  EXPECT_EQ(nb, n1);
  EXPECT_EQ(sa.merged + sb.merged, s1.merged);
  EXPECT_EQ(a.n_owned + b.n_owned, one.n_owned);
  const auto ref = by_id(one);
  for (const PS* r : {&a, &b})
    for (std::size_t i = 0; i < r->n_owned; ++i) {
      ASSERT_TRUE(ref.contains(r->id[i]));
      const std::size_t j = ref.at(r->id[i]);
      EXPECT_EQ(r->x[i], one.x[j]);
      EXPECT_EQ(r->v[i], one.v[j]);
      EXPECT_EQ(r->rho[i], one.rho[j]);
      EXPECT_EQ(r->m[i], one.m[j]);
    }
}

TEST(Merge, ThreeLevelsDownAndBack) {
  // Split a patch of the set three times (levels 1, 2, 3), then merge wave by
  // wave: 3 -> 2 -> 1 -> 0, the original particles back (ids, masses, h to the bit).
  const PS base = fluid(8);
  const rf::Params p = params();  // max_level 3
  PS ps = base;
  for (int level = 0; level < 3; ++level) {
    double hmax = 0, hmin = 1e300;
    for (std::size_t i = 0; i < ps.size(); ++i)
      hmax = std::max(hmax, ps.h[i]), hmin = std::min(hmin, ps.h[i]);
    std::vector<std::uint32_t> parents;
    for (std::size_t i = 0; i < ps.n_owned; ++i)
      if (ps.x[i][0] > 0.3 && ps.x[i][0] < 0.7 && ps.x[i][1] > 0.15 && ps.x[i][1] < 0.45 &&
          ps.level[i] == level)
        parents.push_back(static_cast<std::uint32_t>(i));
    ASSERT_FALSE(parents.empty());
    const auto w = tank();
    sph::add_wall_ghosts(ps, w, 2 * hmax, eos(), V(V::Zero()));
    sph::CellList<2> cells;
    cells.build(ps.x, ps.id, ps.h, ps.size(), w.lower, sph::CellList<2>::default_cell_size(hmin, hmax));
    rf::split(ps, cells, parents, p, w, eos());
  }
  std::size_t n3 = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) n3 += ps.level[i] == 3;
  ASSERT_GT(n3, 500u);
  for (int wave = 0; wave < 3; ++wave) {
    make_calm(ps, p.merge_min_steps);
    const auto st = rf::merge(ps, p, tank(), eos());
    EXPECT_GT(st.merged, 0u) << "wave " << wave;
  }
  EXPECT_EQ(ps.n_owned, base.n_owned);
  const auto a = by_id(base), b = by_id(ps);
  for (const auto& [id, i] : a) {
    ASSERT_TRUE(b.contains(id)) << id;
    const std::size_t j = b.at(id);
    EXPECT_EQ(ps.m[j], base.m[i]);
    EXPECT_EQ(ps.h[j], base.h[i]);
    EXPECT_EQ(ps.level[j], 0);
    EXPECT_LE((ps.x[j] - base.x[i]).norm(), 1e-14);
  }
}

TEST(Merge, AcrossAPeriodicBoundary) {
  // Periodic in x: parents next to x = 0 split into daughters on both sides
  // of the boundary (the split wraps them); with halo images of the
  // particles near either end present (as the runner's halo has them), each
  // group merges back into its parent at the parent's place.
  sph::Walls<2> w = tank();
  w.type[0] = {sph::BoundaryType::Periodic, sph::BoundaryType::Periodic};
  const rf::Params p = params();
  PS base = fluid(9);
  // Move the lattice by a quarter spacing left, wrapped: the first column sits
  // at dx/4, and its daughters at dx/4 - 0.275 dx < 0 wrap to the far end.
  for (std::size_t i = 0; i < base.n_owned; ++i) {
    base.x[i][0] -= 0.25 * kDx;
    sph::wrap_periodic(base.x[i], w);
  }
  PS ps = base;
  std::vector<std::uint32_t> parents;
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    if (ps.x[i][0] < kDx || ps.x[i][0] > 1 - kDx) parents.push_back(static_cast<std::uint32_t>(i));
  {
    const double hmax = p.h_levels[0];
    sph::add_wall_ghosts(ps, w, 2 * hmax, eos(), V(V::Zero()));
    sph::CellList<2> cells;
    cells.build(ps.x, ps.id, ps.h, ps.size(), V(-1, 0),
                sph::CellList<2>::default_cell_size(p.alpha * hmax, hmax));
    rf::split(ps, cells, parents, p, w, eos());
  }
  std::size_t wrapped = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) wrapped += ids::level_of(ps.id[i]) == 1 && ps.x[i][0] > 0.5;
  ASSERT_GT(wrapped, 12u);  // the right-hand daughters of the far column and the wrapped ones
  make_calm(ps, p.merge_min_steps);
  // Halo images: every particle within 2 h of an end, shifted by one period.
  const std::size_t owned = ps.n_owned;
  for (std::size_t i = 0; i < owned; ++i) {
    const double x = ps.x[i][0];
    if (x < 2 * p.h_levels[0] || x > 1 - 2 * p.h_levels[0]) {
      ps.push_back_from(ps, i);
      ps.x.back()[0] += x < 0.5 ? 1.0 : -1.0;
    }
  }
  ps.n_owned = owned;
  ps.n_halo = ps.size() - owned;
  const auto st = rf::merge(ps, p, w, eos());
  EXPECT_EQ(st.merged, parents.size());
  EXPECT_EQ(ps.n_owned, base.n_owned);
  const auto a = by_id(base), b = by_id(ps);
  for (const auto& [id, i] : a) {
    ASSERT_TRUE(b.contains(id)) << id;
    const std::size_t j = b.at(id);
    EXPECT_LE((ps.x[j] - base.x[i]).norm(), 1e-14) << "id " << id;
    EXPECT_GE(ps.x[j][0], 0.0);
    EXPECT_LT(ps.x[j][0], 1.0);
  }
}
