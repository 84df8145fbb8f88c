// The pair loop (src/physics.hpp PairLoop::evaluate) against an O(N^2)
// reference written here from the equations of the physics.hpp header
// comment: every owned particle against every other entry (owned, halo copy,
// wall ghost), no cell list, no (cell, id) order, the kernel gradient from
// the cubic spline's formula, psi_ij as a vector, Antuono's renormalised
// gradient by a hand 2x2 inverse, for the owned and halo entries and (as
// add_wall_ghosts(..., true) does) mirrored for the ghosts.
//
// The scene: a jittered 12 x 10 lattice filling a box whose four sides are
// walls (left and bottom no-slip, right and top free-slip: all four corner
// kinds, no-slip x no-slip, no-slip x free-slip, free-slip x free-slip, and
// free-slip x no-slip), with mixed smoothing lengths (levels 0, 1, 2:
// h, 0.7 h, 0.49 h), random velocities and densities, the last entries
// marked as halo copies (neighbours, not evaluated), artificial viscosity
// (alpha and beta) and laminar viscosity on, and each density-diffusion model.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <unordered_map>
#include <vector>

#include "src/boundary.hpp"
#include "src/cell_list.hpp"
#include "src/physics.hpp"
#include "tests/pair_eval.hpp"
#include "tests/test_eos.hpp"

namespace {
using V = sph::Vec<2>;
using PS = sph::ParticleSet<2>;
constexpr double kDx = 0.02, kH0 = 1.3 * kDx;
constexpr int kNx = 12, kNy = 10;
constexpr std::size_t kHalo = 12;

sph::TaitEos eos() { return sph::testing::water_eos(20); }

sph::Walls<2> box() {
  sph::Walls<2> w;
  w.lower = V(0, 0);
  w.upper = V(kNx * kDx, kNy * kDx);
  w.type[0] = {sph::BoundaryType::NoSlip, sph::BoundaryType::FreeSlip};
  w.type[1] = {sph::BoundaryType::NoSlip, sph::BoundaryType::FreeSlip};
  return w;
}

PS scene(std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> lev(0, 2);
  const auto e = eos();
  PS ps;
  for (int i = 0; i < kNx; ++i)
    for (int j = 0; j < kNy; ++j) {
      const std::size_t k = ps.size();
      ps.resize(k + 1);
      ps.x[k] = V((i + 0.5 + 0.3 * u(rng)) * kDx, (j + 0.5 + 0.3 * u(rng)) * kDx);
      ps.v[k] = V(u(rng), u(rng));
      ps.id[k] = (k * 7919) % 100003;
      ps.level[k] = static_cast<std::uint8_t>(lev(rng));
      ps.h[k] = kH0 * std::pow(0.7, ps.level[k]);
      ps.m[k] = e.rho0 * kDx * kDx * std::pow(0.25, ps.level[k]);
      ps.rho[k] = e.rho0 * (1 + 0.01 * u(rng));
      ps.p[k] = e.pressure(ps.rho[k]);
      ps.kind[k] = static_cast<std::uint8_t>(sph::Kind::Fluid);
    }
  // The last entries play halo copies of another rank's particles.
  ps.n_owned = ps.size() - kHalo;
  ps.n_halo = kHalo;
  return ps;
}

// --- the reference ---------------------------------------------------------

/// grad_i W_ij = x_ij F(r, h) of the 2D cubic spline, from dW/dq.
/// The cubic spline's F = (dW/dr) / r in Dim dimensions, from its formula
/// (sigma_2 = 10/(7 pi), sigma_3 = 1/pi).
template <int Dim = 2>
double ref_F(double r, double h) {
  const double sigma = Dim == 2 ? 10.0 / (7.0 * std::numbers::pi) : 1.0 / std::numbers::pi;
  const double q = r / h, s = sigma / std::pow(h, Dim);
  double dWdq = 0;
  if (q < 1)
    dWdq = s * (-3.0 * q + 2.25 * q * q);
  else if (q < 2)
    dWdq = s * (-0.75 * (2 - q) * (2 - q));
  return dWdq / h / r;
}

/// Antuono's renormalised density gradient of every entry (owned, halo from
/// all entries present; ghosts mirrored from their particle, see
/// src/boundary.hpp: G_H + R (grad_j - G_H), G_H = rho_j g / c_j^2).
std::vector<V> ref_gradient(const PS& ps, const sph::TaitEos& e, const V& g) {
  const std::size_t n = ps.size();
  std::vector<V> grad(n, V::Zero());
  for (std::size_t i = 0; i < ps.n_local(); ++i) {
    double a00 = 0, a01 = 0, a11 = 0;
    V G = V::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const V xji = ps.x[j] - ps.x[i];
      const double r = xji.norm(), hij = 0.5 * (ps.h[i] + ps.h[j]);
      if (r >= 2 * hij) continue;
      const V gradW = -xji * ref_F(r, hij);
      const double Vj = ps.m[j] / ps.rho[j];
      a00 += xji[0] * gradW[0] * Vj;
      a01 += xji[0] * gradW[1] * Vj;  // symmetric: x_ji (x) x_ij F
      a11 += xji[1] * gradW[1] * Vj;
      G += (ps.rho[j] - ps.rho[i]) * Vj * gradW;
    }
    const double det = a00 * a11 - a01 * a01;
    if (det >= 0.25) grad[i] = V(a11 * G[0] - a01 * G[1], -a01 * G[0] + a00 * G[1]) / det;
  }
  std::unordered_map<std::uint64_t, std::size_t> index;
  for (std::size_t i = 0; i < ps.n_local(); ++i) index[ps.id[i]] = i;
  for (std::size_t k = ps.n_local(); k < n; ++k) {
    const std::size_t j = index.at(ps.id[k] & sph::ids::kRealMask);
    const unsigned code = static_cast<unsigned>(ps.id[k] >> sph::ids::kGhostShift);
    const double c = e.sound_speed(ps.rho[j]);
    const V gh = ps.rho[j] / (c * c) * g;
    V gr = grad[j] - gh;
    for (int d = 0; d < 2; ++d)
      if (code & (3u << (2 * d))) gr[d] = -gr[d];
    grad[k] = gr + gh;
  }
  return grad;
}

