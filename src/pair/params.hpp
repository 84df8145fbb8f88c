// The parameters of every pair term, one member per term's own struct
// (declared in the term's file, src/pair/). The case holds them as they are
// (CaseConfig::physics, bound to their keys by src/config/case_schema.cpp);
// src/case_params.hpp adds what the tank and the resolution give (the wall
// planes, h/dx).
#pragma once

#include "src/pair/artificial_viscosity.hpp"
#include "src/pair/density_diffusion.hpp"
#include "src/pair/laminar_viscosity.hpp"
#include "src/pair/pressure.hpp"
#include "src/pair/shifting.hpp"
#include "src/pair/wall_repulsion.hpp"

namespace sph {

struct PhysicsParams {
  ArtificialViscosityParams viscosity;
  LaminarViscosityParams laminar;
  DensityDiffusionParams diffusion;
  KernelCorrectionParams correction;
  ShiftingParams shifting;
  WallRepulsionParams repulsion;
  /// resolution.h_over_dx: a particle's spacing is h / h_over_dx (the shift's
  /// tensile term, the wall repulsion's r0).
  double h_over_dx = 0.0;
};

}  // namespace sph
