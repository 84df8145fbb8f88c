// Time integration: kick-drift-kick leapfrog (velocity Verlet), one force
// evaluation per step, with a predicted velocity and density for the
// evaluation (as in Gadget-2, Springel 2005, sec. 4; Monaghan 2005, sec. 11):
//   v^{n+1/2}   = v^n   + dt/2 a^n,     rho^{n+1/2} = rho^n + dt/2 drho^n
//   x^{n+1}     = x^n   + dt v^{n+1/2}
//   v*          = v^{n+1/2} + dt/2 a^n, rho* = rho^{n+1/2} + dt/2 drho^n   (evaluation state)
//   a^{n+1}, drho^{n+1} = f(x^{n+1}, v*, rho*)
//   v^{n+1}     = v^{n+1/2} + dt/2 a^{n+1},  rho^{n+1} = rho^{n+1/2} + dt/2 drho^{n+1}
// The state carried between steps (x, v, rho, a, drho, dt) is what a
// checkpoint stores. Time step (Monaghan 1992; Morris et al. 1997):
//   dt = cfl * min( min_i h_i/(c_i + max_j |mu_ij|), min_i sqrt(h_i/|a_i|) ) ,
//   and <= 0.125 min_i h_i^2/nu with laminar viscosity.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "src/boundary.hpp"
#include "src/eos.hpp"
#include "src/particles.hpp"
#include "src/physics.hpp"

