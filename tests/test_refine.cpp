// Particle splitting (src/refine/refine.hpp): conservation of mass, linear
// and angular momentum and kinetic energy; daughter ids, levels and fields;
// the CSPM density (0th-order consistency, brute force, decomposition
// independence); the rotated pattern's reproducibility; the criteria and
// max_level; the wall rule.
//
// Tolerances. Sums are compensated (Neumaier), so a test sum carries an
// error of ~u * sum|terms| (u = 2^-53 = 1.1e-16). A split is exact per
// parent for mass, momentum and kinetic energy (m/4 and 0.5 m/4 |v|^2 are
// power-of-two scalings of the parent's terms), so these agree to ~1e-16
// relative to sum|terms|; asserted at 1e-14. Angular momentum adds one
// rounding of x_n + o_d per component: |dL| <= ~2u m|x||v| per parent, so
// 1e-14 relative to sum m|x||v| too. The Shepard density is a ratio of two
// sums of n positive terms (~25 neighbours here, at most ~40), each term with
// <= 2 roundings: relative error <= (2n + 3)u <= 1e-14.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <vector>

#include "src/case_params.hpp"
#include "src/kernel.hpp"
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
  double mass, px, py, ke, L;  // L about `about`
  double scale_p, scale_L;     // sum m|v|, sum m|x - about||v|
};

Totals totals(const PS& ps, const V& about = V::Zero()) {
  Sum m, px, py, ke, L, sp, sL;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const V r = ps.x[i] - about;
    const V& v = ps.v[i];
    m.add(ps.m[i]);
    px.add(ps.m[i] * v[0]);
    py.add(ps.m[i] * v[1]);
    ke.add(0.5 * ps.m[i] * v.squaredNorm());
    L.add(ps.m[i] * r[0] * v[1]);
    L.add(-ps.m[i] * r[1] * v[0]);
    sp.add(ps.m[i] * v.norm());
    sL.add(ps.m[i] * r.norm() * v.norm());
  }
  return {m.value(), px.value(), py.value(), ke.value(), L.value(), sp.value(), sL.value()};
}

sph::TaitEos eos() { return sph::testing::water_eos(10); }

sph::Walls<2> tank(sph::BoundaryType x_type = sph::BoundaryType::NoSlip) {
  sph::Walls<2> w;
  w.lower = V(0, 0);
  w.upper = V(1, 1);
  w.type[0] = {x_type, x_type};
  w.type[1] = {sph::BoundaryType::NoSlip, sph::BoundaryType::FreeSlip};
  return w;
}

/// Owned fluid on the lattice (i + 1/2) dx over [0, 1] x [0, 0.6], with
/// varied density, mass and velocity and random rates; ids not in index order.
PS fluid(std::uint64_t seed, double rho_amp = 0.01) {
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
      ps.rho[k] = e.rho0 * (1 + rho_amp * std::sin(7 * ps.x[k][0] + 3 * ps.x[k][1]));
      ps.m[k] = e.rho0 * kDx * kDx * (1 + 0.1 * u(rng));
      ps.h[k] = kHOverDx * kDx;
      ps.level[k] = 0;
      ps.kind[k] = static_cast<std::uint8_t>(sph::Kind::Fluid);
      ps.v[k] = V(3 * u(rng), 3 * u(rng));
      ps.a[k] = V(u(rng), u(rng));
      ps.drho[k] = u(rng);
      ps.p[k] = e.pressure(ps.rho[k]);
      ps.vh[k] = ps.v[k];
      ps.rhoh[k] = ps.rho[k];
    }
  ps.n_owned = ps.size();
  return ps;
}

double h_max_of(const PS& ps) {
  double h = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) h = std::max(h, ps.h[i]);
  return h;
}

