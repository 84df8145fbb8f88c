# The impact dam break, shortened for a stored reference (ctest
# reference_run_dambreak_impact; tests/reference/dambreak_impact): the scene
# of cases/dambreak_impact.yaml (a column H high and 2H long, H = 0.6 m,
# free-slip walls, Fourtakas' density diffusion, the wall pressure probes
# P1-P4 and B2 and the water-height probes) at half its resolution, H/20 (40
# x 20 = 800 particles), to t = 0.8 s (t sqrt(g/H) = 3.2): the front hits the
# right wall at t sqrt(g/H) ~ 2.4 and runs up it, so the pressure probes
# record the impact. 3651 steps (measured).
name: dambreak_impact_short
dimension: 2
length_scale: 0.6           # H [m]
tank:
  lower: [0, 0]
  upper: [5.366, 3]
  boundaries: {x_min: free_slip, x_max: free_slip, y_min: free_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1
  initial_pressure: hydrostatic
  negative_pressure: clamp
  density_min: 100
resolution:
  dx: 0.05                  # H/20
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
density_diffusion:
  model: fourtakas
  delta: 0.1
time:
  end: 0.8
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [2, 1]
refinement:
  mode: none
output:
  snapshot_every: 0.4
  diagnostics_every: 20
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 2, H0: 1}
    water_height: [1.0, 2.883, 3.713, 4.542]
    points:
      - {name: P1, position: [5.366, 0.01]}
      - {name: P2, position: [5.366, 0.05]}
      - {name: P3, position: [5.366, 0.10]}
      - {name: P4, position: [5.366, 0.267]}
      - {name: B2, position: [5.366, 0.973]}
