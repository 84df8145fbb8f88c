// What the run measures for its outputs: the diagnostics row (conserved
// sums, counts per level, the run's counters), the surge front, the water
// height and the point probes. Each is a function of the owned particles
// and global reductions through the decomposition (collective), the same
// on every rank; app/outputs.hpp writes them.
#pragma once

#include <cstdint>
#include <vector>

#include "app/run_state.hpp"
#include "src/boundary.hpp"
#include "src/config.hpp"
#include "src/decomposition.hpp"
#include "src/particles.hpp"
#include "src/probes.hpp"

namespace sph::app {

/// diagnostics.csv's rows (app/outputs.hpp names the columns), with its
/// scratch kept between rows: no allocation per row.
template <int Dim>
class Diagnostics {
 public:
  /// `level_columns`: particles_level_0 .. level_columns - 1 (deeper levels
  /// counted in the last).
  explicit Diagnostics(int level_columns) : level_columns_(level_columns) {}
  /// Collective. The row of the state `s` (its step, time, dt, particle
  /// count, imbalance and counters; this rank's kRankSum parts) and of the
  /// owned particles: mass, kinetic energy, potential energy m g . (x -
  /// lower) with its sign, momentum, angular momentum, max speed, the
  /// count of each level. The sums run in storage order (round-off only).
  const std::vector<double>& row(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp,
                                 const Vec<Dim>& g, const Vec<Dim>& lower, const RunState& s);

 private:
  int level_columns_;
  std::vector<double> sums_, row_;
};

/// Collective. The surge front Z [m] (global max) as surge_front.csv writes
/// it: max_i (x_i + d_i/2) - output.surge_origin, d_i = h_i/(h/dx).
template <int Dim>
double surge_front(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp, const CaseConfig& cfg);

/// Collective. The water height [m] at x = xp (2D) or (xp, yp) (3D), global,
/// as water_height.csv writes it.
template <int Dim>
double water_height(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp, const Walls<Dim>& walls,
                    const CaseConfig& cfg, double xp, double yp);

/// Collective. The point probes (output.probes.points, in the case's order)
/// as points.csv writes them: the same on every rank, to the bit.
template <int Dim>
std::vector<ProbeValue<Dim>> point_probes(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp,
                                          const Walls<Dim>& walls, const CaseConfig& cfg);

}  // namespace sph::app
