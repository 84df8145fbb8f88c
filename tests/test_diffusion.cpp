// Density diffusion (delta-SPH, src/physics.hpp) and the wall repulsion:
// - every model's diffusive flux is antisymmetric, so sum_i V_i D_i = 0 to
//   round-off (the diffusion moves density, it creates none), also with mixed
//   smoothing lengths (daughters) and with wall ghosts left out of the sum;
// - it smooths: sum_i V_i (rho_i - mean) D_i < 0 for a noisy field;
// - Fourtakas' form leaves a hydrostatic column next to the floor's mirror
//   ghosts nearly in equilibrium (|D| 12 times below Molteni's), Antuono's
//   renormalised gradient (the ghosts' gradients mirrored) 2 times below;
// - the repulsion is zero on a lattice whose first layer sits at d/2 and
//   pushes a particle that comes closer than r0 = distance * d;
// - particle shifting: none on a regular lattice or at the free surface, a
//   displaced particle is shifted back; its tensile term
//   (particle_shifting.tensile) against a brute-force sum.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "src/boundary.hpp"
#include "src/cell_list.hpp"
#include "src/physics.hpp"
#include "tests/pair_eval.hpp"
#include "tests/test_eos.hpp"

namespace {
using V = sph::Vec<2>;
using PS = sph::ParticleSet<2>;
constexpr double kDx = 0.02, kHOverDx = 1.3;

sph::TaitEos eos() { return sph::testing::water_eos(20); }

/// A 20 x 20 lattice; with `mixed`, its right half is made of 4 daughters per
/// particle (m/4, h * 0.7, the paper's split) so that sizes mix. Densities
/// hydrostatic under g (if `hydro`) plus `noise` relative.
PS lattice(bool mixed, double noise, bool hydro, const V& g, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto e = eos();
  PS ps;
  const int n = 20;
  const double H = n * kDx;
  auto add = [&](const V& x, double m, double h, std::uint8_t level) {
    const std::size_t k = ps.size();
    ps.resize(k + 1);
    ps.x[k] = x;
    ps.id[k] = k * 7919 % 100003;
    const double p = hydro ? e.hydrostatic_pressure(-e.rho0 * g[1] * (H - x[1])) : 0.0;
    ps.rho[k] = e.density(p) * (1 + noise * u(rng));
    ps.p[k] = e.pressure(ps.rho[k]);
    ps.m[k] = m;
    ps.h[k] = h;
    ps.level[k] = level;
    ps.kind[k] = static_cast<std::uint8_t>(sph::Kind::Fluid);
    ps.v[k] = V::Zero();
  };
  const double m0 = e.rho0 * kDx * kDx;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const V c((i + 0.5) * kDx, (j + 0.5) * kDx);
      if (mixed && i >= n / 2) {
        for (int s = 0; s < 4; ++s) {
          const V o(((s & 1) ? 0.5 : -0.5) * 0.55 * kDx, ((s & 2) ? 0.5 : -0.5) * 0.55 * kDx);
          add(c + o, m0 / 4, 0.7 * kHOverDx * kDx, 1);
        }
      } else {
        add(c, m0, kHOverDx * kDx, 0);
      }
    }
  ps.n_owned = ps.size();
  return ps;
}

/// D_i of every owned particle: drho with the model minus drho without.
std::vector<double> diffusion(PS ps, sph::Diffusion model, const sph::Walls<2>* walls, const V& g) {
  const auto e = eos();
  const double range = 2 * kHOverDx * kDx;
  if (walls) sph::add_wall_ghosts(ps, *walls, range, e, g);
  sph::CellList<2> cells;
  cells.build(ps.x, ps.id, ps.h, ps.size(), V(-0.5, -0.5), 0.5 * range);
  sph::PhysicsParams phys;
  sph::PairLoop<2> loop(phys);
  sph::testing::evaluate(loop, ps, cells, e, g);
  const std::vector<double> base(ps.drho.begin(), ps.drho.begin() + static_cast<long>(ps.n_owned));
  phys.diffusion = {model, 0.1};
  loop.configure(phys);
  sph::testing::evaluate(loop, ps, cells, e, g, [&] {
    // No halo here: only the ghosts need the owned particles' gradients.
    if (walls) {
      ps.resize(ps.n_local());
      sph::add_wall_ghosts(ps, *walls, range, e, g, true);
    }
  });
  std::vector<double> d(ps.n_owned);
  for (std::size_t i = 0; i < ps.n_owned; ++i) d[i] = ps.drho[i] - base[i];
  return d;
}

