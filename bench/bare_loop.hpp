// The bare loop: the plain scalar gather loop of splitsph's unrefined 2D
// physics, written as directly as possible, as the baseline a code's
// throughput is compared with (bench/bench_throughput reports the ratio).
//
// Same physics as the dam break: cubic spline (h = 1.3 dx), continuity,
// momentum with p/rho^2 terms, Monaghan's artificial viscosity (alpha 0.1),
// Tait (gamma 7, M = 0.1 of sqrt(2 g H)), kick-drift-kick with one force
// evaluation per step, CFL dt. Neighbours: cells of 2h rebuilt every step
// by a counting sort with the fields copied into cell order, 3x3 cells.
// No walls, no halo, no outputs: an H x H column at rest in free space.
#pragma once

#include <cstddef>

namespace bare {

struct Result {
  std::size_t particles = 0;
  int steps = 0;
  double seconds = 0;             ///< wall time of the steps (set-up excluded)
  double rate = 0;                ///< particle-steps per second
  double pairs_per_particle = 0;  ///< true neighbours per particle (last step)
  double checksum = 0;            ///< sum of |a|: keeps the loop from being optimised away
};

/// Runs `steps` steps of an n x n column at spacing dx. With simd, the pair
/// loop compacts each particle's neighbours into buffers and runs one
/// `omp simd` loop over them (gathers of the neighbours' fields): the
/// vectorised variant weighed in docs/performance.md, "The bare loop".
Result run(int n, double dx, int steps, bool simd = false);
/// The same in 3D on an n x n x n column (bench/bare_loop_3d.cpp).
Result run3d(int n, double dx, int steps, bool simd = false);

}  // namespace bare
