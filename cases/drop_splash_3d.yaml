# The paper's drop splash in 3D: a 10 m layer in a 25 m x 25 m container and
# a drop of radius 2 m (a sphere cut from the lattice: 27 particles at dx
# 0.833334) falling at 2 m/s.
#
# Variants (--set overrides):
#   default                                dx 0.833334: 30 x 30 x 12 = 10,800 + 27 particles
#   dynamic refinement     --set refinement.mode=dynamic --set blocks.1.split=1 --set blocks.1.level=1
#                          (the drop starts split, 216 daughters; splits above v_max = 1.5 m/s)
name: drop_splash_3d
dimension: 3
tank:
  lower: [-12.5, -12.5, 0]
  upper: [12.5, 12.5, 30]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: no_slip, z_min: no_slip, z_max: open}
gravity: [0, 0, -9.81]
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
  end: 6.0
  cfl: 0.2
blocks:
  - shape: box                # the layer
    lower: [-12.5, -12.5, 0]
    upper: [12.5, 12.5, 10]
  - shape: sphere             # the drop
    center: [0, 0, 13.3]
    radius: 2.0
    dx: 0.833334
    velocity: [0, 0, -2]
refinement:
  mode: none
  velocity_threshold: 1.5
  epsilon: 0.55
  alpha: 0.7
output:
  snapshot_every: 0.5
  diagnostics_every: 10
  probes:
    water_height: [[0, 0], [4, 0], [8, 0]]
