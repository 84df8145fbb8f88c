// Monaghan's artificial viscosity (Monaghan 1992, eq. 4.1; docs/method.md):
//   Pi_ij = (-alpha cbar_ij mu_ij + beta mu_ij^2) / rhobar_ij   if v_ij . x_ij < 0, else 0,
//   mu_ij = h_ij v_ij . x_ij / (r_ij^2 + 0.01 h_ij^2),
// with the wall ghosts' viscous velocity in v_ij (no-slip walls). Pi_ij joins
// the pressure term's bracket (Neighbour::Pi); max_j |mu_ij| enters the CFL
// limit h_i / (c_i + max_j |mu_ij|).
#pragma once

#include <algorithm>
#include <cmath>

#include "src/pair/context.hpp"

namespace sph {

/// viscosity.alpha, viscosity.beta (0, 0: the term is off).
struct ArtificialViscosityParams {
  double alpha = 0.0;
  double beta = 0.0;
};

namespace pair {

/// Pi_ij [m^5/(kg s^2)] and |mu_ij| (Monaghan 1992, eq. 4.1).
inline double artificial_viscosity(double vdotx, double r2, double hij, double cbar, double rhobar,
                                   double alpha, double beta, double& mu_abs) {
  const double mu = hij * vdotx / (r2 + 0.01 * hij * hij);
  mu_abs = std::abs(mu);
  if (vdotx >= 0) return 0.0;
  return (-alpha * cbar * mu + beta * mu * mu) / rhobar;
}

template <int Dim>
struct ArtificialViscosity : Term<Dim> {
  using typename Term<Dim>::Sum;
  explicit ArtificialViscosity(const ArtificialViscosityParams& p) : alpha_(p.alpha), beta_(p.beta) {}
  static bool enabled(const ArtificialViscosityParams& p) { return p.alpha > 0 || p.beta > 0; }

  void interact(const Self<Dim>& i, Neighbour<Dim>& n, const Entries<Dim>& e, Sums<Dim>& s, Sum&) const {
    double mu_abs = 0.0;
    const double vvdotx = (i.v - e.viscous_velocity(n.j)).dot(n.dx);
    n.Pi = artificial_viscosity(vvdotx, n.r2, n.hij, 0.5 * (i.c + e.c[n.j]), 0.5 * (i.rho + e.rho[n.j]),
                                alpha_, beta_, mu_abs);
    s.mu_max = std::max(s.mu_max, mu_abs);
  }

 private:
  double alpha_, beta_;
};

}  // namespace pair
}  // namespace sph
