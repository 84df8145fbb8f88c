# Coarsening keeps the answer rank- and thread-independent (ctest merge_*):
# the paper's dam break (cases/dambreak.yaml, 900 particles) with the zone
# criterion over the right half of the column (540 splits at the first step)
# and merging outside it (min_steps 50): the daughters that flow out of the
# zone merge back, 193 groups in 2500 steps, some of them with siblings on
# two ranks (merges_across_ranks >= 1 is checked), on 1-4 ranks and 2
# threads, bitwise.
name: dambreak_merge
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
  max_steps: 2500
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
  snapshot_every: 100       # the initial and the final state only
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