struct Ref {
  std::vector<V> a, a_abs;  ///< a_i and sum |terms| per component
  std::vector<double> drho, drho_abs;
};

Ref reference(const PS& ps, const sph::TaitEos& e, const sph::PhysicsParams& P, const V& g) {
  const std::size_t n = ps.size();
  const std::vector<V> grad =
      P.diffusion.model == sph::Diffusion::Antuono ? ref_gradient(ps, e, g) : std::vector<V>();
  Ref R;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    V a = g, aa = g.cwiseAbs();
    double dr = 0, dra = 0;
    const double rhoi = ps.rho[i], ci = e.sound_speed(rhoi);
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const V xij = ps.x[i] - ps.x[j];
      const double r = xij.norm(), hij = 0.5 * (ps.h[i] + ps.h[j]);
      if (r >= 2 * hij) continue;
      const bool ghost = j >= ps.n_local();
      const V gradW = xij * ref_F(r, hij);
      const double rhoj = ps.rho[j], cj = e.sound_speed(rhoj), mj = ps.m[j];
      // continuity
      const double tc = mj * (ps.v[i] - ps.v[j]).dot(gradW);
      dr += tc;
      dra += std::abs(tc);
      // density diffusion: delta c0 h_ij psi_ij . grad_i W_ij V_j
      if (P.diffusion.model != sph::Diffusion::None) {
        double drj = rhoj - rhoi;
        if (P.diffusion.model == sph::Diffusion::Fourtakas)
          drj -= 0.5 * (rhoi + rhoj) * g.dot(-xij) / (ci * cj);
        V psi = 2.0 * drj * (-xij) / (r * r);
        if (P.diffusion.model == sph::Diffusion::Antuono) psi -= grad[i] + grad[j];
        const double td = P.diffusion.delta * e.c0 * hij * psi.dot(gradW) * mj / rhoj;
        dr += td;
        dra += std::abs(td);
      }
      // momentum: pressure + artificial viscosity (with the ghost's viscous velocity)
      const V vvj = ghost ? ps.vvisc[j - ps.n_local()] : ps.v[j];
      const V vv = ps.v[i] - vvj;
      double Pi = 0;
      const double vx = vv.dot(xij);
      if (vx < 0) {
        const double mu = hij * vx / (r * r + 0.01 * hij * hij);
        Pi = (-P.viscosity.alpha * 0.5 * (ci + cj) * mu + P.viscosity.beta * mu * mu) / (0.5 * (rhoi + rhoj));
      }
      const V tp = -mj * (ps.p[i] / (rhoi * rhoi) + ps.p[j] / (rhoj * rhoj) + Pi) * gradW;
      // laminar: m_j (mu_i + mu_j) x_ij.grad_i W / (rho_i rho_j (r^2 + 0.01 h^2)) v_ij, mu = rho nu
      const V tl = mj * (P.laminar.nu * rhoi + P.laminar.nu * rhoj) * xij.dot(gradW) /
                   (rhoi * rhoj * (r * r + 0.01 * hij * hij)) * vv;
      a += tp + tl;
      aa += tp.cwiseAbs() + tl.cwiseAbs();
    }
    R.a.push_back(a);
    R.a_abs.push_back(aa);
    R.drho.push_back(dr);
    R.drho_abs.push_back(dra);
  }
  return R;
}

