// What the domain decomposition (mpi/decomposition.hpp) sees of a case: the
// block grid, from the tank box and its periodic axes, the interaction range
// 2 h_max (the neighbour-cell side the blocks are made of) and
// decomposition.block_cells; and the initial scene's positions with their
// cost. The run (app/runner.cpp) and the dry run (`splitsph plan`,
// app/plan_cmd.cpp) both take them from here.
#pragma once

#include <functional>

#include "mpi/decomposition.hpp"
#include "src/case_params.hpp"
#include "src/kernel.hpp"
#include "src/scene.hpp"

namespace sph::app {

/// The interaction range of a case [m]: the kernel support of its largest h.
template <int Dim>
double interaction_range(const CaseConfig& cfg) {
  return CubicSpline<Dim>::support * max_smoothing_length(cfg);
}

template <int Dim>
mpi::BlockGeometry<Dim> block_geometry(const CaseConfig& cfg) {
  const Walls<Dim> walls = make_walls<Dim>(cfg);
  mpi::BlockGeometry<Dim> geo;
  geo.lower = walls.lower;
  geo.upper = walls.upper;
  // The case's schema has checked the tank against the kernel support
  // (src/config/case_schema.cpp).
  for (int d = 0; d < Dim; ++d) geo.periodic[static_cast<std::size_t>(d)] = walls.periodic(d);
  geo.min_cell = interaction_range<Dim>(cfg);
  geo.block_cells = cfg.decomposition.block_cells;
  geo.partitioner = cfg.decomposition.partitioner == PartitionerChoice::Hilbert ? mpi::Partitioner::kHilbert
                                                                                : mpi::Partitioner::kMetis;
  return geo;
}

/// The initial scene's particles as the first partition weighs them: each
/// position with cost 1 (no evaluation has measured one yet), in id order.
template <int Dim>
void visit_scene_costs(const CaseConfig& cfg, const TaitEos& eos,
                       const std::function<void(const Vec<Dim>&, double)>& visit) {
  enumerate_scene<Dim>(cfg, eos, [&](const SceneParticle<Dim>& p) { visit(p.x, 1.0); });
}

}  // namespace sph::app
