// Density diffusion (delta-SPH) in the continuity equation (docs/method.md,
// "Density diffusion"):
//   drho_i/dt += delta c0 sum_j h_ij psi_ij . grad_i W_ij V_j,   V_j = m_j / rho_j
//   molteni:   psi_ij = 2 (rho_j - rho_i) x_ji / r^2                (Molteni & Colagrossi 2009)
//   fourtakas: rho_j - rho_i less its hydrostatic part
//              rhobar_ij g . x_ji / (c_i c_j)                        (Fourtakas et al. 2019, with the
//              local density: the balance dp = rho g dy of the momentum equation and of the wall
//              ghosts' pressure extrapolation)
//   antuono:   psi_ij - (<grad rho>_i^L + <grad rho>_j^L), the renormalised gradient of a
//              first pass (density_gradient below)                   (Antuono et al. 2010, 2012)
// Antuono's gradient is an explicit phase of the run (app/runner.cpp
// Runner::evaluate): the first pass over the owned particles, then its
// exchange into the halo copies and the wall ghosts, then the pair loop.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>

#include "src/cell_list.hpp"
#include "src/kernel.hpp"
#include "src/pair/context.hpp"
#include "src/pair/neighbours.hpp"

namespace sph {

enum class Diffusion { None = 0, Molteni = 1, Fourtakas = 2, Antuono = 3 };

/// density_diffusion.*: the model (None: the term is off) and delta.
struct DensityDiffusionParams {
  Diffusion model = Diffusion::None;
  double delta = 0.0;
};

namespace pair {

template <int Dim, Diffusion Model>
struct DensityDiffusion : Term<Dim> {
  using V = Vec<Dim>;
  struct Sum {
    double diff = 0.0;
    V gi = V::Zero();  ///< antuono: <grad rho>_i^L
  };
  explicit DensityDiffusion(const DensityDiffusionParams& p) : delta_(p.delta) {}
  static bool enabled(const DensityDiffusionParams& p) { return p.model == Model; }

  void prepare(const ParticleSet<Dim>&, const Entries<Dim>&, const Context<Dim>& ctx) {
    dc0_ = delta_ * ctx.eos->c0;
    g_ = ctx.g;
  }
  void begin(const Self<Dim>& i, const Entries<Dim>& e, Sum& own) const {
    if constexpr (Model == Diffusion::Antuono) own.gi = e.grad_rho[i.i];
  }
  void interact(const Self<Dim>& i, const Neighbour<Dim>& n, const Entries<Dim>& e, Sums<Dim>&,
                Sum& own) const {
    // psi_ij . grad_i W_ij = -2 (rho_j - rho_i) F  [- (g_i + g_j) . x_ij F]
    const std::uint32_t j = n.j;
    double drj = e.rho[j] - i.rho;
    if constexpr (Model == Diffusion::Fourtakas)
      drj += 0.5 * (i.rho + e.rho[j]) * g_.dot(n.dx) / (i.c * e.c[j]);
    double psi = -2.0 * drj * n.F;
    if constexpr (Model == Diffusion::Antuono) psi -= (own.gi + e.grad_rho[j]).dot(n.dx) * n.F;
    own.diff += n.hij * psi * n.mj / e.rho[j];
  }
  void finish(const Self<Dim>&, const Entries<Dim>&, Sums<Dim>& s, Sum& own, ParticleSet<Dim>&) const {
    s.drho += dc0_ * own.diff;
  }

 private:
  double delta_, dc0_ = 0.0;
  V g_ = V::Zero();
};

/// Antuono's first pass: <grad rho>_i^L = L_i sum_j (rho_j - rho_i) grad_i W_ij V_j,
/// L_i = [sum_j x_ji (x) grad_i W_ij V_j]^-1 (Randles & Libersky 1996), into
/// ps.grad_rho of the owned particles. Where the support is too truncated for
/// L_i (det < 0.25: 1 on a full support, about 0.5 at a flat free surface; a
/// splash particle, a thin jet) the gradient is taken as zero, so the pair
/// falls back towards Molteni's form: an inverted near-singular L_i blew the
/// impact case up at t* = 1.9.
template <int Dim>
void density_gradient(ParticleSet<Dim>& ps, const CellList<Dim>& cells) {
  using V = Vec<Dim>;
  using M = Eigen::Matrix<double, Dim, Dim>;
  const double *h = ps.h.data(), *m = ps.m.data(), *rho = ps.rho.data();
  for_each_owned(ps, cells, [&](std::uint32_t i, auto&& each) {
    const double hi = h[i], rhoi = rho[i];
    M A = M::Zero();
    V G = V::Zero();
    each(hi + cells.h_bound(ps.x[i]), [&](std::uint32_t j, const V& dx, double r2) {
      const double hij = 0.5 * (hi + h[j]);
      if (r2 >= 4.0 * hij * hij) return;
      const double FV = CubicSpline<Dim>::F(std::sqrt(r2), hij) * m[j] / rho[j];
      A.noalias() -= (FV * dx) * dx.transpose();
      G += ((rho[j] - rhoi) * FV) * dx;
    });
    const double det = A.determinant();
    ps.grad_rho[i] = det >= 0.25 ? V(A.inverse() * G) : V(V::Zero());
  });
}

}  // namespace pair
}  // namespace sph
