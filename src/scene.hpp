// Initial particles of a case: fluid blocks on lattices (rectangles; circles
// as concentric rings or lattice points), hydrostatic or zero initial
// pressure, global ids in generation order (block, then lattice order).
#pragma once

#include <functional>

#include "src/config.hpp"
#include "src/eos.hpp"
#include "src/particles.hpp"

namespace sph {

/// One particle of the scene, before it is stored.
template <int Dim>
struct SceneParticle {
  std::uint64_t id;
  Vec<Dim> x, v;
  double m, rho, h;
  int level = 0;
};

/// Calls f(p) for every particle of the case, in id order. Deterministic and
/// the same on every rank.
template <int Dim>
void enumerate_scene(const CaseConfig& c, const TaitEos& eos,
                     const std::function<void(const SceneParticle<Dim>&)>& f);

/// Appends the scene's particles for which keep(x) is true as owned particles.
template <int Dim>
void build_scene(const CaseConfig& c, const TaitEos& eos, ParticleSet<Dim>& ps,
                 const std::function<bool(const Vec<Dim>&)>& keep);

/// The number of particles enumerate_scene() makes, estimated from the
/// blocks' sizes without enumerating them (circles by their area), as a
/// double so that an absurd case cannot overflow.
double estimate_particle_count(const CaseConfig& c);

/// The largest smoothing length of the scene [m].
double max_smoothing_length(const CaseConfig& c);

/// Whether enumerate_scene() makes any particle of block b (a lattice circle
/// or sphere of radius below dx/2 makes none).
bool block_has_particles(const BlockSpec& b);

/// The number of blocks of the domain decomposition (edges of block_cells
/// kernel supports of h_max), estimated from the tank alone for the memory
/// check before the decomposition exists.
double estimate_block_count(const CaseConfig& c);

TaitEos make_eos(const CaseConfig& c);

}  // namespace sph
