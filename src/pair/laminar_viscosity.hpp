// Laminar viscosity (Morris, Fox & Zhu 1997, eq. 8; docs/method.md):
//   dv_i/dt += sum_j m_j (mu_i + mu_j) x_ij . grad_i W_ij / (rho_i rho_j (r_ij^2 + 0.01 h_ij^2)) v_ij,
// mu = rho nu, with the wall ghosts' viscous velocity in v_ij. Its time-step
// limit is h_i^2 / nu.
#pragma once

#include <algorithm>

#include "src/pair/context.hpp"

namespace sph {

/// viscosity.laminar: the kinematic viscosity nu [m^2/s] (0: the term is off).
struct LaminarViscosityParams {
  double nu = 0.0;
};

namespace pair {

template <int Dim>
struct LaminarViscosity : Term<Dim> {
  using typename Term<Dim>::Sum;
  explicit LaminarViscosity(const LaminarViscosityParams& p) : nu_(p.nu) {}
  static bool enabled(const LaminarViscosityParams& p) { return p.nu > 0; }

  void interact(const Self<Dim>& i, const Neighbour<Dim>& n, const Entries<Dim>& e, Sums<Dim>& s,
                Sum&) const {
    const double rhoj = e.rho[n.j];
    s.acc += (n.mj * (nu_ * (i.rho + rhoj)) * n.r2 * n.F / (i.rho * rhoj * (n.r2 + 0.01 * n.hij * n.hij))) *
             (i.v - e.viscous_velocity(n.j));
  }
  void limits(const ParticleSet<Dim>& ps, StepLimits& lim) const {
    for (std::size_t i = 0; i < ps.n_owned; ++i) lim.dt_visc = std::min(lim.dt_visc, ps.h[i] * ps.h[i] / nu_);
  }

 private:
  double nu_;
};

}  // namespace pair
}  // namespace sph
