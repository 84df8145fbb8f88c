// Pair terms of weakly compressible SPH (METHOD.md) and the one gather-style
// pair-loop driver that applies them over the cell list.
//
// For every owned particle i, summed over neighbours j (fluid, halo, ghost)
// in the cell list's fixed (cell, id) order, with W_ij = W(x_i - x_j, h_ij),
// h_ij = (h_i + h_j)/2, grad_i W_ij = x_ij F(r_ij, h_ij):
// Wall ghosts carry a second velocity for the viscous terms (no-slip walls,
// see src/boundary.hpp); for fluid entries it is v.
//   continuity   drho_i/dt = sum_j m_j v_ij . grad_i W_ij
//   momentum     dv_i/dt   = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij + g
//   artificial   Pi_ij = (-alpha cbar_ij mu_ij + beta mu_ij^2) / rhobar_ij   if v_ij.x_ij < 0
//   viscosity    mu_ij = h_ij v_ij.x_ij / (r_ij^2 + 0.01 h_ij^2)   (Monaghan 1992)
//   laminar      + sum_j m_j (mu_i + mu_j) x_ij.grad_i W_ij / (rho_i rho_j (r^2 + 0.01 h_ij^2)) v_ij
//   (optional)   with mu = rho nu  (Morris, Fox & Zhu 1997, eq. 8)
// Options a scene does not use are template parameters of the loop, chosen
// once per evaluation, never tested per pair.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "src/cell_list.hpp"
#include "src/eos.hpp"
#include "src/kernel.hpp"
#include "src/particles.hpp"

namespace sph {

struct PhysicsParams {
  double av_alpha = 0.1;
  double av_beta = 0.0;
  double nu = 0.0;  ///< kinematic viscosity [m^2/s], 0 = off
};

/// Time-step limits gathered by the pair loop (local to a rank).
struct StepLimits {
  double dt_cv = 1e300;     ///< min_i h_i / (c_i + max_j |mu_ij|)   (Monaghan 1992)
  double dt_force = 1e300;  ///< min_i sqrt(h_i / |a_i|)
  double dt_visc = 1e300;   ///< min_i h_i^2 / nu   (laminar viscosity only)
};

namespace pair {

/// Monaghan's artificial viscosity Pi_ij [m^5/(kg s^2)] (Monaghan 1992, eq. 4.1).
inline double artificial_viscosity(double vdotx, double r2, double hij, double cbar, double rhobar,
                                   double alpha, double beta, double& mu_abs) {
  const double mu = hij * vdotx / (r2 + 0.01 * hij * hij);
  mu_abs = std::abs(mu);
  if (vdotx >= 0) return 0.0;
  return (-alpha * cbar * mu + beta * mu * mu) / rhobar;
}

}  // namespace pair

template <int Dim, class Kernel = CubicSpline<Dim>>
class PairLoop {
 public:
  using V = Vec<Dim>;

  /// Computes a, drho of the owned particles of ps from all entries
  /// (owned + halo + ghost), which must have x, v, rho, p, m, h set.
  /// `cells` was built on ps's entries [0, size()). Returns local dt limits.
  StepLimits evaluate(ParticleSet<Dim>& ps, const CellList<Dim>& cells, const TaitEos& eos,
                      const PhysicsParams& phys, const V& g) {
    const bool av = phys.av_alpha > 0 || phys.av_beta > 0;
    const bool lam = phys.nu > 0;
    gather(ps, cells, eos);
    if (av && lam) return run<true, true>(ps, phys, g);
    if (av) return run<true, false>(ps, phys, g);
    if (lam) return run<false, true>(ps, phys, g);
    return run<false, false>(ps, phys, g);
  }

