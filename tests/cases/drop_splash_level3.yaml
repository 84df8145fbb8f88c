# Three levels of split and merge (ctest merge_level3_*, slow: about 30 s a
# run): the paper's drop splash (cases/drop_splash.yaml) with dynamic
# refinement where |v| > 1.5 m/s down to level 3 and merging, to t = 1.8 s:
# 4,700 particles at the peak, levels 0-3 side by side, 890 merges; 1 and 2
# ranks bitwise. The density bound is lowered as in the dam break (a level-3
# spray particle reaches 0.5 rho0).
name: drop_splash_level3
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
  density_min: 100
resolution:
  dx: 0.833334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
time:
  end: 1.8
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
  max_level: 3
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
