// Cubic spline kernel: normalisation, gradient moments, continuity, and the
// consistency of W, dW/dr and F = (1/r) dW/dr, for several h.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "src/eos.hpp"
#include "src/kernel.hpp"

namespace {
using K = sph::CubicSpline<2>;

/// Composite Gauss-Legendre (5 points) of f over [a, b] with n panels. The
/// kernel is a piecewise polynomial with breaks at r = h and 2h: panels
/// aligned with them integrate it exactly up to round-off.
template <class F>
double integrate(F f, double a, double b, int n) {
  static const double xg[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double wg[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                               0.2369268850561891};
  double s = 0, w = (b - a) / n;
  for (int k = 0; k < n; ++k) {
    const double c = a + (k + 0.5) * w;
    for (int q = 0; q < 5; ++q) s += wg[q] * f(c + 0.5 * w * xg[q]);
  }
  return s * 0.5 * w;
}
}  // namespace

class KernelH : public ::testing::TestWithParam<double> {};

TEST_P(KernelH, NormalisedToOne) {
  const double h = GetParam();
  // 2 pi int_0^2h W(r) r dr over the two polynomial pieces: exact to ~1e-15.
  const double m0 = 2 * std::numbers::pi *
                    (integrate([&](double r) { return K::W(r, h) * r; }, 0, h, 4) +
                     integrate([&](double r) { return K::W(r, h) * r; }, h, 2 * h, 4));
  EXPECT_NEAR(m0, 1.0, 1e-13);
}

TEST_P(KernelH, FirstGradientMomentIsMinusIdentity) {
  // int x_a dW/dx_b dA = -delta_ab; in 2D the diagonal is pi int r^3 F(r) dr.
  const double h = GetParam();
  auto f = [&](double r) { return std::numbers::pi * r * r * r * K::F(r, h); };
  const double m1 = integrate(f, 0, h, 4) + integrate(f, h, 2 * h, 4);
  EXPECT_NEAR(m1, -1.0, 1e-13);
}

TEST_P(KernelH, LatticeSumsAreConsistent) {
  // On a square lattice with h = 1.3 dx the discrete sums approximate the
  // moments; sum W dV = 1 within 0.5% (the known lattice error of the cubic
  // spline at this h/dx; measured 0.3%) and sum x_a dW/dx_a dV = -1 within
  // 1.5% (measured 1.05%, the same for every h: the sums are scale-free).
  const double h = GetParam(), dx = h / 1.3;
  double s0 = 0, s1 = 0;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j) {
      const double x = i * dx, y = j * dx, r = std::hypot(x, y);
      s0 += K::W(r, h) * dx * dx;
      s1 += x * x * K::F(r, h) * dx * dx;
    }
  EXPECT_NEAR(s0, 1.0, 5e-3);
  EXPECT_NEAR(s1, -1.0, 1.5e-2);
}

TEST_P(KernelH, DerivativesConsistent) {
  const double h = GetParam();
  for (double q = 0.05; q < 2.0; q += 0.0731) {
    const double r = q * h, e = 1e-6 * h;
    const double fd = (K::W(r + e, h) - K::W(r - e, h)) / (2 * e);
    EXPECT_NEAR(K::dWdr(r, h), fd, 1e-6 * std::abs(K::norm(h) / h)) << "q = " << q;
    EXPECT_NEAR(K::F(r, h) * r, K::dWdr(r, h), 1e-12 * std::abs(K::norm(h) / h)) << "q = " << q;
  }
  // Continuity at the breaks and compact support.
  EXPECT_NEAR(K::W(h * (1 - 1e-12), h), K::W(h * (1 + 1e-12), h), 1e-10 * K::norm(h));
  EXPECT_NEAR(K::dWdr(h * (1 - 1e-12), h), K::dWdr(h * (1 + 1e-12), h), 1e-9 * K::norm(h) / h);
  EXPECT_EQ(K::W(2 * h, h), 0.0);
  EXPECT_EQ(K::F(2 * h, h), 0.0);
  EXPECT_TRUE(std::isfinite(K::F(0.0, h)));
  EXPECT_DOUBLE_EQ(K::W(0, h), 10.0 / (7.0 * std::numbers::pi * h * h));
}

INSTANTIATE_TEST_SUITE_P(SeveralH, KernelH, ::testing::Values(0.01, 0.3, 1.0, 2.7));

TEST(Eos, TaitPowMatchesPow) {
  // Integer and half-integer exponents by multiplications: within a few ulp
  // of std::pow over the densities a run meets; other exponents are std::pow.
  for (const double e : {0.0, 1.0, 3.0, 7.0, 0.5, 3.5, 16.0}) {
    for (double x = 0.5; x <= 2.0; x += 0.0137) {
      const double ref = std::pow(x, e);
      EXPECT_NEAR(sph::tait_pow(x, e), ref, 8 * std::numeric_limits<double>::epsilon() * ref)
          << x << "^" << e;
    }
  }
  EXPECT_EQ(sph::tait_pow(1.1, 7.3), std::pow(1.1, 7.3));
  EXPECT_EQ(sph::tait_pow(1.1, 17.0), std::pow(1.1, 17.0));
  EXPECT_EQ(sph::tait_pow(1.1, 16.5), std::pow(1.1, 16.5));
  EXPECT_EQ(sph::tait_pow(1.1, -1.0), std::pow(1.1, -1.0));
  EXPECT_EQ(sph::tait_pow(1.1, 7.0 + 1e-15), std::pow(1.1, 7.0 + 1e-15));
  EXPECT_TRUE(std::isnan(sph::tait_pow(1.1, std::numeric_limits<double>::quiet_NaN())));
}

TEST(Eos, TaitPowIsRepeatedSquaring) {
  // Every half-integer exponent in [0, 16] takes the multiplications, in the
  // order of binary exponentiation (x^7 = (x * x^2) * x^4), to the bit: the
  // results of a run do not depend on how the exponent is recognised.
  for (int n2 = 0; n2 <= 32; ++n2) {
    for (double x = 0.5; x <= 2.0; x += 0.0731) {
      double r = 1.0, b = x;
      for (unsigned n = static_cast<unsigned>(n2) / 2; n; n >>= 1u) {
        if (n & 1u) r *= b;
        b *= b;
      }
      if (n2 % 2) r *= std::sqrt(x);
      EXPECT_EQ(sph::tait_pow(x, 0.5 * n2), r) << x << "^" << 0.5 * n2;
    }
  }
  sph::TaitEos eos;
  eos.c0 = 30;
  EXPECT_NEAR(eos.pressure(1010), eos.B() * (std::pow(1.01, 7.0) - 1), 1e-12 * eos.B());
  EXPECT_NEAR(eos.sound_speed(1010), 30 * std::pow(1.01, 3.0), 1e-13);
}
