# The kernel-gradient correction keeps the answer rank- and thread-independent
# (ctest correction_*): the paper's dam break (cases/dambreak.yaml, 900
# particles) with dynamic refinement, the correction with its surface form
# (its support pass reads owned, halo and ghost entries), the tangential,
# interface-weakened and density-correcting shift, the linear density of the
# daughters and Fourtakas' density diffusion; 800 steps on 1 and 3 ranks and
# 2 threads, bitwise.
name: dambreak_correction
dimension: 2
tank:
  lower: [0, 0]
  upper: [150, 60]
  boundaries: {x_min: no_slip, x_max: no_slip, y_min: no_slip, y_max: open}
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
density_diffusion:
  model: fourtakas
kernel_correction:
  enabled: true
  surface: tangential
particle_shifting:
  enabled: true
  free_surface: tangential
  interface: 0.5
  correct_density: true
time:
  end: 4.79
  max_steps: 800
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [25, 25]
refinement:
  mode: dynamic
  density: linear
output:
  snapshot_every: 100       # the initial and the final state only
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
