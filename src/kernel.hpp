// Monaghan's piecewise cubic spline (Monaghan & Lattanzio 1985), support 2h.
//
//   W(r, h) = sigma_d / h^d * { 1 - 1.5 q^2 + 0.75 q^3        0 <= q < 1
//                              { 0.25 (2 - q)^3               1 <= q < 2
//                              { 0                            q >= 2,   q = r / h
//   sigma_1 = 2/3, sigma_2 = 10/(7 pi), sigma_3 = 1/pi   (docs/method.md, "Kernel").
//
// grad_i W(x_i - x_j, h) = (x_i - x_j) * F(r, h), with F = (1/r) dW/dr, which
// is finite at r = 0, so pair loops never divide by r.
#pragma once

#include <numbers>

namespace sph {

template <int Dim>
struct CubicSpline {
  static constexpr int dim = Dim;
  /// Support radius in units of h.
  static constexpr double support = 2.0;

  static constexpr double sigma() {
    if constexpr (Dim == 1)
      return 2.0 / 3.0;
    else if constexpr (Dim == 2)
      return 10.0 / (7.0 * std::numbers::pi);
    else
      return 1.0 / std::numbers::pi;
  }
  static constexpr double norm(double h) {
    double hd = h;
    for (int d = 1; d < Dim; ++d) hd *= h;
    return sigma() / hd;
  }

  /// W(r, h) [1/m^Dim].
  static double W(double r, double h) {
    const double q = r / h;
    if (q < 1.0) return norm(h) * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return norm(h) * 0.25 * t * t * t;
    }
    return 0.0;
  }

  /// dW/dr (r, h) [1/m^(Dim+1)].
  static double dWdr(double r, double h) {
    const double q = r / h;
    if (q < 1.0) return norm(h) / h * (-3.0 * q + 2.25 * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return -norm(h) / h * 0.75 * t * t;
    }
    return 0.0;
  }

  /// F(r, h) = (1/r) dW/dr [1/m^(Dim+2)], finite at r = 0. One division by
  /// h (the pair loops' h_ij differs per pair) and one by r in the outer ring.
  static double F(double r, double h) { return F_inv(r, 1.0 / h); }
  /// F with the inverse smoothing length ih = 1/h given (bitwise F(r, h)).
  static double F_inv(double r, double ih) {
    const double q = r * ih;
    double n = sigma() * ih * ih;
    if constexpr (Dim == 1) n = sigma() * ih;
    if constexpr (Dim == 3) n *= ih;
    if (q < 1.0) return n * ih * ih * (-3.0 + 2.25 * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return -n * ih * 0.75 * t * t / r;
    }
    return 0.0;
  }
};

}  // namespace sph
