# Balanced without refinement at a size (ctest imbalance_14400_np2, slow:
# about 3.5 minutes on 2 ranks): the paper's dam break (cases/dambreak.yaml)
# at dx 0.208334, 120 x 120 = 14,400 particles, to t = 2.5 s with the default
# periodic imbalance check; the 95th-percentile imbalance of diagnostics.csv
# must stay <= 1.15 on 2 ranks (tests/imbalance_p95.py).
name: dambreak_14400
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
  dx: 0.208334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
  beta: 0.0
time:
  end: 2.5
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [25, 25]
refinement:
  mode: none
output:
  snapshot_every: 0.5
  diagnostics_every: 10
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
