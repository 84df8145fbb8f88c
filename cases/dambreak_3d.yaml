# The paper's breaking dam in 3D: the 25 m square column as a box H x H x W
# (W = 10 m across the channel) against the end wall of a channel of width W
# with free-slip side walls, released at t = 0. With free-slip sides the flow
# is the 2D one (cases/dambreak.yaml) extruded across the channel: the surge
# front is comparable with Martin & Moyce (n^2 = 1) and with the 2D run.
#
# Variants (--set overrides):
#   default                                   dx 0.833334: 30 x 12 x 30 = 10,800 particles
#   coarser                --set resolution.dx=1.666667: 15 x 6 x 15 = 1,350 particles
#   dynamic refinement     --set refinement.mode=dynamic (v_max 10 m/s, as in 2D; 8 daughters)
name: dambreak_3d
dimension: 3
tank:
  lower: [0, 0, 0]
  upper: [150, 10, 60]      # 6 Z0 long, W = 10 m wide
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: free_slip, y_max: free_slip, z_min: no_slip, z_max: open}
gravity: [0, 0, -9.81]
fluid:
  density: 1000
  gamma: 7
  mach: 0.1                 # c0 = sqrt(2 g H0) / 0.1 = 221.5 m/s
  initial_pressure: hydrostatic
  negative_pressure: clamp  # as in 2D (docs/method.md, "Tension at the free surface")
  density_min: 100          # as in 2D
resolution:
  dx: 0.833334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
  beta: 0.0
time:
  end: 4.79                 # t sqrt(g/H0) = 3
  cfl: 0.2
blocks:
  - shape: box
    lower: [0, 0, 0]
    upper: [25, 10, 25]
refinement:
  mode: none
  velocity_threshold: 10
  epsilon: 0.55             # the (eps, alpha) the rule selects in 3D too (docs/method.md, "The kernel-gradient error map")
  alpha: 0.7
output:
  snapshot_every: 0.5
  diagnostics_every: 10
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
