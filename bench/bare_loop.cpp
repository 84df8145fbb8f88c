// The bare loop (bench/bare_loop.hpp): a plain scalar 2D SPH step.
#include "bench/bare_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

namespace bare {

namespace {
struct V2 {
  double x = 0, y = 0;
};
}  // namespace

Result run(int n, double dx, int steps, bool simd) {
  const double g = 9.81, rho0 = 1000, H = n * dx;
  const double c0 = std::sqrt(2 * g * H) / 0.1, B = c0 * c0 * rho0 / 7;
  const double h = 1.3 * dx, m = rho0 * dx * dx, alpha = 0.1, cfl = 0.2;
  const double sigma = 10.0 / (7.0 * std::numbers::pi) / (h * h);
  const std::size_t N = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  std::vector<V2> x(N), v(N), vh(N), a(N);
  std::vector<double> rho(N), rhoh(N), drho(N, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const std::size_t k =
          static_cast<std::size_t>(i) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j);
      x[k] = {(i + 0.5) * dx, (j + 0.5) * dx};
      rho[k] = rho0 * std::pow(1 + rho0 * g * (H - x[k].y) / B, 1.0 / 7.0);
    }
  // Cell-ordered copies and the cell list.
  const double cs = 2 * h;
  std::vector<V2> sx(N), sv(N);
  std::vector<double> srho(N), sp(N), sc(N);
  std::vector<std::uint32_t> ord(N), start, fill;
  std::vector<std::int64_t> key(N);
  double dt = 0;
  double pairs = 0;

