// Tank boundaries: walls by mirror (ghost) particles, per side no-slip or
// free-slip, corners by double mirrors; open sides; periodic axes (their
// images come from the decomposition's halo, not from here).
//
// Ghost of particle j across a set S of walls (one per axis, |S| = 1 or, at a
// corner, 2 in 2D):
//   position  x_g[d] = 2 w_d - x_j[d] for every d in S;
//   velocity  the normal components reversed (impermeable wall): this is the
//             velocity of the continuity equation and of the pressure terms.
//             The viscous terms (artificial and laminar viscosity) see
//             `vvisc`: reflected across each wall of S in turn with that
//             wall's rule, free-slip reversing the normal component, no-slip
//             all of them (zero velocity at the wall; Libersky et al. 1993).
//             At a no-slip corner the double mirror thus keeps v, so that the
//             interpolated velocity vanishes on both walls. Imposing no-slip
//             only in the viscous terms follows Adami, Hu & Adams (2012):
//             reversing the tangential velocity in the continuity equation
//             too makes a spurious density source from the tangential
//             velocity gradient along the wall, and a tank at rest with
//             alpha = 0.1 then goes unstable after ~1 s (measured);
//   pressure  p_g = p_j + rho_j g.(x_g - x_j): the hydrostatic part is
//             extrapolated so that a fluid at rest is in equilibrium at the
//             wall (as Adami et al. 2012 do for dummy particles), and the
//             density follows from the equation of state; m, h as j.
#pragma once

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

#include "src/boundary_type.hpp"
#include "src/eos.hpp"
#include "src/particles.hpp"

namespace sph {

template <int Dim>
struct Walls {
  using V = Vec<Dim>;
  V lower = V::Zero(), upper = V::Zero();
  std::array<std::array<BoundaryType, 2>, Dim> type{};

  bool is_wall(int d, int s) const {
    return type[d][s] == BoundaryType::NoSlip || type[d][s] == BoundaryType::FreeSlip;
  }
  bool periodic(int d) const { return type[d][0] == BoundaryType::Periodic; }
  double plane(int d, int s) const { return s == 0 ? lower[d] : upper[d]; }
  /// Signed distance of x inside the wall (d, s): > 0 inside the tank.
  double distance(const V& x, int d, int s) const { return s == 0 ? x[d] - lower[d] : upper[d] - x[d]; }
};

/// Wraps x into [lower, upper) on the periodic axes of w, for a point at most
/// one period outside. The one periodic wrap of the code (time step, split).
/// x = lower - tiny gives x + L, which can round to upper: that is lower.
template <int Dim>
void wrap_periodic(Vec<Dim>& x, const Walls<Dim>& w) {
  for (int d = 0; d < Dim; ++d) {
    if (!w.periodic(d)) continue;
    const double L = w.upper[d] - w.lower[d];
    double& xd = x[d];
    if (xd >= w.upper[d])
      xd -= L;
    else if (xd < w.lower[d])
      xd += L;
    if (xd >= w.upper[d]) xd = w.lower[d];
  }
}

/// Appends mirror ghosts of every entry [0, n_local()) within `range` of a
/// wall (range = support radius 2 h_max). Entries must have p set. The
/// ghosts of entry j follow those of j - 1 (the order of a serial append),
/// made by two threaded passes: count per entry, then fill.
template <int Dim>
void add_wall_ghosts(ParticleSet<Dim>& ps, const Walls<Dim>& walls, double range, const TaitEos& eos,
                     const Vec<Dim>& g, bool mirror_gradient = false) {
  using V = Vec<Dim>;
  const std::size_t n = ps.n_local();
  ps.resize(n);
  ps.vvisc.clear();
  // The walls entry j is near (at most one per axis) as a mask of sides:
  // bit d set with side[d]; the ghosts are the non-empty subsets of them.
  auto near_walls = [&](std::size_t j, std::array<int, Dim>& side) {
    unsigned axes = 0;
    for (int d = 0; d < Dim; ++d) {
      side[d] = -1;
      for (int s = 0; s < 2; ++s)
        if (walls.is_wall(d, s) && walls.distance(ps.x[j], d, s) < range) side[d] = s;
      if (side[d] >= 0) axes |= 1u << d;
    }
    return axes;
  };
  // first[j]: index of entry j's first ghost, minus n. The calling thread's
  // scratch, shared by reference with the team (no allocation per step).
  thread_local std::vector<std::uint32_t> scratch;
  std::vector<std::uint32_t>& first = scratch;
  first.resize(n + 1);
  const auto nn = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static)
  for (std::int64_t j = 0; j < nn; ++j) {
    std::array<int, Dim> side;
    const unsigned axes = near_walls(static_cast<std::size_t>(j), side);
    first[static_cast<std::size_t>(j) + 1] = (1u << std::popcount(axes)) - 1;  // non-empty subsets
  }
  first[0] = 0;
  for (std::size_t j = 0; j < n; ++j) first[j + 1] += first[j];
  if (first[n] == 0) return;
  ps.resize(n + first[n]);
  ps.vvisc.resize(first[n]);
#pragma omp parallel for schedule(static)
  for (std::int64_t jj = 0; jj < nn; ++jj) {
    const auto j = static_cast<std::size_t>(jj);
    if (first[j + 1] == first[j]) continue;
    std::array<int, Dim> side;
    const unsigned axes = near_walls(j, side);
    std::size_t k = n + first[j];
    for (unsigned mask = 1; mask < (1u << Dim); ++mask) {
      if ((mask & axes) != mask) continue;
      const unsigned code = ids::ghost_code<Dim>(mask, side);
      V xg = ps.x[j];
      V vg = ps.v[j];
      V vv = ps.v[j];
      for (int d = 0; d < Dim; ++d) {
        if (!(mask & (1u << d))) continue;
        xg[d] = 2.0 * walls.plane(d, side[d]) - xg[d];
        vg[d] = -vg[d];
        if (walls.type[d][side[d]] == BoundaryType::NoSlip)
          vv = -vv;
        else
          vv[d] = -vv[d];
      }
      const double pg = ps.p[j] + ps.rho[j] * g.dot(xg - ps.x[j]);
      ps.copy_entry(j, k);
      // Density gradient (Antuono's diffusion): the ghost's density is the
      // hydrostatic part continued and the rest mirrored, so its gradient is
      // G_H + R (grad_j - G_H), G_H = rho_j g / c_j^2, R the reflection.
      if (mirror_gradient) {
        const double cj = eos.sound_speed(ps.rho[j]);
        const V gh = (ps.rho[j] / (cj * cj)) * g;
        V gr = ps.grad_rho[j] - gh;
        for (int d = 0; d < Dim; ++d)
          if (mask & (1u << d)) gr[d] = -gr[d];
        ps.grad_rho[k] = gr + gh;
      }
      ps.id[k] = ids::ghost(ps.id[j], code);
      ps.x[k] = xg;
      ps.v[k] = vg;
      ps.vvisc[k - n] = vv;
      ps.p[k] = pg;
      ps.rho[k] = eos.density(pg);
      ps.kind[k] = static_cast<std::uint8_t>(Kind::WallGhost);
      ++k;
    }
  }
}

}  // namespace sph
