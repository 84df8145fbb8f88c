// Whether a particle state read from a file is one a run can continue from:
// the checks a restart makes after reading a checkpoint (docs/hpc.md,
// "Checkpoints and restart"), beside the checksums, which say the file holds
// what was written, and for the older formats, which have none.
//
// A particle is refused when
//   - its smoothing length is not in (0, h_max] (the case's largest, on
//     which the halo width is based; 1e-12 relative slack as the runner's
//     own check);
//   - a position component is not finite, or lies outside the tank: on a
//     periodic axis outside [lower, upper) (every move wraps into it), on a
//     wall or open side more than the particle's smoothing length behind
//     the plane (a run leaves it at most the particle shift's 0.1 h behind:
//     the wall guard and the outflow act before the shift);
//   - a velocity, acceleration or density-rate component is not finite;
//   - its mass or density is not finite and positive;
//   - its level is above the deepest level the case can reach;
//   - its kind is not one an owned particle has (fluid).
// Two owned entries with the same id are found by find_duplicate_id.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "src/boundary.hpp"
#include "src/particles.hpp"

namespace sph {

template <int Dim>
struct StateBounds {
  Walls<Dim> walls;   ///< the tank's planes and side types
  double h_max = 0;   ///< the case's largest smoothing length [m]
  int max_level = 0;  ///< the deepest level a particle can reach
};

/// The first problem found with an owned entry.
struct Unphysical {
  std::size_t index = 0;  ///< owned entry
  std::string field;      ///< dataset name: "position", "smoothing_length", ...
  int component = -1;     ///< 0 .. Dim-1 for a vector field, else -1
  double value = 0;
  std::string reason;  ///< "is not finite", "is not positive", ...
};

namespace state_check_detail {

inline std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

template <int Dim>
std::optional<Unphysical> position_problem(std::size_t i, const Vec<Dim>& x, double h, const Walls<Dim>& w) {
  for (int d = 0; d < Dim; ++d) {
    const double xd = x[d];
    if (!std::isfinite(xd)) return Unphysical{i, "position", d, xd, "is not finite"};
    if (w.periodic(d)) {
      if (xd < w.lower[d] || xd >= w.upper[d])
        return Unphysical{
            i, "position", d, xd,
            "is outside the periodic axis [" + number(w.lower[d]) + ", " + number(w.upper[d]) + ")"};
      continue;
    }
    for (int s = 0; s < 2; ++s)
      if (w.distance(x, d, s) < -h)
        return Unphysical{i, "position", d, xd,
                          "is more than its smoothing length " + number(h) + " m beyond the side " +
                              std::string(1, "xyz"[d]) + (s == 0 ? "_min" : "_max") + " at " +
                              number(w.plane(d, s)) + " m"};
  }
  return std::nullopt;
}

template <int Dim>
std::optional<Unphysical> vector_not_finite(std::size_t i, const char* field, const Vec<Dim>& v) {
  for (int d = 0; d < Dim; ++d)
    if (!std::isfinite(v[d])) return Unphysical{i, field, d, v[d], "is not finite"};
  return std::nullopt;
}

/// The problem with owned entry i, if any (the order of the header's list).
template <int Dim>
std::optional<Unphysical> problem(const ParticleSet<Dim>& ps, std::size_t i, const StateBounds<Dim>& b) {
  const double h = ps.h[i];
  if (!(std::isfinite(h) && h > 0))
    return Unphysical{i, "smoothing_length", -1, h, "is not finite and positive"};
  if (h > b.h_max * (1 + 1e-12))
    return Unphysical{i, "smoothing_length", -1, h,
                      "exceeds the case's largest smoothing length h_max = " + number(b.h_max) + " m"};
  if (auto p = position_problem(i, ps.x[i], h, b.walls)) return p;
  if (auto p = vector_not_finite<Dim>(i, "velocity", ps.v[i])) return p;
  if (!(std::isfinite(ps.m[i]) && ps.m[i] > 0))
    return Unphysical{i, "mass", -1, ps.m[i], "is not finite and positive"};
  if (!(std::isfinite(ps.rho[i]) && ps.rho[i] > 0))
    return Unphysical{i, "density", -1, ps.rho[i], "is not finite and positive"};
  if (ps.level[i] > b.max_level)
    return Unphysical{i, "level", -1, static_cast<double>(ps.level[i]),
                      "is deeper than the case's deepest level " + std::to_string(b.max_level)};
  if (ps.kind[i] != static_cast<std::uint8_t>(Kind::Fluid))
    return Unphysical{i, "kind", -1, static_cast<double>(ps.kind[i]),
                      "is not the kind of an owned particle (0, fluid)"};
  if (auto p = vector_not_finite<Dim>(i, "acceleration", ps.a[i])) return p;
  if (!std::isfinite(ps.drho[i])) return Unphysical{i, "density_rate", -1, ps.drho[i], "is not finite"};
  return std::nullopt;
}

}  // namespace state_check_detail

/// The first owned entry (in storage order) whose state is unphysical, as
/// the header says. One threaded pass, then the details of the first.
template <int Dim>
std::optional<Unphysical> find_unphysical(const ParticleSet<Dim>& ps, const StateBounds<Dim>& b) {
  const auto n = static_cast<std::int64_t>(ps.n_owned);
  std::int64_t first = n;
#pragma omp parallel for schedule(static) reduction(min : first)
  for (std::int64_t i = 0; i < n; ++i)
    if (state_check_detail::problem(ps, static_cast<std::size_t>(i), b)) first = std::min(first, i);
  if (first == n) return std::nullopt;
  return state_check_detail::problem(ps, static_cast<std::size_t>(first), b);
}

/// Two owned entries with the same id (the smallest such id; the lower index
/// first), or nothing. Sorts a copy of the ids: O(n log n), 8 B per entry.
template <int Dim>
std::optional<std::pair<std::size_t, std::size_t>> find_duplicate_id(const ParticleSet<Dim>& ps) {
  std::vector<std::uint64_t> ids(ps.id.begin(), ps.id.begin() + static_cast<std::ptrdiff_t>(ps.n_owned));
  std::sort(ids.begin(), ids.end());
  const auto dup = std::adjacent_find(ids.begin(), ids.end());
  if (dup == ids.end()) return std::nullopt;
  std::optional<std::size_t> first;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (ps.id[i] != *dup) continue;
    if (first) return std::pair{*first, i};
    first = i;
  }
  return std::nullopt;  // not reached: the id is there twice
}

}  // namespace sph