void check(sph::Diffusion model) {
  const auto e = eos();
  const auto walls = box();
  const V g(0, -9.81);
  PS ps = scene(2024 + static_cast<std::uint32_t>(model));
  const double range = 2 * kH0;  // 2 h_max
  sph::add_wall_ghosts(ps, walls, range, e, g);
  ASSERT_GT(ps.n_ghost(), 0u);
  sph::CellList<2> cells;
  cells.build(ps.x, ps.id, ps.h, ps.size(), V(-0.5, -0.5), 0.5 * range);
  sph::PhysicsParams phys;
  phys.viscosity = {0.1, 0.2};
  phys.laminar.nu = 1e-3;
  phys.diffusion = {model, 0.1};
  std::vector<V> halo_grad;
  if (model == sph::Diffusion::Antuono) halo_grad = ref_gradient(ps, e, g);
  sph::PairLoop<2> loop(phys);
  sph::testing::evaluate(loop, ps, cells, e, g, [&] {
    // What the halo refresh and the ghosts' mirroring do on a run: the halo
    // copies get their gradient from "their rank" (here the reference, over
    // the same entries), then the ghosts again, in the same order.
    for (std::size_t k = ps.n_owned; k < ps.n_local(); ++k) ps.grad_rho[k] = halo_grad[k];
    ps.resize(ps.n_local());
    sph::add_wall_ghosts(ps, walls, range, e, g, true);
  });
  const Ref R = reference(ps, e, phys, g);
  // Tolerance: both sides add the same terms, in a different order (cell
  // order vs index order) and with products grouped differently; each
  // rounding is <= 2^-53 relative, so two orders of a sum of N terms differ
  // by at most about 2 N eps sum|t|: N is below 100 neighbours here, and a
  // term's own products add a few eps more, so |diff| < 1e-13 sum|t|.
  // Measured: at most 7e-16 sum|t|. 1e-12 keeps a margin of 10 over the
  // bound while a missing, extra or wrong term (each some 1e-3..1e-1 of
  // sum|t|; g off by 1e-6 relative fails too) is far above it.
  constexpr double tol = 1e-12;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    for (int d = 0; d < 2; ++d)
      ASSERT_LE(std::abs(ps.a[i][d] - R.a[i][d]), tol * R.a_abs[i][d])
          << "a_" << d << " of particle " << i << " (id " << ps.id[i] << "): " << ps.a[i][d] << " vs "
          << R.a[i][d];
    ASSERT_LE(std::abs(ps.drho[i] - R.drho[i]), tol * R.drho_abs[i])
        << "drho of particle " << i << " (id " << ps.id[i] << "): " << ps.drho[i] << " vs " << R.drho[i];
  }
  if (model == sph::Diffusion::Antuono) {
    // The loop's own gradient of the owned particles, to the same standard.
    const auto G = ref_gradient(ps, e, g);
    for (std::size_t i = 0; i < ps.n_owned; ++i)
      ASSERT_LE((ps.grad_rho[i] - G[i]).norm(), 1e-10 * (1 + G[i].norm())) << "gradient of particle " << i;
  }
}

