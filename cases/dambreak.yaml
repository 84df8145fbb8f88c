# The paper's breaking dam (Reyes Lopez & Roose, sec. 4.0.1; docs/validation/dambreak.md):
# a 25 m square column of water at rest against the left wall of a long tank;
# the gate on its right is gone at t = 0. Surge front against Martin & Moyce.
#
# Variants (--set overrides):
#   finer, unrefined       (default)                 dx 0.833334, 900 particles
#   finer, fully refined   --set resolution.dx=0.416667   3600 particles
#   coarser, unrefined     --set resolution.dx=1.666667    225 particles
name: dambreak
dimension: 2
tank:
  lower: [0, 0]
  upper: [150, 60]          # 6 Z0 long: the front reaches Z/Z0 = 4 well before the far wall
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  gamma: 7
  mach: 0.1                 # c0 = sqrt(2 g H0) / 0.1 = 221.5 m/s
  initial_pressure: hydrostatic
  negative_pressure: clamp  # no tension: see docs/method.md, "Tension at the free surface" (measured: 501 -> 18 wall reflections)
  # Blow-up bound (docs/user-guide.md, "Exit codes and failures"): without tension a
  # stretched particle's density falls freely; at 14,400 particles one at the
  # left wall's run-up reaches 0.5 rho0 (the default bound) at t = 2.25 s.
  density_min: 100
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
  - shape: rectangle
    lower: [0, 0]
    upper: [25, 25]
refinement:
  mode: none
output:
  snapshot_every: 0.5
  diagnostics_every: 10
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
