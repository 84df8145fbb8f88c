# Same answer on any number of ranks and threads in 3D (ctest ranks3d_*,
# tools_3d; the stored reference tests/reference/dambreak_3d reads its 1-rank
# run): the 3D dam break (cases/dambreak_3d.yaml) at its coarse spacing,
# 15 x 6 x 15 = 1350 particles, with dynamic refinement where |v| > 7 m/s
# (8 daughters); about 350 splits and 9 rebalances in 800 steps. Point probes
# and water-height probes ride along.
name: dambreak_3d_dynamic_probes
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
  velocity_threshold: 7
  epsilon: 0.55
  alpha: 0.7
output:
  snapshot_every: 100       # the initial and the final state only
  diagnostics_every: 50
  probes:
    every: 5
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
    points:
      - {name: wall, position: [0, 5, 5]}
      - {name: floor, position: [12.5, 5, 0]}
      - {name: side, position: [10, 0, 10]}
    water_height: [[5, 5], [20, 2]]