TEST(PairLoop, MatchesBruteForceWithoutDiffusion) { check(sph::Diffusion::None); }
TEST(PairLoop, MatchesBruteForceMolteni) { check(sph::Diffusion::Molteni); }
TEST(PairLoop, MatchesBruteForceFourtakas) { check(sph::Diffusion::Fourtakas); }
TEST(PairLoop, MatchesBruteForceAntuono) { check(sph::Diffusion::Antuono); }

/// The reference itself must see what it is meant to: ghosts of all four
/// corner kinds, all three levels, and pairs across levels.
TEST(PairLoop, SceneCoversCornersAndLevels) {
  PS ps = scene(2024);
  const auto e = eos();
  sph::add_wall_ghosts(ps, box(), 2 * kH0, e, V(0, -9.81));
  int corners = 0;
  for (std::size_t k = ps.n_local(); k < ps.size(); ++k) {
    const unsigned code = static_cast<unsigned>(ps.id[k] >> sph::ids::kGhostShift);
    if ((code & 3u) && (code & 12u)) ++corners;
  }
  EXPECT_GT(corners, 4);
  std::array<int, 3> per{};
  for (std::size_t i = 0; i < ps.n_owned; ++i) ++per[ps.level[i]];
  for (int c : per) EXPECT_GT(c, 10);
}

}  // namespace

// ---------------------------------------------------------------------------
// 3D: the loop that tests candidates against a copy of the positions in cell
// order (PairLoop<3>::kOrderedX) before it reads any field of j, against the
// O(N^2) sums of continuity and momentum (pressure and artificial viscosity)
// on a jittered 6 x 5 x 4 lattice in a box of walls (no-slip floor and left
// side, free-slip elsewhere) with levels 0, 1, 2 mixed and halo entries.
namespace {
using V3 = sph::Vec<3>;
using PS3 = sph::ParticleSet<3>;
}  // namespace

TEST(PairLoop, MatchesBruteForce3DMixedLevels) {
  constexpr int nx = 6, ny = 5, nz = 4;
  sph::Walls<3> walls;
  walls.lower = V3(0, 0, 0);
  walls.upper = V3(nx * kDx, ny * kDx, nz * kDx);
  for (int d = 0; d < 3; ++d) walls.type[d] = {sph::BoundaryType::FreeSlip, sph::BoundaryType::FreeSlip};
  walls.type[0][0] = sph::BoundaryType::NoSlip;
  walls.type[2][0] = sph::BoundaryType::NoSlip;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> lev(0, 2);
  const auto e = eos();
  PS3 ps;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const std::size_t q = ps.size();
        ps.resize(q + 1);
        ps.x[q] = V3((i + 0.5 + 0.3 * u(rng)) * kDx, (j + 0.5 + 0.3 * u(rng)) * kDx,
                     (k + 0.5 + 0.3 * u(rng)) * kDx);
        ps.v[q] = V3(u(rng), u(rng), u(rng));
        ps.id[q] = (q * 7919) % 100003;
        ps.level[q] = static_cast<std::uint8_t>(lev(rng));
        ps.h[q] = kH0 * std::pow(0.7, ps.level[q]);
        ps.m[q] = 1000 * kDx * kDx * kDx;
        ps.rho[q] = 1000 * (1 + 0.01 * u(rng));
        ps.p[q] = e.pressure(ps.rho[q]);
        ps.kind[q] = static_cast<std::uint8_t>(sph::Kind::Fluid);
      }
  ps.n_owned = ps.size() - 10;  // the last 10: halo copies (neighbours only)
  ps.n_halo = 10;
  const V3 g(0, 0, -9.81);
  const double range = 2 * kH0;
  sph::add_wall_ghosts(ps, walls, range, e, g);
  ASSERT_GT(ps.n_ghost(), 0u);
  sph::CellList<3> cells;
  cells.build(ps.x, ps.id, ps.h, ps.size(), V3(-0.5, -0.5, -0.5),
              sph::CellList<3>::default_cell_size(kH0 * 0.49, kH0));
  sph::PhysicsParams phys;
  phys.viscosity = {0.1, 0.2};
  sph::PairLoop<3> loop(phys);
  sph::testing::evaluate(loop, ps, cells, e, g);
  std::size_t mixed = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    V3 a = g, a_abs = V3::Zero();
    double dr = 0, dr_abs = 0;
    const double pri = ps.p[i] / (ps.rho[i] * ps.rho[i]), ci = e.sound_speed(ps.rho[i]);
    for (std::size_t j = 0; j < ps.size(); ++j) {
      if (j == i) continue;
      const V3 xij = ps.x[i] - ps.x[j];
      const double r = xij.norm(), hij = 0.5 * (ps.h[i] + ps.h[j]);
      if (r >= 2 * hij) continue;
      mixed += ps.h[j] != ps.h[i];
      const V3 gradW = xij * ref_F<3>(r, hij);
      const double mj = ps.m[j];
      const double tc = mj * (ps.v[i] - ps.v[j]).dot(gradW);
      dr += tc;
      dr_abs += std::abs(tc);
      const V3 vv = ps.v[i] - (j >= ps.n_local() ? ps.vvisc[j - ps.n_local()] : ps.v[j]);
      double Pi = 0;
      const double vx = vv.dot(xij);
      if (vx < 0) {
        const double mu = hij * vx / (r * r + 0.01 * hij * hij);
        Pi = (-phys.viscosity.alpha * 0.5 * (ci + e.sound_speed(ps.rho[j])) * mu +
              phys.viscosity.beta * mu * mu) /
             (0.5 * (ps.rho[i] + ps.rho[j]));
      }
      const V3 t = -mj * (pri + ps.p[j] / (ps.rho[j] * ps.rho[j]) + Pi) * gradW;
      a += t;
      a_abs += t.cwiseAbs();
    }
    // The tolerance of the 2D comparison above (two summation orders).
    constexpr double tol = 1e-12;
    for (int d = 0; d < 3; ++d)
      ASSERT_LE(std::abs(ps.a[i][d] - a[d]), tol * (a_abs[d] + std::abs(g[d]))) << "a_" << d << " of " << i;
    ASSERT_LE(std::abs(ps.drho[i] - dr), tol * dr_abs) << "drho of " << i;
  }
  EXPECT_GT(mixed, 100u) << "the scene should pair particles of different levels";
}

