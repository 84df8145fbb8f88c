# Split and merge, two levels deep (docs/validation/drop_splash_coarsening.md): the paper's drop
# splash (cases/drop_splash.yaml) with dynamic refinement to level 2 where
# |v| > 1.5 m/s and merging where |v| < 0.75 m/s, run until the waves settle.
# Measured (1 rank): 442 splits, 427 merges (60 of orphans), 1390 particles
# at the peak, 424 at t = 20 s (the unrefined layer and drop: 379).
name: drop_splash_coarsening
dimension: 2
tank:
  lower: [-12.5, 0]
  upper: [12.5, 30]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1                 # reference speed sqrt(2 g 15.3 m): c0 = 173 m/s
  initial_pressure: hydrostatic
  negative_pressure: clamp
resolution:
  dx: 0.833334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
time:
  end: 20.0                # the waves settle: the daughters merge back
  cfl: 0.2
blocks:
  - shape: rectangle          # the layer: 30 x 12 = 360 particles at dx 0.833334
    lower: [-12.5, 0]
    upper: [12.5, 10]
  - shape: circle             # the drop: rings 1 + 6 + 12 = 19 particles at 0.833334
    center: [0, 13.3]
    radius: 2.0
    dx: 0.833334
    layout: rings
    velocity: [0, -2]
refinement:
  mode: dynamic
  max_level: 2              # level-2 daughters of level-1 daughters, merged back level by level
  merge:
    enabled: true           # velocity_threshold 0.75 m/s (half of 1.5), min_steps 100, every 10
  velocity_threshold: 1.5
  epsilon: 0.55
  alpha: 0.7
output:
  snapshot_every: 0.5
  diagnostics_every: 10
  probes:
    water_height: [0, 4, 8]
