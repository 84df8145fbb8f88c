# A dam break that hits the opposite wall (Colagrossi & Landrini 2003;
# Buchner 2002; Lobovsky et al. 2014): a water column H high and 2H long at
# the left wall of a tank 5.366 H long. The front hits the right wall at
# t sqrt(g/H) ~ 2.4, runs up it, overturns and falls back (t sqrt(g/H) ~ 6).
# Compared with Buchner's (H = 0.6 m) and Lobovsky's (H = 0.3 m) experiments
# in data/ (tools/plot_impact.py; docs/validation/dambreak_impact.md).
#
# Every length below is in units of H = length_scale metres (0.6 m here), so
# one key rescales the whole scene, probes included:
#   --set length_scale=0.3 --set time.end=1.399      (Lobovsky's H = 0.3 m, t sqrt(g/H) = 8)
#   --set resolution.dx=0.0125                        (H/80: 12,800 particles)
name: dambreak_impact
dimension: 2
length_scale: 0.6           # H [m]
tank:
  lower: [0, 0]
  upper: [5.366, 3]
  # Free-slip walls, as Colagrossi & Landrini (2003) and Marrone et al. (2011):
  # at H/40 the no-slip mirror in the artificial viscosity (nu_eff = alpha h
  # c0 / 8 ~ 8e-3 m^2/s, 8000 times water's) brakes the thin front, which then
  # reaches the wall at t sqrt(g/H) = 2.73 instead of 2.42 (experiment 2.44).
  boundaries: {x_min: free_slip, x_max: free_slip, y_min: free_slip, y_max: open}
gravity: [0, -9.81]
fluid:
  density: 1000
  mach: 0.1                 # c0 = 10 sqrt(2 g H) = 34.3 m/s
  initial_pressure: hydrostatic
  negative_pressure: clamp
  # Without tension a particle stretched in the overturning jet keeps losing
  # density: one reaches the default 0.5 rho0 at t sqrt(g/H) = 7.2 (measured),
  # which is not a blow-up; as in cases/dambreak.yaml the bound is 0.1 rho0.
  density_min: 100
resolution:
  dx: 0.025                 # H/40: 80 x 40 = 3200 particles
  h_over_dx: 1.3
viscosity:
  alpha: 0.1
density_diffusion:
  model: fourtakas
  delta: 0.1
time:
  end: 1.9785               # t sqrt(g/H) = 8 for H = 0.6 m
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [2, 1]
refinement:
  mode: none
output:
  snapshot_every: 0.1
  diagnostics_every: 20
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 2, H0: 1}
    # Lobovsky's water-level probes H1..H4 (x = 0.3, 0.865, 1.114, 1.3625 m of H = 0.3 m)
    water_height: [1.0, 2.883, 3.713, 4.542]
    # On the downstream wall: Lobovsky's sensors 1-4 (y = 3, 15, 30, 80 mm of H = 0.3 m)
    # and Buchner's P2 (y = 0.584 m of H = 0.6 m); P4 is also Buchner's P1 (y/H ~ 0.26).
    points:
      - {name: P1, position: [5.366, 0.01]}
      - {name: P2, position: [5.366, 0.05]}
      - {name: P3, position: [5.366, 0.10]}
      - {name: P4, position: [5.366, 0.267]}
      - {name: B2, position: [5.366, 0.973]}
