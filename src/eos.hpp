// Tait equation of state (Monaghan 1994; docs/method.md, "Equation of state"):
//   p = B ((rho/rho0)^gamma - 1),  B = c0^2 rho0 / gamma,
//   c(rho) = sqrt(dp/drho) = c0 (rho/rho0)^((gamma-1)/2).
// Optionally clamped at p >= p_min (fluid.negative_pressure: clamp, p_min =
// 0): no tension, which keeps a spreading free-surface front from pulling
// itself through a wall (docs/method.md, "Tension at the free surface").
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace sph {

/// x^e: by multiplications where e is an integer (or a half-integer, with
/// one sqrt) in [0, 16], the Tait law's usual case (gamma = 7: x^7, and
/// x^3 for the sound speed), else std::pow (7.6 % of a dam-break step).
/// The test for a whole 2e is an integer conversion, not std::floor: with
/// the portable x86-64 flags (no SSE4.1 round) the two floors per call cost
/// a third of the equation of state (callgrind, 2D dam break: a kick 109 ->
/// 77 instructions per particle, the pair loop's p/rho^2 and c 87 -> 54 per
/// entry, the whole step 2.8 % fewer). The same multiplications as before.
inline double tait_pow(double x, double e) {
  if (e >= 0 && e <= 16) {
    const double twice = 2.0 * e;
    const auto n2 = static_cast<unsigned>(twice);
    if (static_cast<double>(n2) == twice) {
      unsigned n = n2 >> 1u;
      double r = 1.0, b = x;
      while (n) {
        if (n & 1u) r *= b;
        b *= b;
        n >>= 1u;
      }
      if (n2 & 1u) r *= std::sqrt(x);
      return r;
    }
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
