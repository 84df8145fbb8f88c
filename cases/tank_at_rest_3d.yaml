# A box of water at rest in 3D: after the start-up transient the pressure
# must be p = rho0 g (H - z) and the fluid must stay at rest (the 2D tank's
# criteria: pressure within 2% of rho0 g H below the surface layers, largest
# speed below 1% of sqrt(g H)).
name: tank_at_rest_3d
dimension: 3
tank:
  lower: [0, 0, 0]
  upper: [0.5, 0.5, 0.8]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: no_slip, z_min: no_slip, z_max: open}
gravity: [0, 0, -9.81]
fluid:
  density: 1000
  mach: 0.1                 # c0 = 10 sqrt(2 g H) = 31.3 m/s
  initial_pressure: hydrostatic
resolution:
  dx: 0.025                 # 20 x 20 x 20 = 8000 particles
  h_over_dx: 1.3
viscosity:
  alpha: 0.5                # as the 2D tank (cases/hydrostatic.yaml)
time:
  end: 2.0
  cfl: 0.2
blocks:
  - shape: box
    lower: [0, 0, 0]
    upper: [0.5, 0.5, 0.5]
output:
  snapshot_every: 0.5
  diagnostics_every: 50