/// Wall ghosts and the cell list, as the runner's evaluate() does: cells of
/// the runner's default size unless `cell` (> 0) says otherwise.
void prepare(PS& ps, sph::CellList<2>& cells, const sph::Walls<2>& w, const V& g = V::Zero(),
             double cell = 0) {
  const double hm = h_max_of(ps);
  double hmin = hm;
  for (std::size_t i = 0; i < ps.size(); ++i) hmin = std::min(hmin, ps.h[i]);
  sph::add_wall_ghosts(ps, w, 2 * hm, eos(), g);
  cells.build(ps.x, ps.id, ps.h, ps.size(), w.lower,
              cell > 0 ? cell : sph::CellList<2>::default_cell_size(hmin, hm));
}

rf::Params params(rf::Pattern pat = rf::Pattern::Aligned, double eps = 0.55, double alpha = 0.7) {
  rf::Params p;
  p.epsilon = eps;
  p.alpha = alpha;
  p.pattern = pat;
  p.d_ref0 = kDx;
  p.max_level = 3;
  p.velocity_threshold = 3.0;
  p.seed = 2024;
  p.merge_velocity_threshold = 5;
  p.merge_min_steps = 100;
  p.merge_every = 10;
  return p;
}

/// Splits `parents` of a fresh copy of `base`; returns the result.
PS split_copy(const PS& base, const std::vector<std::uint32_t>& parents, const rf::Params& p,
              const sph::Walls<2>& w, rf::SplitStats* st = nullptr, const V& g = V::Zero()) {
  PS ps = base;
  sph::CellList<2> cells;
  prepare(ps, cells, w, g);
  const auto s = rf::split(ps, cells, parents, p, w, eos());
  if (st) *st = s;
  return ps;
}

std::map<std::uint64_t, std::size_t> by_id(const PS& ps) {
  std::map<std::uint64_t, std::size_t> m;
  for (std::size_t i = 0; i < ps.n_owned; ++i) m[ps.id[i]] = i;
  return m;
}

void expect_conserved(const PS& before, const PS& after, const V& about, const char* what) {
  const Totals a = totals(before, about), b = totals(after, about);
  const double tol = 1e-14;
  EXPECT_LE(std::abs(b.mass - a.mass), tol * a.mass) << what;
  EXPECT_LE(std::abs(b.px - a.px), tol * a.scale_p) << what;
  EXPECT_LE(std::abs(b.py - a.py), tol * a.scale_p) << what;
  EXPECT_LE(std::abs(b.ke - a.ke), tol * a.ke) << what;
  EXPECT_LE(std::abs(b.L - a.L), tol * a.scale_L) << what;
  std::printf("  [%s] relative change: mass %.1e  P %.1e %.1e  KE %.1e  L %.1e\n", what,
              std::abs(b.mass - a.mass) / a.mass, std::abs(b.px - a.px) / a.scale_p,
              std::abs(b.py - a.py) / a.scale_p, std::abs(b.ke - a.ke) / a.ke,
              std::abs(b.L - a.L) / a.scale_L);
}

std::vector<std::uint32_t> interior_parents(const PS& ps, std::size_t stride) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < ps.n_owned; i += stride) out.push_back(static_cast<std::uint32_t>(i));
  return out;
}

}  // namespace

TEST(Refine, OneSplitConservesMassMomentumEnergy) {
  const PS base = fluid(1);
  const auto w = tank();
  for (auto pat : {rf::Pattern::Aligned, rf::Pattern::RandomRotation}) {
    const rf::Params p = params(pat);
    const std::uint32_t n = 5 * 12 + 6;  // an interior particle
    rf::SplitStats st;
    const PS after = split_copy(base, {n}, p, w, &st);
    EXPECT_EQ(st.split, 1u);
    EXPECT_EQ(st.refused_wall, 0u);
    EXPECT_EQ(after.n_owned, base.n_owned + 3);
    EXPECT_EQ(after.size(), after.n_owned);  // copies dropped
    EXPECT_EQ(after.n_halo, 0u);
    for (const V& about : {V(0, 0), V(0.37, -2.5), V(10, 7)})
      expect_conserved(base, after, about, pat == rf::Pattern::Aligned ? "one, aligned" : "one, rotated");
  }
}

