// Kernel gradient error of the square splitting pattern (eq. 11); see the
// header for the definition, units (d_ref = 1) and the quadrature.
#include "src/refine/kernel_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "src/kernel.hpp"

namespace sph::refine {
namespace {

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton on P_n, start from the
/// Chebyshev-like guess cos(pi (i - 1/4) / (n + 1/2))); accurate to round-off.
struct GaussLegendre {
  std::vector<double> x, w;
  explicit GaussLegendre(int n) : x(static_cast<std::size_t>(n)), w(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;  // P_0, P_1
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);  // P_n'(z)
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      // recompute derivative at the converged root
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      x[static_cast<std::size_t>(i)] = z;
      w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

/// One kernel projected on an axis: centre coordinate and symmetrised h.
struct Projected {
  double c;
  double h;
};

/// A 1D piece [a, b] with the set (bitmask) of projected kernels whose
/// x-extent [c − 2h, c + 2h] overlaps it.
struct Piece {
  double a, b;
  unsigned mask;
};

/// 1D pieces of [0, R] (see Quadrature): breakpoints at the centres and at
/// c ± h, c ± 2h, then subdivision to length <= h_loc / cells_per_h.
std::vector<Piece> make_pieces(const std::array<Projected, 3>& k, double R, int cells_per_h) {
  std::vector<double> bp{0.0, R};
  for (const auto& kj : k) {
    for (const double off : {0.0, -kj.h, kj.h, -2.0 * kj.h, 2.0 * kj.h}) {
      const double v = kj.c + off;
      if (v > 0.0 && v < R) bp.push_back(v);
    }
  }
  std::sort(bp.begin(), bp.end());
  const double tiny = 1e-12 * R;
  std::vector<double> u;
  for (const double v : bp)
    if (u.empty() || v - u.back() > tiny) u.push_back(v);
  if (u.back() < R) u.back() = R;

  std::vector<Piece> out;
  for (std::size_t i = 0; i + 1 < u.size(); ++i) {
    const double a = u[i], b = u[i + 1], mid = 0.5 * (a + b);
    double hloc = std::numeric_limits<double>::infinity();
    unsigned mask = 0;
    for (std::size_t j = 0; j < k.size(); ++j) {
      if (std::abs(mid - k[j].c) < 2.0 * k[j].h) {
        hloc = std::min(hloc, k[j].h);
        mask |= 1u << j;
      }
    }
    const int m = std::isfinite(hloc)
                      ? std::max(1, static_cast<int>(std::ceil((b - a) * cells_per_h / hloc - 1e-9)))
                      : 1;
    for (int p = 0; p < m; ++p)
      out.push_back({a + (b - a) * p / m, (p + 1 == m) ? b : a + (b - a) * (p + 1) / m, mask});
  }
  return out;
}

}  // namespace

namespace {

/// E of the square (2D, 4 daughters) or cube (3D, 8 daughters) pattern:
/// the integrand has the pattern's reflection symmetry in every axis, so E
/// is 2^Dim times the integral over the positive orthant [0, R]^Dim.
template <int Dim>
double gradient_error(double eps, double alpha, double h_over_dref, HCase which, const Quadrature& q) {
  using K = CubicSpline<Dim>;
  constexpr int kDaughters = 1 << Dim;
  constexpr double kShare = 1.0 / kDaughters;
  // Lengths in units of d_ref (header): h0 = h/d_ref, half side s = eps/2.
  const double h0 = h_over_dref;
  const double hx = (which == HCase::H0) ? h0 : alpha * h0;  // h(x)
  const double hp = 0.5 * (hx + h0);                         // symmetrised parent h
  const double hd = 0.5 * (hx + alpha * h0);                 // symmetrised daughter h
  const double s = 0.5 * eps;

  // Projections on every axis: parent at 0, daughters at +s and -s.
  const std::array<Projected, 3> proj{{{0.0, hp}, {s, hd}, {-s, hd}}};
  const double R = std::max(2.0 * hp, s + 2.0 * hd);
  const std::vector<Piece> pieces = make_pieces(proj, R, q.cells_per_h);

  const GaussLegendre gl(q.gauss_points);
  const std::size_t ng = gl.x.size();

  // Integrand: |grad W_n - sum_d share grad W_d|^2; grad W(x - x_j, h) = (x - x_j) F(r, h).
  const auto integrand = [&](const std::array<double, Dim>& x) {
    double r2 = 0;
    for (int a = 0; a < Dim; ++a) r2 += x[a] * x[a];
    const double fp = K::F(std::sqrt(r2), hp);
    std::array<double, Dim> g;
    for (int a = 0; a < Dim; ++a) g[a] = x[a] * fp;
    for (int d = 0; d < kDaughters; ++d) {
      std::array<double, Dim> dx;
      double d2 = 0;
      for (int a = 0; a < Dim; ++a) {
        dx[a] = x[a] - ((d >> a) & 1 ? -s : s);
        d2 += dx[a] * dx[a];
      }
      const double fd = kShare * K::F(std::sqrt(d2), hd);
      for (int a = 0; a < Dim; ++a) g[a] -= dx[a] * fd;
    }
    double e = 0;
    for (int a = 0; a < Dim; ++a) e += g[a] * g[a];
    return e;
  };

  // Tensor-product cells; a cell no kernel reaches is skipped: the parent
  // needs bit 0 on every axis, a daughter one of bits 1, 2 on every axis.
  double total = 0.0;
  std::array<const Piece*, Dim> cell{};
  std::array<double, Dim> x{};
  auto over_cells = [&](auto&& self, int axis) -> void {
    if (axis == Dim) {
      bool parent = true, daughter = true;
      for (int a = 0; a < Dim; ++a) {
        parent = parent && (cell[a]->mask & 1u);
        daughter = daughter && (cell[a]->mask & 6u);
      }
      if (!parent && !daughter) return;
      // Gauss points of the cell, axis by axis.
      double sum = 0.0;
      std::array<std::size_t, Dim> gi{};
      while (true) {
        double w = 1.0;
        for (int a = 0; a < Dim; ++a) {
          const double c = 0.5 * (cell[a]->a + cell[a]->b), hw = 0.5 * (cell[a]->b - cell[a]->a);
          x[a] = c + hw * gl.x[gi[a]];
          w *= gl.w[gi[a]] * hw;
        }
        sum += w * integrand(x);
        int a = Dim - 1;
        while (a >= 0 && gi[a] + 1 == ng) gi[a--] = 0;
        if (a < 0) break;
        ++gi[a];
      }
      total += sum;
      return;
    }
    for (const Piece& p : pieces) {
      cell[axis] = &p;
      self(self, axis + 1);
    }
  };
  over_cells(over_cells, 0);
  return static_cast<double>(1 << Dim) * total;
}

}  // namespace

double kernel_gradient_error(double eps, double alpha, double h_over_dref, HCase which, const Quadrature& q,
                             int dimension) {
  if (!(eps >= 0.0) || !(alpha > 0.0) || !(h_over_dref > 0.0))
    throw std::invalid_argument(
        "kernel_gradient_error: need eps >= 0, alpha > 0, h/d_ref > 0; got eps=" + std::to_string(eps) +
        " alpha=" + std::to_string(alpha) + " h_over_dref=" + std::to_string(h_over_dref));
  if (q.cells_per_h < 1 || q.gauss_points < 1 || q.gauss_points > 16)
    throw std::invalid_argument(
        "kernel_gradient_error: need cells_per_h >= 1, 1 <= gauss_points <= 16; got " +
        std::to_string(q.cells_per_h) + ", " + std::to_string(q.gauss_points));
  if (dimension == 2) return gradient_error<2>(eps, alpha, h_over_dref, which, q);
  if (dimension == 3) return gradient_error<3>(eps, alpha, h_over_dref, which, q);
  throw std::invalid_argument("kernel_gradient_error: dimension must be 2 or 3; got " +
                              std::to_string(dimension));
}

double grid_value(int i, double step) {
  const double inv = 1.0 / step;
  const double n = std::round(inv);
  if (n >= 1.0 && std::abs(n * step - 1.0) < 1e-12) return static_cast<double>(i) / n;
  return static_cast<double>(i) * step;
}

KernelErrorMap kernel_error_map(double h_over_dref, double step, const Quadrature& q, int dimension) {
  if (!(step > 0.0) || step > 1.0)
    throw std::invalid_argument("kernel_error_map: need 0 < step <= 1; got " + std::to_string(step));
  KernelErrorMap map;
  map.h_over_dref = h_over_dref;
  map.step = step;
  map.dimension = dimension;
  map.n = static_cast<int>(std::floor(1.0 / step + 1e-9));
  const std::size_t n = static_cast<std::size_t>(map.n);
  map.points.resize(n * n);
  const long total = static_cast<long>(n * n);
#if defined(_OPENMP)
#pragma omp parallel for schedule(dynamic, 4)
#endif
  for (long k = 0; k < total; ++k) {
    const int ie = static_cast<int>(k / map.n) + 1, ia = static_cast<int>(k % map.n) + 1;
    KernelErrorPoint& p = map.points[static_cast<std::size_t>(k)];
    p.epsilon = grid_value(ie, step);
    p.alpha = grid_value(ia, step);
    p.error_h0 = kernel_gradient_error(p.epsilon, p.alpha, h_over_dref, HCase::H0, q, dimension);
    p.error_alpha_h0 = kernel_gradient_error(p.epsilon, p.alpha, h_over_dref, HCase::AlphaH0, q, dimension);
  }
  return map;
}

std::optional<Selection> select_refinement_parameters(const KernelErrorMap& map, const SelectionRule& rule) {
  // Small slack so that grid values computed as i/n equal to a bound count.
  const double tol = 1e-12;
  std::optional<Selection> best;
  double best_e = std::numeric_limits<double>::infinity();
  for (const KernelErrorPoint& p : map.points) {
    if (p.alpha > rule.alpha_max + tol || p.epsilon < rule.eps_min - tol || p.epsilon > rule.eps_max + tol)
      continue;
    const double e = std::max(p.error_h0, p.error_alpha_h0);
    bool better = e < best_e;
    if (best && e == best_e) {
      const KernelErrorPoint& b = best->point;
      better =
          p.alpha < b.alpha || (p.alpha == b.alpha && std::abs(p.epsilon - 0.5) < std::abs(b.epsilon - 0.5));
    }
    if (better) {
      best_e = e;
      best = Selection{p, e < kFig1Threshold};
    }
  }
  return best;
}

}  // namespace sph::refine
