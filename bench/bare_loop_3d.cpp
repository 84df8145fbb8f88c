// The bare loop in 3D (bench/bare_loop.hpp): the plain scalar 3D SPH step of
// the same physics as the 2D one, on an n^3 column (h = 1.3 dx, cells of 2h,
// each particle's 3 x 3 rows of cells along z as contiguous ranges).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "bench/bare_loop.hpp"

namespace bare {

namespace {
struct V3 {
  double x = 0, y = 0, z = 0;
};
}  // namespace

Result run3d(int n, double dx, int steps, bool simd) {
  const double g = 9.81, rho0 = 1000, H = n * dx;
  const double c0 = std::sqrt(2 * g * H) / 0.1, B = c0 * c0 * rho0 / 7;
  const double h = 1.3 * dx, m = rho0 * dx * dx * dx, alpha = 0.1, cfl = 0.2;
  const double sigma = 1.0 / (std::numbers::pi * h * h * h);
  const auto nn = static_cast<std::size_t>(n);
  const std::size_t N = nn * nn * nn;
  std::vector<V3> x(N), v(N), vh(N), a(N);
  std::vector<double> rho(N), rhoh(N), drho(N, 0.0);
  for (std::size_t i = 0; i < nn; ++i)
    for (std::size_t j = 0; j < nn; ++j)
      for (std::size_t k = 0; k < nn; ++k) {
        const std::size_t q = (i * nn + j) * nn + k;
        x[q] = {(static_cast<double>(i) + 0.5) * dx, (static_cast<double>(j) + 0.5) * dx,
                (static_cast<double>(k) + 0.5) * dx};
        rho[q] = rho0 * std::pow(1 + rho0 * g * (H - x[q].z) / B, 1.0 / 7.0);
      }
  const double cs = 2 * h;
  std::vector<V3> sx(N), sv(N);
  std::vector<double> srho(N), sp(N), sc(N);
  std::vector<std::uint32_t> ord(N), start, fill;
  std::vector<std::int64_t> key(N);
  double pairs = 0;

  auto evaluate = [&]() {
    V3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const V3& p : x) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    const auto nx = static_cast<std::int64_t>((hi.x - lo.x) / cs) + 3;
    const auto ny = static_cast<std::int64_t>((hi.y - lo.y) / cs) + 3;
    const auto nz = static_cast<std::int64_t>((hi.z - lo.z) / cs) + 3;
    const auto nc = static_cast<std::size_t>(nx * ny * nz);
    start.assign(nc + 1, 0);
    for (std::size_t i = 0; i < N; ++i) {
      const auto cx = static_cast<std::int64_t>((x[i].x - lo.x) / cs) + 1;
      const auto cy = static_cast<std::int64_t>((x[i].y - lo.y) / cs) + 1;
      const auto cz = static_cast<std::int64_t>((x[i].z - lo.z) / cs) + 1;
      key[i] = (cx * ny + cy) * nz + cz;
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
    constexpr int kMax = 1024;
    std::vector<double> brx(kMax), bry(kMax), brz(kMax), br2(kMax);
    std::vector<std::int32_t> bj(kMax);
    for (std::int64_t cx = 1; cx < nx - 1; ++cx)
      for (std::int64_t cy = 1; cy < ny - 1; ++cy)
        for (std::int64_t cz = 1; cz < nz - 1; ++cz) {
          const auto c = static_cast<std::size_t>((cx * ny + cy) * nz + cz);
          for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
            const V3 xi = sx[k], vi = sv[k];
            const double rhoi = srho[k], pri = sp[k], ci = sc[k];
            double ax = 0, ay = 0, az = 0, dr = 0, mu_max = 0;
            auto pair = [&](std::uint32_t j, double rx, double ry, double rz, double r2) {
              const double r = std::sqrt(r2), q = r / h, t = 2 - q;
              const double F = q < 1 ? sigma / (h * h) * (-3.0 + 2.25 * q) : -sigma / h * 0.75 * t * t / r;
              const double vdx = (vi.x - sv[j].x) * rx + (vi.y - sv[j].y) * ry + (vi.z - sv[j].z) * rz;
              dr += m * vdx * F;
              const double mu = h * vdx / (r2 + 0.01 * h * h);
              mu_max = std::max(mu_max, std::abs(mu));
              const double pi = vdx < 0 ? -alpha * 0.5 * (ci + sc[j]) * mu / (0.5 * (rhoi + srho[j])) : 0.0;
              const double f = m * (pri + sp[j] + pi) * F;
              ax -= f * rx;
              ay -= f * ry;
              az -= f * rz;
            };
            int nb = 0;
            for (std::int64_t ox = -1; ox <= 1; ++ox)
              for (std::int64_t oy = -1; oy <= 1; ++oy) {
                const auto row = static_cast<std::size_t>(((cx + ox) * ny + cy + oy) * nz + cz);
                for (std::uint32_t j = start[row - 1]; j < start[row + 2]; ++j) {
                  const double rx = xi.x - sx[j].x, ry = xi.y - sx[j].y, rz = xi.z - sx[j].z;
                  const double r2 = rx * rx + ry * ry + rz * rz;
                  if (!simd) {
                    if (j != k && r2 < 4 * h * h) {
                      ++np;
                      pair(j, rx, ry, rz, r2);
                    }
                    continue;
                  }
                  if (nb < kMax) {
                    brx[static_cast<std::size_t>(nb)] = rx;
                    bry[static_cast<std::size_t>(nb)] = ry;
                    brz[static_cast<std::size_t>(nb)] = rz;
                    br2[static_cast<std::size_t>(nb)] = r2;
                    bj[static_cast<std::size_t>(nb)] = static_cast<std::int32_t>(j);
                    nb += (r2 < 4 * h * h) & (j != k);
                  }
                }
              }
            if (simd) {
              np += static_cast<std::size_t>(nb);
              const double* prx = brx.data();
              const double* pry = bry.data();
              const double* prz = brz.data();
              const double* pr2 = br2.data();
              const std::int32_t* pj = bj.data();
#pragma omp simd reduction(+ : ax, ay, az, dr) reduction(max : mu_max)
              for (int q = 0; q < nb; ++q) {
                const auto j = static_cast<std::size_t>(pj[q]);
                const double rx = prx[q], ry = pry[q], rz = prz[q], r2 = pr2[q];
                const double r = std::sqrt(r2), qq = r / h, t = 2 - qq;
                const double F =
                    qq < 1 ? sigma / (h * h) * (-3.0 + 2.25 * qq) : -sigma / h * 0.75 * t * t / r;
                const double vdx = (vi.x - sv[j].x) * rx + (vi.y - sv[j].y) * ry + (vi.z - sv[j].z) * rz;
                dr += m * vdx * F;
                const double mu = h * vdx / (r2 + 0.01 * h * h);
                mu_max = std::max(mu_max, std::abs(mu));
                const double pi = vdx < 0 ? -alpha * 0.5 * (ci + sc[j]) * mu / (0.5 * (rhoi + srho[j])) : 0.0;
                const double f = m * (pri + sp[j] + pi) * F;
                ax -= f * rx;
                ay -= f * ry;
                az -= f * rz;
              }
            }
            az -= g;
            const std::uint32_t i = ord[k];
            a[i] = {ax, ay, az};
            drho[i] = dr;
            dt_cv = std::min(dt_cv, h / (ci + mu_max));
            const double an = std::sqrt(ax * ax + ay * ay + az * az);
            if (an > 0) dt_f = std::min(dt_f, std::sqrt(h / an));
          }
        }
    pairs = static_cast<double>(np) / static_cast<double>(N);
    return cfl * std::min(dt_cv, dt_f);
  };

  double dt = evaluate();
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < steps; ++s) {
    for (std::size_t i = 0; i < N; ++i) {
      vh[i] = {v[i].x + 0.5 * dt * a[i].x, v[i].y + 0.5 * dt * a[i].y, v[i].z + 0.5 * dt * a[i].z};
      rhoh[i] = rho[i] + 0.5 * dt * drho[i];
      x[i] = {x[i].x + dt * vh[i].x, x[i].y + dt * vh[i].y, x[i].z + dt * vh[i].z};
      v[i] = {vh[i].x + 0.5 * dt * a[i].x, vh[i].y + 0.5 * dt * a[i].y, vh[i].z + 0.5 * dt * a[i].z};
      rho[i] = rhoh[i] + 0.5 * dt * drho[i];
    }
    const double dt_next = evaluate();
    for (std::size_t i = 0; i < N; ++i) {
      v[i] = {vh[i].x + 0.5 * dt * a[i].x, vh[i].y + 0.5 * dt * a[i].y, vh[i].z + 0.5 * dt * a[i].z};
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
  for (std::size_t i = 0; i < N; ++i) res.checksum += std::abs(a[i].x) + std::abs(a[i].y) + std::abs(a[i].z);
  return res;
}

}  // namespace bare