TEST(Refine, WaveConservesMassMomentumEnergy) {
  const PS base = fluid(2);
  const auto w = tank();
  for (auto pat : {rf::Pattern::Aligned, rf::Pattern::RandomRotation}) {
    const rf::Params p = params(pat);
    const auto parents = interior_parents(base, 3);
    rf::SplitStats st;
    const PS after = split_copy(base, parents, p, w, &st);
    EXPECT_EQ(st.split + st.refused_wall, parents.size());
    EXPECT_GT(st.split, 60u);
    EXPECT_EQ(after.n_owned, base.n_owned + 3 * st.split);
    for (const V& about : {V(0, 0), V(0.37, -2.5)})
      expect_conserved(base, after, about, pat == rf::Pattern::Aligned ? "wave, aligned" : "wave, rotated");
    // A second wave over the daughters (level 1 -> 2).
    std::vector<std::uint32_t> again;
    for (std::size_t i = 0; i < after.n_owned; ++i)
      if (after.level[i] == 1 && i % 2 == 0) again.push_back(static_cast<std::uint32_t>(i));
    const PS after2 = split_copy(after, again, p, w, &st);
    EXPECT_GT(st.split, 0u);
    expect_conserved(after, after2, V(0.2, 0.1), "second wave");
  }
}

TEST(Refine, DaughterIdsFieldsAndGeometry) {
  const PS base = fluid(3);
  const auto w = tank();
  const rf::Params p = params(rf::Pattern::Aligned, 0.55, 0.7);
  const auto parents = interior_parents(base, 4);
  rf::SplitStats st;
  const PS after = split_copy(base, parents, p, w, &st);
  const auto idx = by_id(after);
  EXPECT_EQ(idx.size(), after.n_owned);  // ids unique
  std::set<std::uint64_t> split_ids;
  const auto bmap = by_id(base);
  std::size_t checked = 0;
  for (const auto n : parents) {
    const std::uint64_t pid = base.id[n];
    if (!idx.count(ids::daughter(pid, 0))) {
      EXPECT_TRUE(idx.count(pid)) << "refused parent " << pid << " must be kept";
      continue;
    }
    EXPECT_FALSE(idx.count(pid)) << "parent " << pid << " not removed";
    const double a = 0.5 * p.epsilon * kDx;
    const V expect_off[4] = {V(a, a), V(-a, a), V(-a, -a), V(a, -a)};
    for (unsigned k = 0; k < 4; ++k) {
      const std::uint64_t did = ids::daughter(pid, k);
      ASSERT_TRUE(idx.count(did));
      const std::size_t i = idx.at(did);
      EXPECT_EQ(ids::level_of(did), 1u);
      EXPECT_EQ(did & ids::kOriginMask<>, pid & ids::kOriginMask<>);
      EXPECT_EQ(after.level[i], 1);
      EXPECT_EQ(after.m[i], 0.25 * base.m[n]);
      EXPECT_EQ(after.h[i], 0.7 * base.h[n]);
      EXPECT_EQ(after.v[i], base.v[n]);
      EXPECT_EQ(after.a[i], base.a[n]);
      EXPECT_EQ(after.drho[i], base.drho[n]);
      EXPECT_EQ(after.vh[i], base.v[n]);
      EXPECT_EQ(after.rhoh[i], after.rho[i]);
      EXPECT_EQ(after.p[i], eos().pressure(after.rho[i]));
      EXPECT_EQ(after.kind[i], static_cast<std::uint8_t>(sph::Kind::Fluid));
      EXPECT_LE((after.x[i] - (base.x[n] + expect_off[k])).cwiseAbs().maxCoeff(), 1e-15);
      // Density: a convex combination of neighbour densities, near the parent's.
      EXPECT_NEAR(after.rho[i], base.rho[n], 0.02 * base.rho[n]);
    }
    ++checked;
  }
  EXPECT_GT(checked, 40u);
  // The non-split particles are unchanged and keep their order.
  std::size_t prev = 0;
  bool first = true;
  for (std::size_t i = 0; i < after.n_owned; ++i) {
    if (after.level[i] != 0) continue;
    const std::size_t j = bmap.at(after.id[i]);
    if (!first) {
      EXPECT_GT(j, prev);
    }
    prev = j;
    first = false;
    EXPECT_EQ(after.x[i], base.x[j]);
    EXPECT_EQ(after.rho[i], base.rho[j]);
  }
  // Deterministic: a second call gives bitwise the same particle set.
  const PS again = split_copy(base, parents, p, w);
  ASSERT_EQ(again.n_owned, after.n_owned);
  for (std::size_t i = 0; i < after.n_owned; ++i) {
    EXPECT_EQ(again.id[i], after.id[i]);
    EXPECT_EQ(again.x[i], after.x[i]);
    EXPECT_EQ(again.rho[i], after.rho[i]);
  }
}

