# Point probes across a restart (ctest probes_restart,
# tests/probes_restart.sh): the tank at rest (cases/hydrostatic.yaml, 1600
# particles) to t = 0.04 s, a checkpoint every 0.02 s (step 196, t = 0.02004
# s, mid-run), three point probes every 3 steps; probes/points.csv truncated
# at the checkpoint and continued on another rank count must be the
# uninterrupted run's, byte for byte.
name: hydrostatic_probes_restart
dimension: 2
tank:
  lower: [0, 0]
  upper: [0.5, 0.8]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1
  initial_pressure: hydrostatic
resolution:
  dx: 0.0125
  h_over_dx: 1.3
viscosity:
  alpha: 0.5
time:
  end: 0.04
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [0.5, 0.5]
output:
  snapshot_every: 0
  checkpoint_every: 0.02
  checkpoint_keep: 10
  diagnostics_every: 50
  probes:
    every: 3
    points:
      - {name: mid, position: [0.25, 0.25]}
      - {name: floor, position: [0.1, 0]}
      - {name: corner, position: [0.5, 0]}