const sph::Diffusion kModels[] = {sph::Diffusion::Molteni, sph::Diffusion::Fourtakas,
                                  sph::Diffusion::Antuono};

TEST(Diffusion, ConservesAndSmooths) {
  for (bool mixed : {false, true})
    for (auto model : kModels) {
      const V g(0, -9.81);
      const PS ps = lattice(mixed, 1e-3, true, g, 7);
      const auto d = diffusion(ps, model, nullptr, g);
      double sum = 0, abs_sum = 0, mean = 0, vol = 0, smooth = 0;
      for (std::size_t i = 0; i < ps.n_owned; ++i) {
        const double V_i = ps.m[i] / ps.rho[i];
        sum += V_i * d[i];
        abs_sum += V_i * std::abs(d[i]);
        mean += ps.m[i];
        vol += V_i;
      }
      mean /= vol;
      for (std::size_t i = 0; i < ps.n_owned; ++i) smooth += ps.m[i] / ps.rho[i] * (ps.rho[i] - mean) * d[i];
      EXPECT_GT(abs_sum, 0) << "model " << static_cast<int>(model);
      EXPECT_LT(std::abs(sum), 1e-12 * abs_sum) << "model " << static_cast<int>(model) << " mixed " << mixed;
      EXPECT_LT(smooth, 0) << "model " << static_cast<int>(model) << " mixed " << mixed;
    }
}

TEST(Diffusion, HydrostaticColumnAtTheFloor) {
  // A column at rest on a no-slip floor with side walls, no noise: the
  // hydrostatic density gradient must not diffuse (Fourtakas, Antuono), while
  // Molteni's form diffuses it where the kernel is truncated (free surface).
  const V g(0, -9.81);
  sph::Walls<2> w;
  w.lower = V(0, 0);
  w.upper = V(20 * kDx, 1.0);
  w.type[0] = {sph::BoundaryType::NoSlip, sph::BoundaryType::NoSlip};
  w.type[1] = {sph::BoundaryType::NoSlip, sph::BoundaryType::Open};
  const PS ps = lattice(false, 0.0, true, g, 1);
  double dmax[3] = {0, 0, 0};
  for (int m = 0; m < 3; ++m) {
    const auto d = diffusion(ps, kModels[m], &w, g);
    for (std::size_t i = 0; i < ps.n_owned; ++i)
      if (20 * kDx - ps.x[i][1] > 3 * kDx)
        dmax[m] = std::max(dmax[m], std::abs(d[i]));  // below the surface layers
  }
  // Measured (largest |D| in kg/m^3/s, all at the floor row): Molteni 0.22, Fourtakas 0.018 (its
  // hydrostatic part, with the local density, cancels the first-order difference; what is left is the
  // second-order remainder), Antuono 0.10 (the renormalised gradient removes the first-order part, not
  // the curvature of the compressible hydrostatic profile). Bounds: half the measured ratios.
  EXPECT_GT(dmax[0], 0.0);
  EXPECT_LT(dmax[1], dmax[0] / 6) << "Fourtakas " << dmax[1] << " Molteni " << dmax[0];
  EXPECT_LT(dmax[2], dmax[0] / 1.1) << "Antuono " << dmax[2] << " Molteni " << dmax[0];
  std::printf(
      "hydrostatic column, max |D| below the surface layers: molteni %.3g, fourtakas %.3g, antuono %.3g\n",
      dmax[0], dmax[1], dmax[2]);
}

