// The three phases of one pair-loop evaluation (src/physics.hpp), in the
// order Runner::evaluate runs them: `share` stands in for the exchange of
// Antuono's gradient into the halo copies and the wall ghosts.
#pragma once

#include "src/physics.hpp"

namespace sph::testing {

template <int Dim, class Share>
StepLimits evaluate(PairLoop<Dim>& loop, ParticleSet<Dim>& ps, const CellList<Dim>& cells, const TaitEos& eos,
                    const typename ParticleSet<Dim>::V& g, Share&& share) {
  loop.prepare(ps, cells, eos, g);
  if (loop.needs_density_gradient()) {
    loop.density_gradient(ps);
    share();
  }
  return loop.forces(ps);
}

template <int Dim>
StepLimits evaluate(PairLoop<Dim>& loop, ParticleSet<Dim>& ps, const CellList<Dim>& cells, const TaitEos& eos,
                    const typename ParticleSet<Dim>::V& g) {
  return evaluate(loop, ps, cells, eos, g, [] {});
}

}  // namespace sph::testing
