// Kernel gradient error of the square split pattern (eq. 11,
// src/refine/kernel_error.hpp): quadrature convergence, exact zero of the
// no-op split, independence from the pattern's rotation (checked against a
// brute-force full-plane integral), the exact length scaling, and the paper's
// Fig. 1 claim, which holds at h0/d_ref = 1 and not at 1.3 or 0.9.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "src/kernel.hpp"
#include "src/refine/kernel_error.hpp"

namespace sph::refine {
namespace {

constexpr double kFig1 = kFig1HOverDref;

/// Independent reference: uniform tensor-product Gauss–Legendre (3
/// points) over the full square [-R, R]², no symmetry, no breakpoints, the
/// daughters' square rotated by theta about the parent. Lengths in d_ref.
double brute_force(double eps, double alpha, double r, HCase which, double theta, int cells) {
  using K = CubicSpline<2>;
  const double h0 = r, hx = (which == HCase::H0) ? h0 : alpha * h0;
  const double hp = 0.5 * (hx + h0), hd = 0.5 * (hx + alpha * h0), s = 0.5 * eps;
  std::array<std::pair<double, double>, 4> c{};
  const std::array<std::pair<double, double>, 4> corners{{{s, s}, {-s, s}, {-s, -s}, {s, -s}}};
  for (std::size_t k = 0; k < 4; ++k) {
    const auto [a, b] = corners[k];
    c[k] = {std::cos(theta) * a - std::sin(theta) * b, std::sin(theta) * a + std::cos(theta) * b};
  }
  const double R = std::max(2.0 * hp, std::sqrt(2.0) * s + 2.0 * hd);
  const double gx3[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, gw3[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  const double dcell = 2.0 * R / cells;
  double sum = 0.0;
  for (int i = 0; i < cells; ++i) {
    for (int j = 0; j < cells; ++j) {
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          const double x = -R + dcell * (i + 0.5 + 0.5 * gx3[a]), y = -R + dcell * (j + 0.5 + 0.5 * gx3[b]);
          const double fp = K::F(std::hypot(x, y), hp);
          double gx = x * fp, gy = y * fp;
          for (const auto& [cx, cy] : c) {
            const double fd = 0.25 * K::F(std::hypot(x - cx, y - cy), hd);
            gx -= (x - cx) * fd;
            gy -= (y - cy) * fd;
          }
          sum += gw3[a] * gw3[b] * (gx * gx + gy * gy);
        }
      }
    }
  }
  return sum * 0.25 * dcell * dcell;
}

TEST(KernelError, QuadratureConverges) {
  // Default {6, 4} against a much finer rule {48, 6}: < 1e-4 relative and
  // < 1e-6 absolute [d_ref^-4] (the threshold of interest is 0.009).
  const Quadrature fine{48, 6};
  for (const double r : {kFig1, 1.3}) {
    for (const auto& [e, a] : {std::pair{0.5, 0.5}, {0.55, 0.7}, {0.1, 0.2}, {1.0, 1.0}, {0.3, 0.9}}) {
      for (const HCase c : {HCase::H0, HCase::AlphaH0}) {
        const double ref = kernel_gradient_error(e, a, r, c, fine);
        const double def = kernel_gradient_error(e, a, r, c);
        const double mid = kernel_gradient_error(e, a, r, c, {16, 4});
        EXPECT_LT(std::abs(def - ref), 1e-4 * ref + 1e-6) << "r=" << r << " eps=" << e << " alpha=" << a;
        // Refining moves the value towards the reference.
        EXPECT_LT(std::abs(mid - ref), 2e-5 * ref + 1e-7) << "r=" << r << " eps=" << e << " alpha=" << a;
      }
    }
  }
}

TEST(KernelError, AgreesWithBruteForceAndIsRotationInvariant) {
  // The plane integral does not depend on how the square is turned about the
  // parent (the paper allows a random rotation: docs/method.md, "The paper's algorithm"): compare the
  // library's axis-aligned quadrant rule with an unstructured full-plane integral at 0°, 90° and an arbitrary
  // angle.
  for (const HCase c : {HCase::H0, HCase::AlphaH0}) {
    const double lib = kernel_gradient_error(0.55, 0.7, kFig1, c, {24, 6});
    for (const double theta : {0.0, 0.5 * 3.141592653589793, 0.3}) {
      const double bf = brute_force(0.55, 0.7, kFig1, c, theta, 240);
      EXPECT_NEAR(bf, lib, 2e-6 * lib) << "theta=" << theta;
    }
  }
}

TEST(KernelError, ZeroForNoOpSplit) {
  // eps = 0, alpha = 1: four quarter copies of the parent, E = 0 pointwise.
  for (const double r : {0.8, kFig1, 1.3, 2.0}) {
    const double scale = kernel_gradient_error(0.5, 0.5, r, HCase::H0);
    for (const HCase c : {HCase::H0, HCase::AlphaH0})
      EXPECT_LT(kernel_gradient_error(0.0, 1.0, r, c), 1e-14 * scale) << "r=" << r;
  }
}

TEST(KernelError, CasesCoincideAtAlphaOne) {
  // alpha = 1: h(x) = h0 = alpha h0, the two cases are the same integral.
  for (const double e : {0.2, 0.55, 1.0})
    EXPECT_EQ(kernel_gradient_error(e, 1.0, kFig1, HCase::H0),
              kernel_gradient_error(e, 1.0, kFig1, HCase::AlphaH0));
}

TEST(KernelError, ExactLengthScaling) {
  // E ~ L^-4 and eps enters as eps d_ref / h0: E(eps, a, r) r^4 = E(eps / r, a, 1).
  for (const double r : {0.8, 1.3, 1.7}) {
    for (const HCase c : {HCase::H0, HCase::AlphaH0}) {
      const double lhs = kernel_gradient_error(0.5, 0.6, r, c) * r * r * r * r;
      const double rhs = kernel_gradient_error(0.5 / r, 0.6, 1.0, c);
      EXPECT_NEAR(lhs, rhs, 1e-12 * rhs) << "r=" << r;
    }
  }
}

TEST(KernelError, Fig1HoldsForOneRatioOnly) {
  // The paper's point (0.55, 0.7) lies in E < 0.009 in both cases at h0 = d_ref...
  EXPECT_LT(kernel_gradient_error(0.55, 0.7, kFig1, HCase::H0), kFig1Threshold);       // 0.00373
  EXPECT_LT(kernel_gradient_error(0.55, 0.7, kFig1, HCase::AlphaH0), kFig1Threshold);  // 0.00221
  // ... but not at the cases' default h/dx = 1.3 (0.0122 / 0.0196), nor at 0.9
  // (h(x) = alpha h0 case: 0.0385).
  EXPECT_GT(kernel_gradient_error(0.55, 0.7, 1.3, HCase::H0), kFig1Threshold);
  EXPECT_GT(kernel_gradient_error(0.55, 0.7, 1.3, HCase::AlphaH0), kFig1Threshold);
  EXPECT_GT(kernel_gradient_error(0.55, 0.7, 0.9, HCase::AlphaH0), kFig1Threshold);
  // (0.5, 0.5) itself is not in the region (the paper: "around (0.5, 0.5)").
  EXPECT_GT(kernel_gradient_error(0.5, 0.5, kFig1, HCase::H0), kFig1Threshold);
}

TEST(KernelError, GridHoldsThePaperPointsExactly) {
  EXPECT_EQ(grid_value(20, 0.025), 0.5);
  EXPECT_EQ(grid_value(22, 0.025), 0.55);
  EXPECT_EQ(grid_value(28, 0.025), 0.7);
  EXPECT_EQ(grid_value(40, 0.025), 1.0);
  EXPECT_EQ(grid_value(3, 0.3), 3 * 0.3);  // 1/step not an integer: i * step
}

TEST(KernelError, MapAndSelection) {
  const KernelErrorMap map = kernel_error_map(kFig1, 0.025);
  ASSERT_EQ(map.n, 40);
  ASSERT_EQ(map.points.size(), 1600u);
  const KernelErrorPoint& p = map.at(22, 28);
  EXPECT_EQ(p.epsilon, 0.55);
  EXPECT_EQ(p.alpha, 0.7);
  EXPECT_EQ(p.error_h0, kernel_gradient_error(0.55, 0.7, kFig1, HCase::H0));
  EXPECT_EQ(p.error_alpha_h0, kernel_gradient_error(0.55, 0.7, kFig1, HCase::AlphaH0));

  const auto sel = select_refinement_parameters(map);
  ASSERT_TRUE(sel.has_value());
  EXPECT_EQ(sel->point.epsilon, 0.55);  // the paper's choice
  EXPECT_EQ(sel->point.alpha, 0.7);
  EXPECT_TRUE(sel->below_threshold);

  // Bounds nothing satisfies: no selection.
  EXPECT_FALSE(select_refinement_parameters(map, {0.4, 0.6, 0.01}).has_value());
}

/// 3D reference: uniform 3-point Gauss over the full cube [-R, R]^3, no
/// symmetry, no breakpoints, the 8 daughters at (+-s, +-s, +-s).
double brute_force_3d(double eps, double alpha, double r, HCase which, int cells) {
  using K = CubicSpline<3>;
  const double h0 = r, hx = (which == HCase::H0) ? h0 : alpha * h0;
  const double hp = 0.5 * (hx + h0), hd = 0.5 * (hx + alpha * h0), s = 0.5 * eps;
  const double R = std::max(2.0 * hp, s + 2.0 * hd);
  const double gx3[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, gw3[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
  const double dcell = 2.0 * R / cells;
  double sum = 0.0;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b)
            for (int c = 0; c < 3; ++c) {
              const double x[3] = {-R + dcell * (i + 0.5 + 0.5 * gx3[a]),
                                   -R + dcell * (j + 0.5 + 0.5 * gx3[b]),
                                   -R + dcell * (k + 0.5 + 0.5 * gx3[c])};
              const double fp = K::F(std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), hp);
              double g[3] = {x[0] * fp, x[1] * fp, x[2] * fp};
              for (int d = 0; d < 8; ++d) {
                double dx[3], d2 = 0;
                for (int ax = 0; ax < 3; ++ax) {
                  dx[ax] = x[ax] - (((d >> ax) & 1) ? -s : s);
                  d2 += dx[ax] * dx[ax];
                }
                const double fd = 0.125 * K::F(std::sqrt(d2), hd);
                for (int ax = 0; ax < 3; ++ax) g[ax] -= dx[ax] * fd;
              }
              sum += gw3[a] * gw3[b] * gw3[c] * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            }
  return sum * 0.125 * dcell * dcell * dcell;
}

TEST(KernelError, CubePatternIn3D) {
  // The 3D cube pattern (docs/method.md, "3D"): the no-op split gives 0; the exact length
  // scaling E(eps, alpha, r) r^5 = E(eps/r, alpha, 1); the default rule
  // within 1e-5 relative of a finer one; the orthant-and-breakpoint rule
  // against a uniform rule over the whole cube (which converges slowly
  // across the kinks, to 1e-4); and the paper's preference holds in 3D too at
  // h0 = d_ref: (0.55, 0.7) errs far less than (0.5, 0.5) in both cases.
  EXPECT_LT(kernel_gradient_error(0.0, 1.0, 1.0, HCase::H0, {}, 3), 1e-25);
  const double r = 1.3;
  EXPECT_NEAR(kernel_gradient_error(0.6, 0.6, r, HCase::H0, {8, 5}, 3) * std::pow(r, 5),
              kernel_gradient_error(0.6 / r, 0.6, 1.0, HCase::H0, {8, 5}, 3),
              1e-10 * kernel_gradient_error(0.6 / r, 0.6, 1.0, HCase::H0, {8, 5}, 3));
  for (const double hr : {1.0, 1.3})
    for (const HCase c : {HCase::H0, HCase::AlphaH0}) {
      const double e = kernel_gradient_error(0.55, 0.7, hr, c, {}, 3);
      const double fine = kernel_gradient_error(0.55, 0.7, hr, c, {12, 6}, 3);
      EXPECT_NEAR(e, fine, 1e-5 * fine) << "h/d_ref " << hr;
    }
  const double e = kernel_gradient_error(0.5, 0.6, 1.0, HCase::AlphaH0, {}, 3);
  const double bf = brute_force_3d(0.5, 0.6, 1.0, HCase::AlphaH0, 28);
  std::printf("  3D: E(0.5, 0.6) = %.8g, uniform rule %.8g (%.1e relative)\n", e, bf, std::abs(bf - e) / e);
  EXPECT_NEAR(bf, e, 1e-4 * e);  // measured 5.6e-6
  for (const HCase c : {HCase::H0, HCase::AlphaH0})
    EXPECT_LT(10 * kernel_gradient_error(0.55, 0.7, 1.0, c, {}, 3),
              kernel_gradient_error(0.5, 0.5, 1.0, c, {}, 3));
  EXPECT_THROW(kernel_gradient_error(0.5, 0.5, 1.0, HCase::H0, {}, 4), std::invalid_argument);
}

TEST(KernelError, RejectsBadArguments) {
  EXPECT_THROW(kernel_gradient_error(-0.1, 0.5, 1.0, HCase::H0), std::invalid_argument);
  EXPECT_THROW(kernel_gradient_error(0.5, 0.0, 1.0, HCase::H0), std::invalid_argument);
  EXPECT_THROW(kernel_gradient_error(0.5, 0.5, 0.0, HCase::H0), std::invalid_argument);
  EXPECT_THROW(kernel_gradient_error(0.5, 0.5, 1.0, HCase::H0, {0, 4}), std::invalid_argument);
  EXPECT_THROW(kernel_error_map(1.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace sph::refine