TEST(WallRepulsion, ZeroOnTheLatticeAndRepelsCloser) {
  const V g(0, -9.81);
  PS ps = lattice(false, 0.0, true, g, 1);
  sph::Walls<2> w;
  w.lower = V(0, 0);
  w.upper = V(20 * kDx, 1.0);
  w.type[0] = {sph::BoundaryType::NoSlip, sph::BoundaryType::NoSlip};
  w.type[1] = {sph::BoundaryType::NoSlip, sph::BoundaryType::Open};
  const auto e = eos();
  auto accel = [&](PS s, bool repel) {
    const double range = 2 * kHOverDx * kDx;
    sph::add_wall_ghosts(s, w, range, e, g);
    sph::CellList<2> cells;
    cells.build(s.x, s.id, s.h, s.size(), V(-0.5, -0.5), 0.5 * range);
    sph::PhysicsParams phys;
    phys.viscosity.alpha = 0.1;
    phys.h_over_dx = kHOverDx;
    if (repel)
      phys.repulsion = {true, 0.25, 2 * 9.81 * 0.4, {{0, 0.0, 1.0}, {0, 20 * kDx, -1.0}, {1, 0.0, 1.0}}};
    sph::PairLoop<2> loop(phys);
    sph::testing::evaluate(loop, s, cells, e, g);
    return std::vector<V>(s.a.begin(), s.a.begin() + static_cast<long>(s.n_owned));
  };
  const auto a0 = accel(ps, false), a1 = accel(ps, true);
  for (std::size_t i = 0; i < ps.n_owned; ++i) EXPECT_EQ(a0[i], a1[i]) << "particle " << i;
  // One bottom particle moved to y = 0.1 d: pushed up by D((r0/y)^4 - (r0/y)^2)/y.
  std::size_t k = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    if (ps.x[i][1] < kDx && std::abs(ps.x[i][0] - 10.5 * kDx) < 1e-9) k = i;
  ps.x[k][1] = 0.1 * kDx;
  const auto b0 = accel(ps, false), b1 = accel(ps, true);
  const double r0 = 0.25 * kDx, y = 0.1 * kDx, q2 = (r0 / y) * (r0 / y);
  EXPECT_NEAR(b1[k][1] - b0[k][1], 2 * 9.81 * 0.4 * (q2 * q2 - q2) / y, 1e-9 * std::abs(b1[k][1]));
  EXPECT_EQ(b1[k][0], b0[k][0]);
}
}  // namespace

namespace {
// Particle shifting: zero on a regular lattice with full support (the sum
// of the gradients cancels by symmetry, to round-off), zero at the free
// surface (the support is not full), and a particle pushed off its lattice
// site is shifted back towards it.
TEST(ParticleShifting, LatticeAndPerturbation) {
  const V g(0, 0);
  PS ps = lattice(false, 0.0, false, g, 1);
  const auto e = eos();
  auto shifts = [&](PS s) {
    const double range = 2 * kHOverDx * kDx;
    sph::CellList<2> cells;
    cells.build(s.x, s.id, s.h, s.size(), V(-0.5, -0.5), 0.5 * range);
    sph::PhysicsParams phys;
    phys.viscosity.alpha = 0.1;
    phys.shifting = {true, 0.02};
    phys.shifting.tensile = 0.2;
    phys.h_over_dx = kHOverDx;
    sph::PairLoop<2> loop(phys);
    sph::testing::evaluate(loop, s, cells, e, g);
    return std::vector<V>(s.shift.begin(), s.shift.begin() + static_cast<long>(s.n_owned));
  };
  const auto s0 = shifts(ps);
  std::size_t inner = 0, k = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const bool deep =
        ps.x[i][0] > 4 * kDx && ps.x[i][0] < 16 * kDx && ps.x[i][1] > 4 * kDx && ps.x[i][1] < 16 * kDx;
    const bool edge = ps.x[i][0] < kDx || ps.x[i][1] < kDx;
    if (deep) {
      EXPECT_LT(s0[i].norm(), 1e-12 * kDx) << "particle " << i;
      ++inner;
    }
    if (edge) {
      EXPECT_EQ(s0[i].norm(), 0.0) << "edge particle " << i;  // no full support: not shifted
    }
    if (std::abs(ps.x[i][0] - 10.5 * kDx) < 1e-9 && std::abs(ps.x[i][1] - 10.5 * kDx) < 1e-9) k = i;
  }
  EXPECT_GT(inner, 100u);
  const V off(0.2 * kDx, 0.1 * kDx);
  ps.x[k] += off;
  const auto s1 = shifts(ps);
  EXPECT_LT(s1[k].dot(off), 0.0);                               // back towards its site
  EXPECT_LE(s1[k].norm(), 0.1 * kHOverDx * kDx * (1 + 1e-12));  // the cap, 0.1 h
}
}  // namespace

