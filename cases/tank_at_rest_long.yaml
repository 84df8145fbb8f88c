# The tank at rest for 100,000 steps: cases/hydrostatic.yaml with a low
# artificial viscosity (alpha = 0.05), Fourtakas density diffusion and
# particle shifting, to t = 10.5 s (~101,000 steps). Holds when, after 0.5 s,
# the largest speed stays below 1% of sqrt(g H) at every diagnostics row and,
# at the end, every particle below the three surface layers has
# |p - rho0 g (H - y)| <= 2% of rho0 g H (tools/check_hydrostatic.py; ctest
# tank_at_rest_long, label slow). See README "Hard cases".
#
# With the middle third refined (level-1 daughters, the zone below):
#   --set refinement.mode=dynamic
# it does NOT hold: the daughters next to the parents' lattice are
# compressed (worst 18-19%). Adding
#   --set kernel_correction.enabled=true --set particle_shifting.free_surface=tangential
#   --set particle_shifting.interface=0.5 --set particle_shifting.correct_density=true
#   --set refinement.density=linear --set refinement.epsilon=0.5
# the pressure holds (0.50% after 146,707 steps; ctest tank_refined_pressure
# checks it at 1 s) and the speeds stay below 0.66% of sqrt(g H) after 1.2 s,
# but the split's transient reaches 1.22% at 0.93-1.02 s (README "Hard cases"
# has the figures of every variant).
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
particle_shifting:
  enabled: true             # coefficient cfl * mach = 0.02 (Sun et al. 2017)
time:
  end: 10.5                 # dt = 1.04e-4 s: about 101,000 steps
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [0.5, 0.5]
refinement:
  mode: none                # dynamic: the refined variant (does not hold, see above)
  criterion: zone
  zones:
    - {lower: [0.1666667, 0], upper: [0.3333333, 0.5]}
output:
  snapshot_every: 0.5
  diagnostics_every: 100