 private:
  /// Copies the fields the loop reads into (cell, id) order, for locality.
  void gather(const ParticleSet<Dim>& ps, const CellList<Dim>& cells, const TaitEos& eos) {
    const auto& ord = cells.order();
    const std::size_t n = ord.size();
    x_.resize(n);
    v_.resize(n);
    vv_.resize(n);
    m_.resize(n);
    h_.resize(n);
    rho_.resize(n);
    pr_.resize(n);
    c_.resize(n);
    owned_.resize(n);
    orig_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t i = ord[k];
      x_[k] = ps.x[i];
      v_[k] = ps.v[i];
      vv_[k] = ps.kind[i] == static_cast<std::uint8_t>(Kind::WallGhost) ? ps.vvisc[i] : ps.v[i];
      m_[k] = ps.m[i];
      h_[k] = ps.h[i];
      rho_[k] = ps.rho[i];
      pr_[k] = ps.p[i] / (ps.rho[i] * ps.rho[i]);
      c_[k] = eos.sound_speed(ps.rho[i]);
      owned_[k] = i < ps.n_owned;
      orig_[k] = i;
    }
    cells_ = &cells;
  }

  template <bool AV, bool Laminar>
  StepLimits run(ParticleSet<Dim>& ps, const PhysicsParams& phys, const V& g) {
    const auto& ord = cells_->order();
    const auto n = static_cast<std::int64_t>(ord.size());
    double dt_cv = 1e300, dt_force = 1e300;
    const double alpha = phys.av_alpha, beta = phys.av_beta;
    const double rho_nu = phys.nu;  // mu_i = rho_i nu
#pragma omp parallel for schedule(static) reduction(min : dt_cv, dt_force)
    for (std::int64_t k = 0; k < n; ++k) {
      if (!owned_[k]) continue;
      const V xi = x_[k], vi = v_[k];
      const double hi = h_[k], rhoi = rho_[k], pri = pr_[k], ci = c_[k];
      V acc = V::Zero();
      double drho = 0.0, mu_max = 0.0;
      std::uint32_t candidates = 0;
      cells_->for_each_stencil_cell(cells_->coord(orig_[k]), [&](std::uint32_t b, std::uint32_t e) {
        candidates += e - b;
        for (std::uint32_t j = b; j < e; ++j) {
          if (j == static_cast<std::uint32_t>(k)) continue;
          const V dx = xi - x_[j];
          const double r2 = dx.squaredNorm();
          const double hij = 0.5 * (hi + h_[j]);
          if (r2 >= 4.0 * hij * hij) continue;
          const double r = std::sqrt(r2);
          const double F = Kernel::F(r, hij);
          const V vij = vi - v_[j];
          const double vdotx = vij.dot(dx);
          const double mj = m_[j];
          drho += mj * vdotx * F;
          double pi = 0.0;
          if constexpr (AV) {
            double mu_abs = 0.0;
            const double vvdotx = (vi - vv_[j]).dot(dx);
            pi = pair::artificial_viscosity(vvdotx, r2, hij, 0.5 * (ci + c_[j]), 0.5 * (rhoi + rho_[j]),
                                            alpha, beta, mu_abs);
            mu_max = std::max(mu_max, mu_abs);
          }
          acc -= (mj * (pri + pr_[j] + pi) * F) * dx;
          if constexpr (Laminar) {
            const double rhoj = rho_[j];
            acc += (mj * (rho_nu * (rhoi + rhoj)) * r2 * F / (rhoi * rhoj * (r2 + 0.01 * hij * hij))) *
                   (vi - vv_[j]);
          }
        }
      });
      acc += g;
      const std::uint32_t i = orig_[k];
      ps.a[i] = acc;
      ps.drho[i] = drho;
      // Work model for load balancing: the neighbour candidates tested, what
      // the loop's time follows (measured against pairs evaluated and mixes
      // of both on a refined dam break: the closest per-rank balance).
      ps.cost[i] = 1.0 + candidates;
      dt_cv = std::min(dt_cv, hi / (ci + mu_max));
      const double an = acc.norm();
      if (an > 0) dt_force = std::min(dt_force, std::sqrt(hi / an));
    }
    StepLimits lim;
    lim.dt_cv = dt_cv;
    lim.dt_force = dt_force;
    if constexpr (Laminar) {
      for (std::size_t i = 0; i < ps.n_owned; ++i)
        lim.dt_visc = std::min(lim.dt_visc, ps.h[i] * ps.h[i] / phys.nu);
    }
    return lim;
  }

  const CellList<Dim>* cells_ = nullptr;
  std::vector<V> x_, v_, vv_;
  std::vector<double> m_, h_, rho_, pr_, c_;
  std::vector<char> owned_;
  std::vector<std::uint32_t> orig_;
};

}  // namespace sph
