# Two levels of split and merge (ctest merge_level2_*; the stored reference
# tests/reference/drop_splash_merge reads its 1-rank run): the paper's drop
# splash (cases/drop_splash.yaml, 360 + 19 particles) with dynamic
# refinement where |v| > 1.5 m/s down to level 2 (level-2 daughters of
# level-1 daughters) and merging (defaults: where |v| < 0.75 m/s, merged
# back level by level), to t = 3 s; 1 and 3 ranks bitwise, at least 100
# merges.
name: drop_splash_level2
dimension: 2
tank:
  lower: [-12.5, 0]
  upper: [12.5, 30]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1
  initial_pressure: hydrostatic
  negative_pressure: clamp
resolution:
  dx: 0.833334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
time:
  end: 3
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [-12.5, 0]
    upper: [12.5, 10]
  - shape: circle
    center: [0, 13.3]
    radius: 2.0
    dx: 0.833334
    layout: rings
    velocity: [0, -2]
refinement:
  mode: dynamic
  max_level: 2
  velocity_threshold: 1.5
  epsilon: 0.55
  alpha: 0.7
  merge:
    enabled: true
output:
  snapshot_every: 10        # the initial and the final state only
  diagnostics_every: 50
  probes:
    water_height: [0, 4, 8]