TEST(Refine, CspmReproducesUniformDensity) {
  for (double rho : {1000.0, 1012.345678}) {
    PS base = fluid(4, 0.0);
    for (std::size_t i = 0; i < base.n_owned; ++i) {
      base.rho[i] = rho;
      base.p[i] = eos().pressure(rho);
    }
    const auto w = tank();
    PS ps = base;
    sph::CellList<2> cells;
    prepare(ps, cells, w);
    for (std::size_t k = ps.n_local(); k < ps.size(); ++k) ps.rho[k] = rho;  // uniform ghosts too
    std::vector<std::uint32_t> parents(base.n_owned);
    for (std::uint32_t i = 0; i < parents.size(); ++i) parents[i] = i;
    const auto st = rf::split(ps, cells, parents, params(rf::Pattern::RandomRotation), w, eos());
    EXPECT_GT(st.split, 100u);
    double worst = 0;
    for (std::size_t i = 0; i < ps.n_owned; ++i) {
      if (ps.level[i] == 0) continue;
      worst = std::max(worst, std::abs(ps.rho[i] - rho) / rho);
    }
    EXPECT_LE(worst, 1e-14);
    std::printf("  uniform rho = %.6f: worst relative error %.1e\n", rho, worst);
  }
}

TEST(Refine, LinearDensityExactAtTheFreeSurface) {
  // A density linear in depth, rho = rho0 (1 + 0.01 (0.6 - y)/0.6), and the
  // top row split (the free surface at y = 0.6; the side walls and the floor
  // more than a support away, so no ghost enters). refinement.density:
  // linear reproduces the field at every daughter to round-off (terms of
  // ~rho0, a 2x2 solve: ~1e-14 relative; 1e-12 leaves a margin); the
  // Shepard estimate, a weighted mean over a support cut by the surface, is
  // the field at the weights' centroid, deeper than the daughter: biased
  // high by ~0.01 rho0 * (0.5 dx)/0.6 ~ 4e-4 relative at the top daughters.
  PS base = fluid(7, 0.0);
  const double rho0 = eos().rho0;
  auto field = [&](const V& x) { return rho0 * (1 + 0.01 * (0.6 - x[1]) / 0.6); };
  for (std::size_t i = 0; i < base.n_owned; ++i) {
    base.rho[i] = field(base.x[i]);
    base.p[i] = eos().pressure(base.rho[i]);
  }
  std::vector<std::uint32_t> parents;
  for (std::uint32_t i = 0; i < base.n_owned; ++i)
    if (base.x[i][1] > 0.55 && base.x[i][0] > 0.3 && base.x[i][0] < 0.7) parents.push_back(i);
  ASSERT_EQ(parents.size(), 8u);
  const auto w = tank();
  for (const bool linear : {true, false}) {
    rf::Params p = params();
    p.linear_density = linear;
    const PS ps = split_copy(base, parents, p, w);
    double worst = 0, top = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < ps.n_owned; ++i) {
      if (ps.level[i] == 0) continue;
      ++n;
      const double e = std::abs(ps.rho[i] - field(ps.x[i])) / rho0;
      worst = std::max(worst, e);
      if (ps.x[i][1] > 0.58) top = std::max(top, e);
    }
    EXPECT_EQ(n, 32u);
    if (linear)
      EXPECT_LE(worst, 1e-12);
    else
      EXPECT_GT(top, 1e-4);
    std::printf("  %s: worst relative error at the daughters %.1e (top row %.1e)\n",
                linear ? "linear" : "shepard", worst, top);
  }
}

