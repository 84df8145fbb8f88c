# No allocation per step (ctest alloc_per_step, tests/alloc_per_step.sh): the
# paper's dam break (cases/dambreak.yaml, 900 particles) on one rank with
# every output off but the last diagnostics row (no snapshots, no final
# checkpoint, no rebalance check); the script runs it for 60 and 260 steps
# (--set time.max_steps) under a malloc-counting shim: under 0.5 mallocs per
# step over the 200 extra steps (measured 0.0).
name: dambreak_outputs_off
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
  mode: none
decomposition:
  rebalance_every: 0
output:
  snapshot_every: 0
  checkpoint_at_end: false
  diagnostics_every: 1000000
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
