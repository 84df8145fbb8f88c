// Tait equation of state (Monaghan 1994; METHOD.md):
//   p = B ((rho/rho0)^gamma - 1),  B = c0^2 rho0 / gamma,
//   c(rho) = sqrt(dp/drho) = c0 (rho/rho0)^((gamma-1)/2).
// Optionally clamped at p >= p_min (fluid.negative_pressure: clamp, p_min =
// 0): no tension, which keeps a spreading free-surface front from pulling
// itself through a wall (see README, "Boundary treatment").
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph {

/// x^e: by multiplications where e is an integer (or a half-integer, with
/// one sqrt) in [0, 16], the Tait law's usual case (gamma = 7: x^7, and
/// x^3 for the sound speed), else std::pow (7.6 % of a dam-break step).
inline double tait_pow(double x, double e) {
  const double twice = 2.0 * e;
  if (e >= 0 && e <= 16 && twice == std::floor(twice)) {
    auto n = static_cast<unsigned>(e);
    double r = 1.0, b = x;
    while (n) {
      if (n & 1u) r *= b;
      b *= b;
      n >>= 1u;
    }
    if (twice != 2.0 * std::floor(e)) r *= std::sqrt(x);
    return r;
  }
  return std::pow(x, e);
}

struct TaitEos {
  double rho0 = 1000;  ///< reference density [kg/m^Dim]
  double c0 = 1;       ///< reference sound speed [m/s]
  double gamma = 7;
  double p_min = -std::numeric_limits<double>::infinity();  ///< clamp [Pa]

  double B() const { return c0 * c0 * rho0 / gamma; }
  double pressure(double rho) const { return std::max(p_min, B() * (tait_pow(rho / rho0, gamma) - 1.0)); }
  /// Inverse of the unclamped law: the density whose pressure is p (p > -B).
  double density(double p) const { return rho0 * std::pow(1.0 + p / B(), 1.0 / gamma); }
  double sound_speed(double rho) const { return c0 * tait_pow(rho / rho0, 0.5 * (gamma - 1.0)); }
  /// Pressure of a fluid at rest at depth d below its free surface: the
  /// solution of dp/dd = rho(p) |g| (the balance grad p = rho g of the
  /// momentum equation and of the wall ghosts), with w = rho0 |g| d:
  ///   p = B (u - 1),  u = (1 + (gamma-1)/gamma w/B)^(gamma/(gamma-1))   (u = e^(w/B) for gamma = 1).
  /// It is rho0 |g| d to first order in w/B.
  double hydrostatic_pressure(double w) const {
    if (gamma == 1.0) return B() * std::expm1(w / B());
    const double k = (gamma - 1.0) / gamma;
    return B() * (std::pow(1.0 + k * w / B(), 1.0 / k) - 1.0);
  }
};

}  // namespace sph
