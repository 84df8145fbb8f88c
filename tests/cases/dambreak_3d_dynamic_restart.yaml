# Bit-for-bit restart across rank counts in 3D (ctest restart3d_*;
# tests/restart_fixtures.cmake stops it at step 400 and continues it to 800
# by --set time.max_steps): the 3D dam break (cases/dambreak_3d.yaml) at its
# coarse spacing (1350 particles) with dynamic refinement where |v| > 7 m/s;
# about 110 splits before step 400 and 240 after it, rebalances on both
# sides. Snapshots off: the checkpoints are compared.
name: dambreak_3d_dynamic_restart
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
  snapshot_every: 0
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