TEST(Refine, CspmMatchesBruteForceAtEveryCellSize) {
  // Against a sum over every entry: the ball query misses no neighbour of a
  // rotated daughter, with cells of half, one and two h_max.
  const PS base = fluid(5, 0.03);
  const auto w = tank();
  const rf::Params p = params(rf::Pattern::RandomRotation);
  const double hm = h_max_of(base);
  for (const double cell : {0.5 * hm, hm, 2 * hm}) {
    PS pre = base;
    sph::CellList<2> cells;
    prepare(pre, cells, w, V(0, -9.81), cell);
    PS ps = pre;
    std::vector<std::uint32_t> parents;
    for (std::uint32_t i = 0; i < base.n_owned; ++i) parents.push_back(i);
    rf::split(ps, cells, parents, p, w, eos());
    std::size_t n = 0;
    for (std::size_t i = 0; i < ps.n_owned; ++i) {
      if (ps.level[i] == 0) continue;
      double num = 0, den = 0;
      for (std::size_t j = 0; j < pre.size(); ++j) {
        const double r = (ps.x[i] - pre.x[j]).norm();
        const double W = sph::CubicSpline<2>::W(r, pre.h[j]);
        num += pre.m[j] * W;
        den += pre.m[j] / pre.rho[j] * W;
      }
      EXPECT_NEAR(ps.rho[i], num / den, 1e-14 * ps.rho[i]) << "daughter " << ps.id[i] << ", cell " << cell;
      ++n;
    }
    EXPECT_GT(n, 400u);
  }
}

TEST(Refine, DecompositionIndependent) {
  // The same particles with only x < 0.5 owned and the rest as halo copies
  // give bitwise the daughters of the all-owned run (cell-list order sums).
  const PS all = fluid(6, 0.03);
  const auto w = tank();
  const rf::Params p = params(rf::Pattern::RandomRotation);
  std::vector<std::uint32_t> parents;
  for (std::uint32_t i = 0; i < all.n_owned; ++i) parents.push_back(i);
  const PS ref = split_copy(all, parents, p, w);
  const auto ref_idx = by_id(ref);

  PS part;
  std::vector<std::uint32_t> own_parents;
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < all.n_owned; ++i)
      if ((all.x[i][0] < 0.5) == (pass == 0)) part.push_back_from(all, i);
  std::size_t n_left = 0;
  for (std::size_t i = 0; i < all.n_owned; ++i) n_left += all.x[i][0] < 0.5;
  part.n_owned = n_left;
  part.n_halo = all.n_owned - n_left;
  for (std::uint32_t i = 0; i < n_left; ++i) own_parents.push_back(i);
  const PS res = split_copy(part, own_parents, p, w);
  std::size_t compared = 0;
  for (std::size_t i = 0; i < res.n_owned; ++i) {
    if (res.level[i] == 0) continue;
    ASSERT_TRUE(ref_idx.count(res.id[i]));
    const std::size_t j = ref_idx.at(res.id[i]);
    EXPECT_EQ(res.x[i], ref.x[j]);
    EXPECT_EQ(res.rho[i], ref.rho[j]) << "daughter " << res.id[i];
    ++compared;
  }
  EXPECT_GT(compared, 300u);
}

