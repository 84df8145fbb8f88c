# Bit-for-bit restart across rank counts with merging active on both sides
# of the restart (ctest restart_merge_*; tests/restart_fixtures.cmake stops
# it at step 1000 and continues it to 2000 by --set time.max_steps): the
# scene of tests/cases/dambreak_merge.yaml (zone criterion over the right
# half of the column, merging outside it, min_steps 50), 35 merges before
# step 1000 and about 100 after it, the calm counters carried by the
# checkpoint. Snapshots off: the checkpoints are compared.
name: dambreak_merge_restart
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
  criterion: zone
  zones:
    - {lower: [10, 0], upper: [25, 25]}
  merge:
    enabled: true
    min_steps: 50
output:
  snapshot_every: 0
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