namespace {
std::vector<V> shifts_of(PS s, const sph::PhysicsParams& phys) {
  const double range = 2 * kHOverDx * kDx;
  sph::CellList<2> cells;
  cells.build(s.x, s.id, s.h, s.size(), V(-0.5, -0.5), 0.5 * range);
  sph::PairLoop<2> loop(phys);
  sph::testing::evaluate(loop, s, cells, eos(), V(0, 0));
  return std::vector<V>(s.shift.begin(), s.shift.begin() + static_cast<long>(s.n_owned));
}

sph::PhysicsParams shifting_params() {
  sph::PhysicsParams phys;
  phys.viscosity.alpha = 0.1;
  phys.shifting = {true, 0.02};
  phys.shifting.tensile = 0.2;
  phys.h_over_dx = kHOverDx;
  return phys;
}

// particle_shifting.free_surface: tangential. A particle of the bottom edge
// of the lattice (a free surface: no walls here), moved along the edge by
// 0.2 dx, is not shifted at all without it (no full support) and shifted
// back along the edge with it: towards its site in x and perpendicular to
// the normal n = -grad C/|grad C|, grad C = sum_j V_j grad W(x_kj, h_j)
// (brute force here; to round-off of the terms, ~1e-16 of |grad C|).
TEST(ParticleShifting, FreeSurfaceTangential) {
  PS ps = lattice(false, 0.0, false, V(0, 0), 1);
  std::size_t k = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    if (std::abs(ps.x[i][0] - 10.5 * kDx) < 1e-9 && std::abs(ps.x[i][1] - 0.5 * kDx) < 1e-9) k = i;
  ps.x[k][0] += 0.2 * kDx;
  sph::PhysicsParams phys = shifting_params();
  EXPECT_EQ(shifts_of(ps, phys)[k].norm(), 0.0);
  phys.shifting.free_surface = sph::ShiftSurface::Tangential;
  const V dr = shifts_of(ps, phys)[k];
  EXPECT_LT(dr[0], -1e-6 * kDx);
  V gradC = V::Zero();
  for (std::size_t j = 0; j < ps.size(); ++j) {
    const V d = ps.x[k] - ps.x[j];
    const double r = d.norm();
    if (j != k && r < 2 * ps.h[j]) gradC += (sph::CubicSpline<2>::F(r, ps.h[j]) * ps.m[j] / ps.rho[j]) * d;
  }
  const V n = -gradC.normalized();
  EXPECT_LE(std::abs(dr.dot(n)), 1e-12 * dr.norm());
  std::printf("  edge particle moved by 0.2 dx along the edge: dr = (%.3g, %.3g) dx\n", dr[0] / kDx,
              dr[1] / kDx);
}

// particle_shifting.interface: a particle with a neighbour of another h in
// its shifting sum (the refined half of the lattice meets the parents at
// x = 10 dx) is shifted by the factor times its full shift, to the bit
// (a product by 0.5); every other particle exactly as with factor 1.
TEST(ParticleShifting, InterfaceFactor) {
  const PS ps = lattice(true, 0.0, false, V(0, 0), 1);
  sph::PhysicsParams phys = shifting_params();
  const auto full = shifts_of(ps, phys);
  phys.shifting.interface = 0.5;
  const auto half = shifts_of(ps, phys);
  std::size_t at_interface = 0, shifted_elsewhere = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    bool other_h = false;
    for (std::size_t j = 0; j < ps.size(); ++j)
      if (j != i && ps.h[j] != ps.h[i] && (ps.x[j] - ps.x[i]).norm() < 2 * ps.h[j]) other_h = true;
    if (other_h) {
      EXPECT_EQ(half[i], 0.5 * full[i]) << "particle " << i;
      at_interface += full[i].norm() > 0;
    } else {
      EXPECT_EQ(half[i], full[i]) << "particle " << i;
      shifted_elsewhere += full[i].norm() > 0;
    }
  }
  EXPECT_GT(at_interface, 20u);
  EXPECT_GT(shifted_elsewhere, 20u);
}
}  // namespace