TEST(Refine, RotatedPatternReproducibleAndOrderIndependent) {
  const PS base = fluid(7);
  const auto w = tank();
  const rf::Params p = params(rf::Pattern::RandomRotation);
  // Angles: a pure function of (seed, id), in [0, pi/2), varied.
  std::set<double> angles;
  for (std::uint64_t id = 0; id < 1000; ++id) {
    const double t = rf::rotation_angle(p, id);
    EXPECT_GE(t, 0.0);
    EXPECT_LT(t, 0.5 * std::numbers::pi);
    EXPECT_EQ(t, rf::rotation_angle(p, id));
    angles.insert(t);
  }
  EXPECT_EQ(angles.size(), 1000u);
  rf::Params p2 = p;
  p2.seed = p.seed + 1;
  EXPECT_NE(rf::rotation_angle(p, 42), rf::rotation_angle(p2, 42));
  EXPECT_EQ(rf::rotation_angle(params(rf::Pattern::Aligned), 42), 0.0);

  // Split every third particle; then the same ids from a reversed storage
  // order, and only a subset of them: every daughter bitwise the same.
  // (Some wall-layer parents are refused when their square is turned near
  // 45 degrees: the lowest corner comes within a (cos t + sin t) of the
  // parent's height, see WallRule.)
  const auto parents = interior_parents(base, 3);
  rf::SplitStats st;
  const PS ref = split_copy(base, parents, p, w, &st);
  std::printf("  rotated, every 3rd particle: %llu split, %llu refused by the wall rule\n",
              static_cast<unsigned long long>(st.split), static_cast<unsigned long long>(st.refused_wall));
  const auto ref_idx = by_id(ref);
  PS rev;
  for (std::size_t i = base.n_owned; i-- > 0;) rev.push_back_from(base, i);
  rev.n_owned = rev.size();
  std::set<std::uint64_t> want;
  for (std::size_t k = 0; k < parents.size(); k += 2)
    if (ref_idx.count(ids::daughter(base.id[parents[k]], 0))) want.insert(base.id[parents[k]]);
  EXPECT_GT(want.size(), 30u);
  std::vector<std::uint32_t> rp;
  for (std::uint32_t i = 0; i < rev.n_owned; ++i)
    if (want.count(rev.id[i])) rp.push_back(i);
  const PS res = split_copy(rev, rp, p, w);
  std::size_t compared = 0;
  for (std::size_t i = 0; i < res.n_owned; ++i) {
    if (res.level[i] == 0) continue;
    const std::size_t j = ref_idx.at(res.id[i]);
    EXPECT_EQ(res.x[i], ref.x[j]);
    EXPECT_EQ(res.rho[i], ref.rho[j]);
    ++compared;
  }
  EXPECT_EQ(compared, 4 * want.size());
  // Rotated squares: side eps d_ref, centred on the parent.
  const auto bmap = by_id(base);
  for (const auto id : want) {
    const V xn = base.x[bmap.at(id)];
    V c = V::Zero();
    for (unsigned k = 0; k < 4; ++k) c += ref.x[ref_idx.at(ids::daughter(id, k))];
    EXPECT_LE((0.25 * c - xn).norm(), 1e-15);
    const V d01 = ref.x[ref_idx.at(ids::daughter(id, 1))] - ref.x[ref_idx.at(ids::daughter(id, 0))];
    const V d02 = ref.x[ref_idx.at(ids::daughter(id, 2))] - ref.x[ref_idx.at(ids::daughter(id, 0))];
    EXPECT_NEAR(d01.norm(), p.epsilon * kDx, 1e-15);
    EXPECT_NEAR(d02.norm(), std::numbers::sqrt2 * p.epsilon * kDx, 1e-15);
  }
}

