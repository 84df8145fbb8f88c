# Bit-for-bit restart across rank counts with dynamic refinement active on
# both sides of the restart (ctest restart_*; tests/restart_fixtures.cmake
# stops it at step 1000 and continues it to 2000 by --set time.max_steps):
# the paper's dam break (cases/dambreak.yaml, 900 particles) refined where
# |v| > 10 m/s; about 30 splits in the first 1000 steps and about 140 more in
# the next 1000, with rebalances. Snapshots off: the checkpoints are compared.
name: dambreak_dynamic_restart
dimension: 2
tank:
  lower: [0, 0]
  upper: [150, 60]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  gamma: 7
  mach: 0.1
  initial_pressure: hydrostatic
  negative_pressure: clamp
  density_min: 100
resolution:
  dx: 0.833334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
  beta: 0.0
time:
  end: 4.79
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [25, 25]
refinement:
  mode: dynamic
output:
  snapshot_every: 0
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
