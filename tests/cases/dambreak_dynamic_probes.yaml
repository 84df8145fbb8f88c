# Same answer on any number of ranks and threads (ctest ranks_*; the stored
# reference tests/reference/dambreak_dynamic reads its 1-rank run): the
# paper's dam break (cases/dambreak.yaml, 900 particles) with dynamic
# refinement where |v| > 10 m/s, 2500 steps. About 200 splits and 20-30
# rebalances in the 2500 steps (on 2-4 ranks). Five point probes ride along
# (they only read the state); the floor, column, front and mid probes
# straddle rank borders in 30-220 of the 501 rows on 3 ranks (measured).
name: dambreak_dynamic_probes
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
output:
  snapshot_every: 100       # the initial and the final state only
  diagnostics_every: 50
  probes:
    every: 5
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
    points:
      - {name: wall, position: [0, 5]}
      - {name: floor, position: [12.5, 0]}
      - {name: col, position: [10, 10]}
      - {name: front, position: [40, 0.5]}
      - {name: mid, position: [20, 5]}
