# Open sides let particles go (ctest open_outflow_np2, tests/open_outflow.py):
# the paper's dam break (cases/dambreak.yaml, 900 particles) in a tank cut
# short at x = 40 m with an open right side, to t = 2.5 s. Particles that
# cross x = 40 are removed and counted; at every diagnostics row particles +
# particles_left is the initial count and mass + mass_left the initial mass
# to 1e-12 relative.
name: dambreak_open_outflow
dimension: 2
tank:
  lower: [0, 0]
  upper: [40, 60]
  boundaries: {x_min: no_slip, x_max: open, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  gamma: 7
  mach: 0.1
  initial_pressure: hydrostatic
  negative_pressure: clamp
  density_min: 100
resolution:
  dx: 0.833334
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
  beta: 0.0
time:
  end: 2.5
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [25, 25]
refinement:
  mode: none
output:
  snapshot_every: 0
  diagnostics_every: 20
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