namespace {
// particle_shifting.tensile: on a jittered lattice of mixed sizes, every
// shift with a full support is the brute-force -A (2 h_i)^2 sum_j (1 + R
// (W(r_ij, h_j)/W(d_j, h_j))^4) grad_i W(x_ij, h_j) V_j (d_j = h_j/(h/dx)),
// for R = 0 (the plain concentration gradient) and R = 0.5, and R changes it.
// Tolerance: the two sums add the same terms in another order, so they agree
// to a few eps times the sum of |terms| (the tolerance of test_pair_loop,
// 1e-12 of it); R = 0.5 moves the shifts of this lattice by percents.
TEST(ParticleShifting, TensileTermAgainstBruteForce) {
  PS ps = lattice(true, 0.0, false, V(0, 0), 1);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.x[i] += 0.05 * kDx * V(u(rng), u(rng));
  using K = sph::CubicSpline<2>;
  const double A = 0.002;  // small enough that no shift reaches the cap 0.1 h
  std::vector<V> dr[2];
  double worst = 0, changed = 0;
  std::size_t checked = 0;
  for (int run = 0; run < 2; ++run) {
    const double R = run == 0 ? 0.0 : 0.5;
    sph::PhysicsParams phys = shifting_params();
    phys.shifting.coefficient = A;
    phys.shifting.tensile = R;
    dr[run] = shifts_of(ps, phys);
    for (std::size_t i = 0; i < ps.n_owned; ++i) {
      double shep = K::W(0.0, ps.h[i]) * ps.m[i] / ps.rho[i];
      V sum = V::Zero(), sum_abs = V::Zero();
      for (std::size_t j = 0; j < ps.size(); ++j) {
        const V d = ps.x[i] - ps.x[j];
        const double r = d.norm(), hj = ps.h[j], Vj = ps.m[j] / ps.rho[j];
        if (j == i || r >= 2 * hj) continue;
        shep += K::W(r, hj) * Vj;
        const double t = K::W(r, hj) / K::W(hj / kHOverDx, hj);
        const V term = (1 + R * std::pow(t, 4)) * K::F(r, hj) * Vj * d;
        sum += term;
        sum_abs += term.cwiseAbs();
      }
      if (shep < sph::pair::kFullSupport) continue;
      const double s = A * 4 * ps.h[i] * ps.h[i];
      ASSERT_LT((s * sum).norm(), 0.1 * ps.h[i]) << "particle " << i << " reaches the cap";
      for (int d = 0; d < 2; ++d)
        worst = std::max(worst, std::abs(dr[run][i][d] + s * sum[d]) / (s * sum_abs[d] + 1e-300));
      checked += run;
    }
  }
  double largest = 0;  // the largest shift with R = 0
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    largest = std::max(largest, dr[0][i].norm());
    changed = std::max(changed, (dr[1][i] - dr[0][i]).norm());
  }
  changed /= largest;
  EXPECT_GT(checked, 200u);
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(changed, 0.01);
  std::printf(
      "  tensile term: worst %.1e of sum|terms| (%zu particles); R = 0.5 changes a shift by %.0f%% of the "
      "largest\n",
      worst, checked, 100 * changed);
}
}  // namespace