// --- the kernel-gradient correction (kernel_correction) ---------------------

namespace {

/// Parents on the lattice (i + 1/2) dx of the box, a strip of columns 4..7
/// split into daughters on the half-spacing lattice (h 0.7 h0, m/4), every
/// position jittered by up to 0.1 of its spacing; m = rho0 V, so that the
/// Shepard sum is ~1 everywhere behind the walls' ghosts.
PS refined_strip(std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const auto e = eos();
  PS ps;
  auto add = [&](const V& x, double d, double h, int level) {
    const std::size_t k = ps.size();
    ps.resize(k + 1);
    ps.x[k] = x + 0.1 * d * V(u(rng), u(rng));
    ps.v[k] = V::Zero();
    ps.id[k] = (k * 7919) % 100003;
    ps.level[k] = static_cast<std::uint8_t>(level);
    ps.h[k] = h;
    ps.m[k] = e.rho0 * d * d;
    ps.kind[k] = static_cast<std::uint8_t>(sph::Kind::Fluid);
  };
  for (int i = 0; i < kNx; ++i)
    for (int j = 0; j < kNy; ++j) {
      const V c((i + 0.5) * kDx, (j + 0.5) * kDx);
      if (i < 4 || i > 7) {
        add(c, kDx, kH0, 0);
      } else {
        for (int q = 0; q < 4; ++q)
          add(c + 0.25 * kDx * V(q & 1 ? 1 : -1, q & 2 ? 1 : -1), 0.5 * kDx, 0.7 * kH0, 1);
      }
    }
  ps.n_owned = ps.size();
  ps.n_halo = 0;
  return ps;
}

/// The pressure acceleration of every owned particle in p = p0 + G.x (every
/// entry, the ghosts too), v = 0 and g = 0: exactly -G/rho_i where corrected.
struct LinearPressure {
  std::vector<double> err;  ///< |a_i + G/rho_i| / (|G|/rho_i)
  std::vector<bool> corrected;
  std::vector<std::uint8_t> level;
};

const V kG(700.0, -9810.0);    // the pressure gradient [Pa/m]
constexpr double kP0 = 2.0e4;  // p at the origin: positive everywhere in the box

/// refined_strip(seed) behind the box's wall ghosts with p = kP0 + kG.x at
/// every entry, rho = rho(p), rhoh = rho; `cells` built on all entries.
/// open_top: the top side open (no ghosts), a free surface across the strip.
PS linear_pressure_scene(std::uint32_t seed, sph::CellList<2>& cells, bool open_top = false) {
  const auto e = eos();
  PS ps = refined_strip(seed);
  const double range = 2 * kH0;
  sph::Walls<2> walls = box();
  if (open_top) walls.type[1][1] = sph::BoundaryType::Open;
  sph::add_wall_ghosts(ps, walls, range, e, V(0, 0));
  for (std::size_t k = 0; k < ps.size(); ++k) {
    ps.p[k] = kP0 + kG.dot(ps.x[k]);
    ps.rho[k] = e.density(ps.p[k]);
    ps.rhoh[k] = ps.rho[k];
  }
  cells.build(ps.x, ps.id, ps.h, ps.size(), V(-0.5, -0.5), 0.5 * range);
  return ps;
}

LinearPressure linear_pressure(bool correction) {
  const auto e = eos();
  const V G = kG;
  sph::CellList<2> cells;
  PS ps = linear_pressure_scene(77, cells);
  sph::PhysicsParams phys;
  phys.viscosity.alpha = 0.1;  // zero at rest: v = 0
  phys.correction.enabled = correction;
  sph::PairLoop<2> loop(phys);
  sph::testing::evaluate(loop, ps, cells, e, V::Zero());
  LinearPressure out;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const V exact = -G / ps.rho[i];
    out.err.push_back((ps.a[i] - exact).norm() / exact.norm());
    out.corrected.push_back(loop.corrected(i));
    out.level.push_back(ps.level[i]);
  }
  return out;
}

}  // namespace

