# A tank of water at rest: after the start-up transient has settled the
# pressure must be p = rho0 g (H - y) and the fluid must stay at rest.
name: hydrostatic
dimension: 2
tank:
  lower: [0, 0]
  upper: [0.5, 0.8]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1                 # c0 = 10 sqrt(2 g H) = 31.3 m/s
  initial_pressure: hydrostatic
resolution:
  dx: 0.0125                # 40 x 40 = 1600 particles
  h_over_dx: 1.3
viscosity:
  alpha: 0.5                # at 0.1 the no-slip tank goes unstable after ~1.2 s (docs/validation/hydrostatic.md, "The lattice instability")
time:
  end: 2.0
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [0.5, 0.5]
output:
  snapshot_every: 0.5
  diagnostics_every: 50
