# Density diffusion and particle shifting keep the answer rank- and thread-
# independent (ctest diffusion_*): the paper's dam break (cases/dambreak.yaml,
# 900 particles) with dynamic refinement, so that daughters and parents mix,
# Antuono's density diffusion (its renormalised gradient travels to the halo
# copies in a second exchange and is mirrored onto the wall ghosts) and
# particle shifting; 800 steps on 1, 2, 3 ranks and 2 threads, bitwise.
name: dambreak_antuono_shifting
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
  model: antuono
particle_shifting:
  enabled: true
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
output:
  snapshot_every: 100       # the initial and the final state only
  diagnostics_every: 50
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