TEST(PairLoop, KernelCorrectionExactForLinearPressureAcrossAJumpOfH) {
  // Corrected: -G/rho_i to round-off for every particle with a full support
  // (Shepard sum >= 0.95: behind the ghosts of the four walls, 191 of the
  // 240 here; the jitter takes the others below it), daughters and parents
  // alike, on a jittered lattice with a jump of h by 0.7 and of volume by 4. The sums are of terms ~p0/h ~
  // 1e6 against |G| ~ 1e4, so round-off is ~1e-16 * 1e2 * (neighbours ~30) relative to |G|: 1e-10 leaves a
  // wide margin; a wrong L, a missing ghost or a wrong p_j is off by percents.
  const LinearPressure on = linear_pressure(true);
  std::size_t n_corr = 0, n_daughters = 0;
  double worst = 0;
  for (std::size_t i = 0; i < on.err.size(); ++i) {
    if (!on.corrected[i]) continue;
    ++n_corr;
    n_daughters += on.level[i] == 1;
    worst = std::max(worst, on.err[i]);
  }
  EXPECT_GT(n_corr, on.err.size() / 2);
  EXPECT_GT(n_daughters, 100u);
  EXPECT_GT(n_corr - n_daughters, 30u);
  EXPECT_LE(worst, 1e-10);
  // The symmetric form on the same scene: its error at the jump of h is of
  // order p0/(rho h) against |G|/rho, so far above any tolerance.
  const LinearPressure off = linear_pressure(false);
  double worst_off = 0;
  for (double x : off.err) worst_off = std::max(worst_off, x);
  EXPECT_GT(worst_off, 0.1);
  std::printf("  linear pressure: corrected worst %.1e of |G|/rho (%zu particles), symmetric form %.2f\n",
              worst, n_corr, worst_off);
}