TEST(Refine, MaxLevelRespected) {
  PS ps = fluid(8);
  const auto w = tank();
  rf::Params p = params();
  p.criterion = rf::Criterion::Zone;
  p.zones = {rf::Zone{{0.3, 0.2}, {0.7, 0.45}}};
  p.max_level = 2;
  std::vector<int> waves;
  for (int wave = 0; wave < 4; ++wave) {
    const auto cand = rf::select_candidates(ps, p);
    for (const auto i : cand) EXPECT_LT(ps.level[i], 2);
    waves.push_back(static_cast<int>(cand.size()));
    ps = split_copy(ps, cand, p, w);
  }
  EXPECT_GT(waves[0], 0);
  EXPECT_GT(waves[1], waves[0]);
  EXPECT_EQ(waves[2], 0);
  EXPECT_EQ(waves[3], 0);
  int max_level = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) max_level = std::max(max_level, static_cast<int>(ps.level[i]));
  EXPECT_EQ(max_level, 2);
  // Splitting a particle at max_level is a caller error.
  std::uint32_t top = 0;
  while (ps.level[top] != 2) ++top;
  sph::CellList<2> cells;
  PS q = ps;
  prepare(q, cells, w);
  EXPECT_THROW(rf::split(q, cells, {top}, p, w, eos()), std::invalid_argument);
  EXPECT_THROW(rf::split(q, cells, {3, 1}, p, w, eos()), std::invalid_argument);
  EXPECT_THROW(rf::split(q, cells, {static_cast<std::uint32_t>(q.n_owned)}, p, w, eos()),
               std::invalid_argument);
}

TEST(Refine, CriteriaSelectExactly) {
  PS ps = fluid(9);
  ps.level[10] = 1;  // at max_level below: never selected
  rf::Params p = params();
  p.max_level = 1;
  p.criterion = rf::Criterion::Zone;
  p.zones = {rf::Zone{{0.1, 0.1}, {0.31, 0.26}}, rf::Zone{{0.62, 0.0}, {0.9, 0.12}}};
  const auto z = rf::select_candidates(ps, p);
  std::vector<std::uint32_t> want;
  for (std::uint32_t i = 0; i < ps.n_owned; ++i) {
    if (ps.level[i] >= 1) continue;
    bool in = false;
    for (const auto& b : p.zones)
      in = in || (ps.x[i][0] >= b.lower[0] && ps.x[i][0] <= b.upper[0] && ps.x[i][1] >= b.lower[1] &&
                  ps.x[i][1] <= b.upper[1]);
    if (in) want.push_back(i);
  }
  EXPECT_EQ(z, want);
  EXPECT_EQ(z.size(), 4u * 3u + 6u * 2u);  // 4 x 3 and 6 x 2 lattice points in the boxes
  p.criterion = rf::Criterion::Velocity;
  const auto v = rf::select_candidates(ps, p);
  want.clear();
  for (std::uint32_t i = 0; i < ps.n_owned; ++i)
    if (ps.level[i] < 1 && ps.v[i].norm() > 3.0) want.push_back(i);
  EXPECT_EQ(v, want);
  EXPECT_GT(v.size(), 10u);
  EXPECT_TRUE(std::is_sorted(v.begin(), v.end()));
}