  auto evaluate = [&]() {
    // Cells over the particles' bounding box plus one empty layer.
    double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
    for (std::size_t i = 0; i < N; ++i) {
      xmin = std::min(xmin, x[i].x), xmax = std::max(xmax, x[i].x);
      ymin = std::min(ymin, x[i].y), ymax = std::max(ymax, x[i].y);
    }
    const auto nx = static_cast<std::int64_t>((xmax - xmin) / cs) + 3;
    const auto ny = static_cast<std::int64_t>((ymax - ymin) / cs) + 3;
    const std::size_t nc = static_cast<std::size_t>(nx * ny);
    start.assign(nc + 1, 0);
    for (std::size_t i = 0; i < N; ++i) {
      const auto cx = static_cast<std::int64_t>((x[i].x - xmin) / cs) + 1;
      const auto cy = static_cast<std::int64_t>((x[i].y - ymin) / cs) + 1;
      key[i] = cx * ny + cy;
      ++start[static_cast<std::size_t>(key[i]) + 1];
    }
    for (std::size_t c = 0; c < nc; ++c) start[c + 1] += start[c];
    fill.assign(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < N; ++i)
      ord[fill[static_cast<std::size_t>(key[i])]++] = static_cast<std::uint32_t>(i);
    for (std::size_t k = 0; k < N; ++k) {
      const std::uint32_t i = ord[k];
      sx[k] = x[i];
      sv[k] = v[i];
      srho[k] = rho[i];
      sp[k] = B * (std::pow(rho[i] / rho0, 7.0) - 1) / (rho[i] * rho[i]);
      sc[k] = c0 * std::pow(rho[i] / rho0, 3.0);
    }
    double dt_cv = 1e300, dt_f = 1e300;
    std::size_t np = 0;
    for (std::int64_t cx = 1; cx < nx - 1; ++cx)
      for (std::int64_t cy = 1; cy < ny - 1; ++cy) {
        const std::int64_t c = cx * ny + cy;
        for (std::uint32_t k = start[static_cast<std::size_t>(c)]; k < start[static_cast<std::size_t>(c) + 1];
             ++k) {
          const V2 xi = sx[k], vi = sv[k];
          const double rhoi = srho[k], pri = sp[k], ci = sc[k];
          double ax = 0, ay = 0, dr = 0, mu_max = 0;
          if (simd) {
            // Neighbours compacted first (branch-free), then one SIMD loop
            // over them: lanes by position in the compacted list.
            constexpr int kMax = 512;
            alignas(64) double brx[kMax], bry[kMax], br2[kMax];
            alignas(64) std::int32_t bj[kMax];
            int nb = 0;
            for (std::int64_t ox = -1; ox <= 1; ++ox) {
              const auto row = static_cast<std::size_t>((cx + ox) * ny + cy);
              for (std::uint32_t j = start[row - 1]; j < start[row + 2] && nb < kMax; ++j) {
                const double rx = xi.x - sx[j].x, ry = xi.y - sx[j].y;
                const double r2 = rx * rx + ry * ry;
                brx[nb] = rx;
                bry[nb] = ry;
                br2[nb] = r2;
                bj[nb] = static_cast<std::int32_t>(j);
                nb += (r2 < 4 * h * h) & (j != k);
              }
            }
            np += static_cast<std::size_t>(nb);
#pragma omp simd reduction(+ : ax, ay, dr) reduction(max : mu_max)
            for (int q = 0; q < nb; ++q) {
              const auto j = static_cast<std::size_t>(bj[q]);
              const double rx = brx[q], ry = bry[q], r2 = br2[q];
              const double r = std::sqrt(r2), qq = r / h, t = 2 - qq;
              const double F = qq < 1 ? sigma / (h * h) * (-3.0 + 2.25 * qq) : -sigma / h * 0.75 * t * t / r;
              const double vx = vi.x - sv[j].x, vy = vi.y - sv[j].y;
              const double vdx = vx * rx + vy * ry;
              dr += m * vdx * F;
              const double mu = h * vdx / (r2 + 0.01 * h * h);
              mu_max = std::max(mu_max, std::abs(mu));
              const double pi = vdx < 0 ? -alpha * 0.5 * (ci + sc[j]) * mu / (0.5 * (rhoi + srho[j])) : 0.0;
              const double f = m * (pri + sp[j] + pi) * F;
              ax -= f * rx;
              ay -= f * ry;
            }
          } else {
            for (std::int64_t ox = -1; ox <= 1; ++ox) {
              const auto row = static_cast<std::size_t>((cx + ox) * ny + cy);
              for (std::uint32_t j = start[row - 1]; j < start[row + 2]; ++j) {
                if (j == k) continue;
                const double rx = xi.x - sx[j].x, ry = xi.y - sx[j].y;
                const double r2 = rx * rx + ry * ry;
                if (r2 >= 4 * h * h) continue;
                ++np;
                const double r = std::sqrt(r2), q = r / h;
                const double F =
                    q < 1 ? sigma / (h * h) * (-3.0 + 2.25 * q) : -sigma / h * 0.75 * (2 - q) * (2 - q) / r;
                const double vx = vi.x - sv[j].x, vy = vi.y - sv[j].y;
                const double vdx = vx * rx + vy * ry;
                dr += m * vdx * F;
                double pi = 0;
                const double mu = h * vdx / (r2 + 0.01 * h * h);
                mu_max = std::max(mu_max, std::abs(mu));
                if (vdx < 0) pi = -alpha * 0.5 * (ci + sc[j]) * mu / (0.5 * (rhoi + srho[j]));
                const double f = m * (pri + sp[j] + pi) * F;
                ax -= f * rx;
                ay -= f * ry;
              }
            }
          }
          ay -= g;
          const std::uint32_t i = ord[k];
          a[i] = {ax, ay};
          drho[i] = dr;
          dt_cv = std::min(dt_cv, h / (ci + mu_max));
          const double an = std::sqrt(ax * ax + ay * ay);
          if (an > 0) dt_f = std::min(dt_f, std::sqrt(h / an));
        }
      }
    pairs = static_cast<double>(np) / static_cast<double>(N);
    return cfl * std::min(dt_cv, dt_f);
  };

  dt = evaluate();
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < N; ++i) {
      vh[i] = {v[i].x + 0.5 * dt * a[i].x, v[i].y + 0.5 * dt * a[i].y};
      rhoh[i] = rho[i] + 0.5 * dt * drho[i];
      x[i] = {x[i].x + dt * vh[i].x, x[i].y + dt * vh[i].y};
      v[i] = {vh[i].x + 0.5 * dt * a[i].x, vh[i].y + 0.5 * dt * a[i].y};
      rho[i] = rhoh[i] + 0.5 * dt * drho[i];
    }
    const double dt_next = evaluate();
    for (std::size_t i = 0; i < N; ++i) {
      v[i] = {vh[i].x + 0.5 * dt * a[i].x, vh[i].y + 0.5 * dt * a[i].y};
      rho[i] = rhoh[i] + 0.5 * dt * drho[i];
    }
    dt = dt_next;
  }
  Result res;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.particles = N;
  res.steps = steps;
  res.rate = static_cast<double>(N) * steps / res.seconds;
  res.pairs_per_particle = pairs;
  for (std::size_t i = 0; i < N; ++i) res.checksum += std::abs(a[i].x) + std::abs(a[i].y);
  return res;
}

}  // namespace bare
