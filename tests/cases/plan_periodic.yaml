# The dry run against a real run across a periodic axis (ctest test_plan_np*,
# tests/test_plan.cpp): a layer of water 20 m long, periodic in x, and on it
# a statically split strip (four daughters per lattice point), 1280 + 320 =
# 1600 particles; block grid 15 x 7 (the periodic axis in whole blocks of
# 1.333 m, longer than the 1.3 m of the closed one). Only set up, never
# stepped.
name: plan_periodic
dimension: 2
tank:
  lower: [0, 0]
  upper: [20, 8]
  boundaries: {x_min: periodic, x_max: periodic, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
resolution:
  dx: 0.25
  h_over_dx: 1.3
time:
  end: 1.0
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [20, 4]
  - shape: rectangle
    lower: [5, 4]
    upper: [10, 5]
    split: 1