TEST(Refine, WallRule) {
  // Wall-adjacent lattice particles (dx/2 from a wall) split for both paper
  // settings; a particle pushed closer than a + clearance is refused and kept.
  const auto w = tank();
  for (double eps : {0.5, 0.55}) {
    PS base = fluid(10);
    rf::Params p = params(rf::Pattern::Aligned, eps, eps == 0.5 ? 0.5 : 0.7);
    const double a = 0.5 * eps * kDx, clear = p.wall_clearance * 0.5 * kDx;
    const std::uint32_t floor_p = 5 * 12 + 0, corner = 0, left = 0 * 12 + 6;
    const std::uint32_t squeezed = 8 * 12 + 0, squeezed_rot = 11 * 12 + 0;
    base.x[squeezed][1] = a + 0.9 * clear;      // daughters at 0.9 clearance from the floor
    base.x[squeezed_rot][1] = a + 1.1 * clear;  // aligned: allowed; rotated: may be refused
    rf::SplitStats st;
    const PS after =
        split_copy(base, {corner, left, floor_p, squeezed, squeezed_rot}, p, w, &st, V(0, -9.81));
    EXPECT_EQ(st.split, 4u) << "eps " << eps;
    EXPECT_EQ(st.refused_wall, 1u) << "eps " << eps;
    const auto idx = by_id(after);
    EXPECT_TRUE(idx.count(base.id[squeezed]));
    EXPECT_FALSE(idx.count(base.id[floor_p]));
    for (std::size_t i = 0; i < after.n_owned; ++i)
      if (after.level[i] == 1) {
        for (int d = 0; d < 2; ++d)
          for (int s = 0; s < 2; ++s) EXPECT_GE(w.distance(after.x[i], d, s), clear);
      }
    expect_conserved(base, after, V(0.5, 0.5), "wall rule");
    // Rotated: the refused set is exactly those with a daughter too close.
    p.pattern = rf::Pattern::RandomRotation;
    const PS rot = split_copy(base, {floor_p, squeezed, squeezed_rot}, p, w, &st);
    EXPECT_EQ(st.split + st.refused_wall, 3u);
    for (const std::uint32_t n : {floor_p, squeezed, squeezed_rot}) {
      const double t = rf::rotation_angle(p, base.id[n]);
      const double reach = a * (std::abs(std::cos(t)) + std::abs(std::sin(t)));  // lowest corner
      const bool refuse = base.x[n][1] - reach < clear;
      EXPECT_EQ(by_id(rot).count(base.id[n]) == 1, refuse) << "eps " << eps << " id " << base.id[n];
    }
  }
  // Open sides impose nothing; periodic axes wrap daughters into the box.
  PS base = fluid(11);
  const std::uint32_t at_left = 0 * 12 + 6, at_right = 19 * 12 + 6;
  base.x[at_left][0] = 0.5 * kDx * 0.3;
  base.x[at_right][0] = 1 - 0.5 * kDx * 0.3;
  for (auto type : {sph::BoundaryType::Open, sph::BoundaryType::Periodic}) {
    const auto wo = tank(type);
    rf::SplitStats st;
    const PS after = split_copy(base, {at_left, at_right}, params(), wo, &st);
    EXPECT_EQ(st.split, 2u);
    int outside = 0;
    for (std::size_t i = 0; i < after.n_owned; ++i) outside += after.x[i][0] < 0 || after.x[i][0] >= 1;
    EXPECT_EQ(outside, type == sph::BoundaryType::Open ? 4 : 0);
  }
}

TEST(Refine, MakeParams) {
  const sph::CaseConfig c = sph::parse_case(R"(name: t
tank: {lower: [0, 0], upper: [8, 8]}
gravity: [0, -9.81]
resolution: {dx: 0.833334}
time: {end: 1}
blocks: [{shape: rectangle, lower: [0, 0], upper: [4, 2]}]
refinement: {criterion: zone, pattern: random_rotation, max_level: 2, zones: [{lower: [0, 0], upper: [1, 1]}]}
)",
                                            "case.yaml", {});
  const auto p = rf::make_params(c);
  EXPECT_EQ(p.criterion, rf::Criterion::Zone);
  EXPECT_EQ(p.pattern, rf::Pattern::RandomRotation);
  EXPECT_EQ(p.max_level, 2);
  EXPECT_EQ(p.d_ref0, 0.833334);
  EXPECT_EQ(p.d_ref(2), 0.833334 / 4);
  EXPECT_EQ(p.epsilon, 0.55);
  EXPECT_EQ(p.alpha, 0.7);
  EXPECT_DOUBLE_EQ(rf::halo_margin(p), std::numbers::sqrt2 * 0.5 * 0.55 * 0.833334);
}
