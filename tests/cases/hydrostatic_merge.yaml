# Merging inside water at rest creates no flow (ctest merge_tank,
# tests/merge_tank.sh): the tank at rest (cases/hydrostatic.yaml, 1600
# particles) with its middle third split at the first step (zone criterion),
# run to 0.5 s; the script then continues it from its checkpoint with the
# zone moved out of the tank (--set refinement.zones) to 1.5 s, merging on:
# every group of four merges back to the original 1600 particles and the
# largest speed stays below 1% of sqrt(g H) after the restart (measured:
# 0.57% in the 0.1 s after the merge, 0.20% after it; 0.60% while refined, at
# this alpha_Pi = 0.5).
name: hydrostatic_merge
dimension: 2
tank:
  lower: [0, 0]
  upper: [0.5, 0.8]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1
  initial_pressure: hydrostatic
resolution:
  dx: 0.0125
  h_over_dx: 1.3
viscosity:
  alpha: 0.5
time:
  end: 0.5
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [0.5, 0.5]
refinement:
  mode: dynamic
  criterion: zone
  zones:
    - {lower: [0.1666667, 0], upper: [0.3333333, 0.5]}
  merge:
    enabled: true
output:
  snapshot_every: 0.25
  diagnostics_every: 10
