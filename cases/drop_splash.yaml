# The paper's drop splash (Reyes Lopez & Roose, sec. 4.1; docs/validation/drop_splash.md): a 10 m
# deep layer of water at rest in a 25 m wide container (x measured from its
# centre) and a drop of radius 2 m centred at (0, 13.3) m falling at 2 m/s.
# Measured: the water height H(t) at the centre (and at x = 4 and 8 m).
#
# Variants (--set overrides):
#   unrefined       (default)   360 + 19 particles
#   fully refined   --set resolution.dx=0.416667 --set blocks.1.split=1            1440 + 76
#   dynamic         --set refinement.mode=dynamic --set blocks.1.split=1 --set blocks.1.level=1
#                   360 (layer) + 76 (drop), v_max = 1.5 m/s; add
#                   --set refinement.epsilon=0.5 --set refinement.alpha=0.5 for the paper's other pair
name: drop_splash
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
  end: 6.0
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
  mode: none
  velocity_threshold: 1.5
  epsilon: 0.55
  alpha: 0.7
output:
  snapshot_every: 0.5
  diagnostics_every: 10
  probes:
    water_height: [0, 4, 8]
