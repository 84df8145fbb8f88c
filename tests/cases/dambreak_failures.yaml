# One error discipline (ctest failure_*, tests/failure_exits.sh): the paper's
# dam break (cases/dambreak.yaml, 900 particles) with a diagnostics row every
# step, so that the script sees the run stepping. Each mode injects its
# fault (SPLITSPH_FAULT) or signal and sets its own end and output schedule
# by --set (time.max_steps, output.snapshot_every, output.checkpoint_every,
# output.progress_interval): the outputs it breaks or waits for.
name: dambreak_failures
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
output:
  snapshot_every: 0.5
  diagnostics_every: 1
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
