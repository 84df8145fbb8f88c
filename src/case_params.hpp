// The case (src/config.hpp, the YAML layer) -> the physics' own parameter
// types: the tank's walls, the pair loop's parameters and the refinement parameters. The one place where
// the two meet, so that src/boundary.hpp and src/refine/refine.hpp do not
// include the configuration.
#pragma once

#include <cstddef>

#include "src/boundary.hpp"
#include "src/config.hpp"
#include "src/physics.hpp"
#include "src/refine/refine.hpp"

namespace sph {

/// The tank box and the type of each side (tank.lower/upper, tank.boundaries).
template <int Dim>
Walls<Dim> make_walls(const CaseConfig& c) {
  Walls<Dim> w;
  for (int d = 0; d < Dim; ++d) {
    w.lower[d] = c.lower[static_cast<std::size_t>(d)];
    w.upper[d] = c.upper[static_cast<std::size_t>(d)];
    w.type[d] = c.boundary[static_cast<std::size_t>(d)];
  }
  return w;
}

/// The pair loop's parameters: the case's (CaseConfig::physics), h/dx, and a
/// repelling plane for every wall side of `walls`.
template <int Dim>
PhysicsParams make_physics_params(const CaseConfig& c, const Walls<Dim>& walls) {
  PhysicsParams p = c.physics;
  p.h_over_dx = c.h_over_dx;
  for (int d = 0; d < Dim; ++d)
    for (int s = 0; s < 2; ++s)
      if (walls.is_wall(d, s))
        p.repulsion.planes.push_back(WallPlane{d, walls.plane(d, s), s == 0 ? 1.0 : -1.0});
  return p;
}

namespace refine {
/// Params from the case (refinement.*, d_ref0 = resolution.dx; a block's own
/// dx is not a refinement level).
Params make_params(const CaseConfig& c);
}  // namespace refine

}  // namespace sph