namespace sph {

template <int Dim>
struct Integrator {
  /// First half kick and drift of the owned particles.
  static void kick_drift(ParticleSet<Dim>& ps, double dt) {
    const double half = 0.5 * dt;
    const auto n = static_cast<std::int64_t>(ps.n_owned);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      ps.vh[i] = ps.v[i] + half * ps.a[i];
      ps.rhoh[i] = ps.rho[i] + half * ps.drho[i];
      ps.x[i] += dt * ps.vh[i];
    }
  }
  /// Second half kick from the half-step state with the rates in a, drho:
  /// v = v^{n+1/2} + dt/2 a, rho = rho^{n+1/2} + dt/2 drho, p = p(rho).
  /// With a^n it is the prediction for the evaluation (v*, rho*), with
  /// a^{n+1} the state at n+1: one formula, two uses (Runner::step).
  static void kick(ParticleSet<Dim>& ps, double dt, const TaitEos& eos) {
    const double half = 0.5 * dt;
    const auto n = static_cast<std::int64_t>(ps.n_owned);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      ps.v[i] = ps.vh[i] + half * ps.a[i];
      ps.rho[i] = ps.rhoh[i] + half * ps.drho[i];
      ps.p[i] = eos.pressure(ps.rho[i]);
    }
  }
  /// A particle of a blown-up state: what is wrong and where.
  struct BadParticle {
    std::size_t index = 0;
    const char* field = "";  ///< "position", "velocity", "density"
    int component = -1;      ///< of a vector field, else -1
    double value = 0;
  };
  /// The first owned particle (in storage order) after kick_drift whose
  /// position x^{n+1} or velocity v^{n+1/2} is not finite, or whose density
  /// rho^{n+1/2} is not finite or outside [rho_min, rho_max]. One pass.
  static std::optional<BadParticle> find_blowup(const ParticleSet<Dim>& ps, double rho_min, double rho_max) {
    // The first bad index by a threaded scan, then its details.
    const auto n = static_cast<std::int64_t>(ps.n_owned);
    std::int64_t first = n;
#pragma omp parallel for schedule(static) reduction(min : first)
    for (std::int64_t i = 0; i < n; ++i) {
      bool ok = ps.rhoh[i] >= rho_min && ps.rhoh[i] <= rho_max;
      for (int d = 0; d < Dim; ++d) ok = ok && std::isfinite(ps.vh[i][d]) && std::isfinite(ps.x[i][d]);
      if (!ok) first = std::min(first, i);
    }
    for (auto i = static_cast<std::size_t>(first); i < ps.n_owned; ++i) {
      for (int d = 0; d < Dim; ++d) {
        if (!std::isfinite(ps.vh[i][d])) return BadParticle{i, "velocity", d, ps.vh[i][d]};
        if (!std::isfinite(ps.x[i][d])) return BadParticle{i, "position", d, ps.x[i][d]};
      }
      const double r = ps.rhoh[i];
      if (!(r >= rho_min && r <= rho_max)) return BadParticle{i, "density", -1, r};
    }
    return std::nullopt;
  }
  /// The next time step from the (global) limits.
  static double time_step(const StepLimits& lim, double cfl) {
    return std::min(cfl * std::min(lim.dt_cv, lim.dt_force), 0.125 * lim.dt_visc);
  }
  /// Wraps owned positions on periodic axes into [lower, upper) (wrap_periodic).
  static void wrap_periodic(ParticleSet<Dim>& ps, const Walls<Dim>& w) {
    bool any = false;
    for (int d = 0; d < Dim; ++d) any = any || w.periodic(d);
    if (!any) return;
    const auto n = static_cast<std::int64_t>(ps.n_owned);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) sph::wrap_periodic(ps.x[i], w);
  }
  /// Removes the owned particles that left the tank through an open side
  /// (beyond the plane of a side of type open). Returns how many and their mass.
  struct Outflow {
    std::uint64_t count = 0;
    double mass = 0;
  };
  static Outflow remove_outflow(ParticleSet<Dim>& ps, const Walls<Dim>& w) {
    Outflow out;
    bool open = false;
    for (int d = 0; d < Dim; ++d)
      for (int s = 0; s < 2; ++s) open = open || w.type[d][s] == BoundaryType::Open;
    if (!open) return out;
    // The first particle beyond an open side (threaded scan), then the
    // removal in storage order from there (mass summed in that order).
    const auto n = static_cast<std::int64_t>(ps.n_owned);
    auto left = [&](std::size_t i) {
      for (int d = 0; d < Dim; ++d)
        for (int s = 0; s < 2; ++s)
          if (w.type[d][s] == BoundaryType::Open && w.distance(ps.x[i], d, s) < 0) return true;
      return false;
    };
    std::int64_t first = n;
#pragma omp parallel for schedule(static) reduction(min : first)
    for (std::int64_t i = 0; i < n; ++i)
      if (left(static_cast<std::size_t>(i))) first = std::min(first, i);
    if (first == n) return out;
    std::vector<char> gone(ps.n_owned, 0);
    for (auto i = static_cast<std::size_t>(first); i < ps.n_owned; ++i) {
      if (!left(i)) continue;
      gone[i] = 1;
      ++out.count;
      out.mass += ps.m[i];
    }
    ps.remove_owned(gone);
    return out;
  }
  /// Last line of defence: a fluid particle found behind a wall plane is
  /// reflected back and its normal velocity reversed. Returns how many were.
  /// The physics (mirror ghosts) should keep this at zero; tests assert it.
  static std::uint64_t enforce_walls(ParticleSet<Dim>& ps, const Walls<Dim>& w) {
    std::uint64_t n = 0;
    const auto n_owned = static_cast<std::int64_t>(ps.n_owned);
#pragma omp parallel for schedule(static) reduction(+ : n)
    for (std::int64_t i = 0; i < n_owned; ++i) {
      for (int d = 0; d < Dim; ++d) {
        for (int s = 0; s < 2; ++s) {
          if (!w.is_wall(d, s) || w.distance(ps.x[i], d, s) >= 0) continue;
          ps.x[i][d] = 2.0 * w.plane(d, s) - ps.x[i][d];
          ps.vh[i][d] = -ps.vh[i][d];
          ps.v[i][d] = -ps.v[i][d];
          ++n;
        }
      }
    }
    return n;
  }
};

}  // namespace sph
