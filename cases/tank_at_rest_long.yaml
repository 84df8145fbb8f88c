# The tank at rest for 100,000 steps: cases/hydrostatic.yaml with a low
# artificial viscosity (alpha = 0.05), Fourtakas density diffusion and
# particle shifting, its middle third refined from the floor to the surface
# (zone criterion, level-1 daughters: 560 parents split at the first step),
# to t = 10.5 s (146,711 steps). Holds when, after 0.5 s, the largest speed
# stays below 1% of sqrt(g H) at every diagnostics row and, at the end,
# every particle below the three surface layers has |p - rho0 g (H - y)|
# <= 2% of rho0 g H (tools/check_hydrostatic.py; ctest tank_at_rest_long,
# label slow): measured 0.50% of sqrt(g H) and 0.43%. What each option
# below does and what it takes (docs/validation/tank_at_rest_long.md): the kernel-gradient
# correction and its surface form, the tangential and interface-weakened
# shift with its density correction, the linear daughter density, the
# daughters on the half-spacing lattice (epsilon = 0.5). The interface
# factor matters: 0.15 holds too, 0.25 fails at 8 s, 0.35 and 0.5 at 3 s
# (the interface drift).
# --set refinement.mode=none runs the tank unrefined.
name: tank_at_rest_long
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
  dx: 0.0125                # 40 x 40 = 1600 particles before the split
  h_over_dx: 1.3
viscosity:
  alpha: 0.05
density_diffusion:
  model: fourtakas
  delta: 0.1
kernel_correction:
  enabled: true             # the corrected pressure term where the support is full
  surface: tangential       # and its tangential part at the free surface
particle_shifting:
  enabled: true             # coefficient cfl * mach = 0.02 (Sun et al. 2017)
  free_surface: tangential  # along the surface only, near it
  interface: 0.2            # a fifth of the shift next to another smoothing length
  correct_density: true     # rho += dr . grad rho
time:
  end: 10.5                 # dt = 7.16e-5 s after the split: 146,711 steps
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [0.5, 0.5]
refinement:
  mode: dynamic
  criterion: zone
  epsilon: 0.5              # the daughters on the half-spacing lattice
  density: linear           # the daughters' density exact for a linear field
  zones:
    - {lower: [0.1666667, 0], upper: [0.3333333, 0.5]}
output:
  snapshot_every: 0.5
  diagnostics_every: 100