// kernel_correction.surface = tangential: with the top of the box open, the
// particles near the free surface (Shepard sum in [0.5, 0.95)) take the
// symmetric form's part along their normal n and the corrected form's part
// along the surface, so the tangential part is exact for a linear pressure,
// daughters at the strip's edges included, and the normal part is the
// symmetric form's to round-off.
TEST(PairLoop, KernelCorrectionSurfaceFormExactAlongTheSurface) {
  const auto e = eos();
  auto run = [&](bool surface, PS& ps, sph::PairLoop<2>& loop) {
    sph::CellList<2> cells;
    ps = linear_pressure_scene(79, cells, true);
    sph::PhysicsParams phys;
    phys.viscosity.alpha = 0.1;
    phys.correction = {true,
                       surface ? sph::CorrectionSurface::Tangential : sph::CorrectionSurface::Symmetric};
    loop.configure(phys);
    sph::testing::evaluate(loop, ps, cells, e, V::Zero());
  };
  PS on, off;
  sph::PairLoop<2> loop_on, loop_off;
  run(true, on, loop_on);
  run(false, off, loop_off);
  std::size_t n_surface = 0, n_daughters = 0;
  double worst_t = 0, worst_n = 0, worst_off = 0;
  for (std::size_t i = 0; i < on.n_owned; ++i) {
    ASSERT_EQ(loop_on.corrected(i), loop_off.corrected(i)) << i;  // the bulk is the same
    if (!loop_on.surface_corrected(i)) {
      // Not at the surface: the same term as without the option, to the bit.
      ASSERT_EQ(on.a[i], off.a[i]) << i;
      continue;
    }
    ++n_surface;
    n_daughters += on.level[i] == 1;
    const V n = loop_on.surface_normal(i);
    ASSERT_NEAR(n.norm(), 1.0, 1e-12);
    const V exact = -kG / on.rho[i];
    const V err = on.a[i] - exact;
    // Round-off as in the bulk test above: 1e-10 of |G|/rho.
    worst_t = std::max(worst_t, (err - err.dot(n) * n).norm() / exact.norm());
    // Normal part: the symmetric form's, the same sum: round-off of the
    // larger symmetric terms (~p0/(rho h) ~ 1e2 |G|/rho).
    worst_n = std::max(worst_n, std::abs((on.a[i] - off.a[i]).dot(n)) / off.a[i].norm());
    const V err_off = off.a[i] - exact;
    worst_off = std::max(worst_off, (err_off - err_off.dot(n) * n).norm() / exact.norm());
  }
  EXPECT_GT(n_surface, 20u);
  EXPECT_GT(n_daughters, 8u);
  EXPECT_LE(worst_t, 1e-10);
  EXPECT_LE(worst_n, 1e-12);
  // Without the option the tangential error at the surface (the p0 term at
  // the jump of h and at the jittered surface) is of order one.
  EXPECT_GT(worst_off, 0.1);
  std::printf(
      "  surface form: tangential worst %.1e of |G|/rho (%zu particles, %zu daughters), symmetric %.2f\n",
      worst_t, n_surface, n_daughters, worst_off);
}

// particle_shifting.correct_density: in the same linear pressure field, a
// shifted particle with a full support has its half-step density moved by
// exactly dr . grad p / c_i^2 (grad p = G, the corrected gradient being
// exact), one without by nothing.
TEST(PairLoop, ShiftDensityCorrectionFollowsTheCorrectedGradient) {
  const auto e = eos();
  const V G = kG;
  sph::CellList<2> cells;
  PS ps = linear_pressure_scene(78, cells);
  sph::PhysicsParams phys;
  phys.viscosity.alpha = 0.1;
  phys.correction.enabled = true;
  phys.shifting = {true, 0.02};
  phys.shifting.tensile = 0.2;
  phys.h_over_dx = 1.3;
  phys.shifting.correct_density = true;
  sph::PairLoop<2> loop(phys);
  sph::testing::evaluate(loop, ps, cells, e, V(0, 0));
  std::size_t moved = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const double c = e.sound_speed(ps.rho[i]);
    const double expect = loop.corrected(i) ? ps.shift[i].dot(G) / (c * c) : 0.0;
    const double got = ps.rhoh[i] - ps.rho[i];
    // Round-off: the gradient to ~1e-14 of |G| (test above), so the increment
    // to ~1e-14 of |dr||G|/c^2; plus the sum rho + increment, ~1e-16 rho.
    EXPECT_LE(std::abs(got - expect), 1e-12 * ps.shift[i].norm() * G.norm() / (c * c) + 4e-16 * ps.rho[i])
        << "particle " << i;
    moved += expect != 0.0;
  }
  EXPECT_GT(moved, 100u);
}
