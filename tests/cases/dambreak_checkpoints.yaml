# A run killed in the middle of a checkpoint write (ctest
# kill_during_checkpoint, tests/kill_during_checkpoint.sh): the paper's dam
# break (cases/dambreak.yaml, 900 particles) to t = 1 s with a checkpoint
# every 0.2 s (the newest 5 kept) and no snapshots; the script stops its
# first run at step 400 (t ~ 0.38 s) by --set time.max_steps. Also the
# damaged checkpoints of ctest checkpoint_damage (tests/checkpoint_damage.sh),
# run to step 300: checkpoints 0, 1 (t = 0.2 s) and 2.
name: dambreak_checkpoints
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
time:
  end: 1
  cfl: 0.2
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [25, 25]
refinement:
  mode: none
output:
  snapshot_every: 0
  checkpoint_every: 0.2
  checkpoint_keep: 5
  diagnostics_every: 10
  probes:
    surge_front: {enabled: true, origin: 0, Z0: 25, H0: 25}
