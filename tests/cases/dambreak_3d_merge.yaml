# Coarsening in 3D keeps the answer rank-independent (ctest merge3d_*): the
# 3D dam break (cases/dambreak_3d.yaml) at its coarse spacing (1350
# particles) refined in a zone (random rotations) and merged outside it,
# groups of 8: 586 splits and 62 merges in 800 steps, 1 of them across ranks
# on 2; 1 and 2 ranks bitwise, at least 20 merges.
name: dambreak_3d_merge
dimension: 3
tank:
  lower: [0, 0, 0]
  upper: [150, 10, 60]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: free_slip, y_max: free_slip, z_min: no_slip, z_max: open}
gravity: [0, 0, -9.81]
fluid:
  density: 1000
  gamma: 7
  mach: 0.1
  initial_pressure: hydrostatic
  negative_pressure: clamp
  density_min: 100
resolution:
  dx: 1.666667
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
  beta: 0.0
time:
  end: 4.79
  max_steps: 800
  cfl: 0.2
blocks:
  - shape: box
    lower: [0, 0, 0]
    upper: [25, 10, 25]
refinement:
  mode: dynamic
  velocity_threshold: 10
  epsilon: 0.55
  alpha: 0.7
  pattern: random_rotation
  criterion: zone
  zones:
    - {lower: [10, 0, 0], upper: [25, 10, 25]}
  merge:
    enabled: true
    min_steps: 50
output:
  snapshot_every: 100       # the initial and the final state only
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
