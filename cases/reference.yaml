# splitsph case reference: EVERY key of the case schema, with its type, unit,
# default, allowed values and what it does. Generated from
# src/config/case_schema.cpp by
#   splitsph keys --reference cases/reference.yaml --markdown docs/case_keys.md
# (tests/test_config.cpp fails when this file differs from what the schema
# generates: edit the schema, not this file). docs/case_keys.md has the same
# keys as a table.
#
# This file is also a valid case (a water layer with a falling drop; it is
# not a tuned case):
#   splitsph run cases/reference.yaml --set time.max_steps=1 --out /tmp/ref
#
# Rules that hold for every key:
# - Unknown keys are an error (a typo never passes silently).
# - A key marked "required" has no default; every other key may be left out
#   and takes the default shown. Keys shown commented out ("# key: ...") have
#   a default derived from other keys (the value it takes in this file is
#   shown), or exist only in another dimension or for another shape.
# - Any key can be overridden from the command line, before validation:
#     --set resolution.dx=0.4  --set blocks.0.upper.1=12  --set refinement.mode=dynamic
#   (list elements by index, counted from 0; the value is parsed as YAML, so
#   --set tank.lower=[0,0] works too).
# - Errors name the file, the line and the key path, e.g.
#     case.yaml:8: key 'resolution.dx': value 0 out of range (> 0)
#   (for a value given by --set: "case.yaml: --set resolution.dx: key ...").
# - Every run writes the fully resolved parameters (defaults and derived
#   values such as the sound speed filled in) to OUT/parameters.yaml and into
#   OUT/run.json.
# Units are SI: m, s, kg, Pa. Types: number (real), integer, bool (true|false),
# string, choice (one of the listed words), list[D] (D numbers, D = dimension).
# A length marked "times length_scale" is in units of length_scale metres.

# string, required. Case name: the default output folder is out/<name>; must be
# non-empty and contain no '/'.
name: reference

# integer, default 2, 2 or 3. Space dimension. Every list[D] key has D entries;
# in 3D the axes are x, y, z (tank.boundaries z_min/z_max), gravity usually
# points along -z, blocks are box | sphere, and a split makes 8 daughters
# (cases/dambreak_3d.yaml, tank_at_rest_3d.yaml, drop_splash_3d.yaml).
dimension: 2

# number, default 1, > 0 (m per length unit of the case). Metres per length
# unit of this file: every key marked "times length_scale" (tank, spacings,
# blocks, zones, probe positions) is multiplied by it, so one --set rescales a
# whole scene (cases/dambreak_impact.yaml is written in units of its water
# depth H). Times, speeds, densities and gravity are not scaled.
length_scale: 1

# The tank: an axis-aligned box holding the fluid, one boundary type per side.
tank:
  # list[D] m (times length_scale), required. Lower corner.
  lower: [-12.5, 0]
  # list[D] m (times length_scale), required. Upper corner.
  upper: [12.5, 20]
  # Check: tank.upper is above tank.lower on every axis.
  # Boundary type of each side: no_slip - a wall by mirror (ghost) particles,
  # zero velocity at the wall in the viscous terms; free_slip - a wall by
  # mirror particles, tangential velocity free; open - no wall: a particle that
  # crosses the side's plane is removed, counted (particles_left) and its mass
  # booked (mass_left) in run.json and diagnostics.csv; periodic - the axis
  # wraps around (both sides of the axis).
  boundaries:
    # choice (no_slip | free_slip | open | periodic), default no_slip. The side
    # x = tank.lower[0].
    x_min: no_slip
    # choice (no_slip | free_slip | open | periodic), default no_slip. The side
    # x = tank.upper[0].
    x_max: no_slip
    # Check: periodic is set on both sides of axis x or on neither.
    # choice (no_slip | free_slip | open | periodic), default no_slip. The side
    # y = tank.lower[1].
    y_min: no_slip
    # choice (no_slip | free_slip | open | periodic), default no_slip. The side
    # y = tank.upper[1].
    y_max: open
    # Check: periodic is set on both sides of axis y or on neither.
    # choice (no_slip | free_slip | open | periodic), default no_slip, only in
    # 3D. The side z = tank.lower[2].
    # z_min: no_slip
    # choice (no_slip | free_slip | open | periodic), default no_slip, only in
    # 3D. The side z = tank.upper[2].
    # z_max: no_slip
    # Check: periodic is set on both sides of axis z or on neither.

# list[D] m/s^2, default all 0. Gravity vector. Its norm g is used for the
# automatic reference speed (fluid) and for the surge-front time axis.
gravity: [0, -9.81]

resolution:
  # number m (times length_scale), required, > 0. Initial particle spacing
  # d_ref of the blocks (a block may set its own dx). The particle mass is rho0
  # dx^D.
  dx: 0.833334
  # number, default 1.3, 0.5 .. 4. Smoothing length over spacing: h = h_over_dx
  # * dx (kernel support 2h). Daughters of a split get h_d = refinement.alpha *
  # h.
  h_over_dx: 1.3

# Fluid blocks. Particles are placed on a lattice per block, ids in block order
# then lattice order.
# list of mappings, required, at least 1. Keys of each item:
#   shape: choice (rectangle | box | circle | sphere), required. The block's
#     shape.
#       rectangle - (2D) particle centres at lower + (k + 1/2) dx, so that the
#         block's edges are the particle volumes' edges;
#       box - (3D) the same;
#       circle - (2D) a disc (a drop);
#       sphere - (3D) a ball.
#   dx: number m (times length_scale), default resolution.dx, > 0. Spacing of
#     this block.
#   velocity: list[D] m/s, default all 0. Initial velocity of the block.
#   split: integer, default 0, 0 .. 4. Static splits of every particle of the
#     block: each split replaces a particle by 2^D at +-d/4 per axis (the
#     lattice of half the spacing), m/2^D, h/2; the paper's fully refined drop
#     (19 -> 76).
#   level: integer, default split, 0 .. 7. Refinement level recorded on the
#     block's particles: the number of splits behind them (snapshot field
#     `level`; particles at refinement.max_level are not split again, so the
#     paper's dynamic drop splash, split 1, starts its 76-particle drop at
#     level 1).
#   lower: list[D] m (times length_scale), required, only for a rectangle or
#     box. Lower corner.
#   upper: list[D] m (times length_scale), required, only for a rectangle or
#     box. Upper corner; above lower on every axis.
#   center: list[D] m (times length_scale), required, only for a circle or
#     sphere. Centre.
#   radius: number m (times length_scale), required, > 0, only for a circle or
#     sphere. Radius.
#   layout: choice (rings | lattice), default rings in 2D, lattice in 3D, only
#     for a circle or sphere. How a circle's particles are placed.
#       rings - concentric rings at radius k dx with 6k particles each, the
#         disc's area shared equally (2D only);
#       lattice - the square lattice points (through the centre) within radius
#         - dx/2, mass rho0 dx^D.
#   Check: Every block lies inside the tank.
blocks:
  - shape: rectangle        # the water layer
    lower: [-12.5, 0]
    upper: [12.5, 10]
  - shape: circle           # the drop
    center: [0, 13.3]
    radius: 2
    layout: rings
    velocity: [0, -2]

# Check: Two walls of one axis are at least twice the kernel support (4 h_max)
#   apart, and so is a periodic axis long: h_max = resolution.h_over_dx times
#   the largest block dx / 2^split.

# Check: The blocks hold at least one particle.

# Weakly compressible fluid, Tait equation of state: p = B ((rho/rho0)^gamma -
# 1), B = c0^2 rho0 / gamma.
fluid:
  # number kg/m^3, default 1000, > 0. Reference density rho0.
  density: 1000
  # number, default 7, >= 1. Tait exponent.
  gamma: 7
  # number, default 0.1, 0 < mach < 1. Mach number of the reference speed: c0 =
  # reference_speed / mach (Mach 0.1 keeps density fluctuations ~1%).
  mach: 0.1
  # number m/s, default sqrt(2 g H), H = the highest block top above the tank
  # floor (tank.lower of the last axis), g = |gravity|, >= 0. The speed scale
  # of the Mach rule.
  # reference_speed: 17.3259  # in this file
  # number m/s, default fluid.reference_speed / fluid.mach, > 0 (give it when
  # there is no gravity). c0. Give it explicitly when there is no gravity (the
  # derived value would be 0, an error).
  # sound_speed: 173.259  # in this file
  # choice (allow | clamp), default allow. Negative pressures.
  #   allow - the equation of state as it is;
  #   clamp - p = max(p, 0), no tension (keeps a spreading front from pulling
  #     itself through a wall).
  negative_pressure: allow
  # choice (hydrostatic | zero), default hydrostatic. The initial pressure.
  # Circles always start at rho0.
  #   hydrostatic - rectangle blocks start with p = rho0 |g| (top - y) below
  #     their own top, and the matching density;
  #   zero - p = 0, rho = rho0.
  initial_pressure: hydrostatic
  # number kg/m^3, default 0.5 fluid.density, >= 0 and < fluid.density. Blow-up
  # bound: a fluid density outside [density_min, density_max] (or a non-finite
  # position, velocity or density) stops the run on every rank at that step
  # with one message naming the particle, a last snapshot
  # snapshots/blowup_NNNNNN.h5 and exit code 4.
  # density_min: 500  # in this file
  # number kg/m^3, default 2 fluid.density, > fluid.density. Blow-up bound (see
  # density_min).
  # density_max: 2000  # in this file

# Monaghan artificial viscosity (applied only for approaching pairs) and an
# optional laminar viscosity (Morris, Fox & Zhu 1997).
viscosity:
  # number, default 0.1, >= 0. alpha_Pi (linear term).
  alpha: 0.1
  # number, default 0, >= 0. beta_Pi (quadratic term).
  beta: 0
  # number m^2/s, default 0, >= 0 (kinematic viscosity, m^2/s; 0 = off).
  # Kinematic viscosity nu; 0 = off.
  laminar: 0

# Wall repulsion (Monaghan 1994's Lennard-Jones form, exponents 4 and 2): a
# fluid particle closer to a wall plane (no_slip or free_slip side) than r0 =
# distance * its spacing d = h/(h/dx) is pushed back with D ((r0/y)^4 -
# (r0/y)^2) / y. Zero on any lattice whose first layer sits at d/2; it is what
# keeps wall_crossings at 0.
wall_repulsion:
  # bool, default true. On or off.
  enabled: true
  # number, default 0.25, 0 < distance <= 0.5 (fraction of the spacing). r0 /
  # d.
  distance: 0.25
  # number m^2/s^2, default fluid.reference_speed^2 (2 g H with the Mach rule;
  # (mach sound_speed)^2 when it is 0), > 0 (m^2/s^2). D.
  # strength: 300.186  # in this file

# Density diffusion (delta-SPH) in the continuity equation: + delta c0 sum_j
# h_ij psi_ij . grad_i W_ij V_j (src/physics.hpp).
density_diffusion:
  # choice (none | molteni | fourtakas | antuono), default none. The form of
  # psi_ij.
  #   none - off;
  #   molteni - Molteni & Colagrossi 2009;
  #   fourtakas - Molteni's form on the density less its hydrostatic part
  #     (Fourtakas et al. 2019): keeps a column at rest in equilibrium at
  #     walls;
  #   antuono - renormalised density gradient from a first pass (Antuono et al.
  #     2010/2012); one more loop and one more halo exchange per step.
  model: none
  # number, default 0.1, 0 <= delta <= 1. delta.
  delta: 0.1

time:
  # number s, required, > 0. Simulated end time.
  end: 2.0
  # number, default 0.2, 0 < cfl <= 1. Time-step factor: dt = cfl min(h/(c +
  # max|mu|), sqrt(h/|a|)) (and <= 0.125 h^2/nu with laminar).
  cfl: 0.2
  # integer steps, default 0, >= 0. Stop after this many steps; 0 = no limit.
  max_steps: 0

# Particle shifting (Sun et al. 2017, delta+-SPH): after each step every fluid
# particle with a full support (Shepard sum >= 0.95, so not the free surface or
# a splash) moves by dr = -A (2h)^2 sum_j (1 + R (W_ij/W(d))^4) grad_i W(h_j)
# V_j (R = tensile), at most 0.1 h; velocity and density unchanged. Keeps a
# low-viscosity square lattice from rearranging (cases/tank_at_rest_long.yaml).
particle_shifting:
  # bool, default false. On or off.
  enabled: false
  # number, default time.cfl * fluid.mach, 0 < coefficient <= 0.1. A.
  # coefficient: 0.02  # in this file
  # choice (none | tangential), default none. The shift near the free surface.
  #   none - no shift where the Shepard sum is below 0.95;
  #   tangential - where it is in [0.5, 0.95) (the surface layers), the part of
  #     dr along the surface, dr - (dr.n) n, n = -grad C/|grad C| (Sun et al.
  #     2017): the surface layers are regularised along the surface, not pushed
  #     out of it.
  free_surface: none
  # number, default 1, 0 < interface <= 1. Factor of dr for a particle with a
  # neighbour of another smoothing length in its sum (a refinement interface),
  # where no arrangement makes the two lattices' concentration uniform, so a
  # full shift never vanishes and drifts particles across the interface.
  interface: 1
  # number, default 0.2, 0 <= tensile <= 1. R of the tensile term (1 + R
  # (W_ij/W(d))^4): it pushes apart pairs closer than the spacing d, against
  # the clustering of the tensile instability (Sun et al. 2017 use 0.2); 0 =
  # the plain gradient of the concentration.
  tensile: 0.2
  # bool, default false. With kernel_correction: a shifted particle with a full
  # support takes the density of its new place to first order, rho += dr . grad
  # rho, grad rho = (corrected pressure gradient) / c^2.
  correct_density: false

# Kernel-gradient correction of the pressure term (Bonet & Lok 1999): every
# fluid particle with a full support (Shepard sum sum_j V_j W(x_ij, h_j) >=
# 0.95, each neighbour's own kernel) takes -(1/rho_i) sum_j V_j (p_j - p_i) L_i
# grad_i W_ij instead of the symmetric form, L_i = [sum_j V_j x_ji (x) grad_i
# W_ij]^-1: exact for a linear pressure on any arrangement and across a jump of
# h (daughters next to parents). Momentum is then conserved only to the
# accuracy of the correction. One more pass over the neighbours per step.
kernel_correction:
  # bool, default false. On or off.
  enabled: false
  # choice (symmetric | tangential), default symmetric. The pressure term near
  # the free surface (Shepard sum in [0.5, 0.95), det >= 0.25).
  #   symmetric - the symmetric form;
  #   tangential - the symmetric form's part along the surface normal n = -grad
  #     C/|grad C| (its p_i term holds the surface) and the corrected form's
  #     part along the surface, so that a jump of h along the surface (the edge
  #     of a refined zone) pushes no particle sideways.
  surface: symmetric

# Check: particle_shifting.correct_density needs kernel_correction.enabled.

# Particle refinement (src/refine/refine.hpp). A refined particle of level k is
# replaced by 2^D daughters at the corners of a square (cube) of side
# epsilon*d_ref(k) centred on it, d_ref(k) = dx / 2^k, with m/2^D, the parent's
# velocity, h_d = alpha h and level k + 1; their density is the CSPM
# interpolation at their positions (or its linear correction). A parent whose
# daughters would come closer than d_ref(k+1)/4 to a wall is left unsplit in
# that wave.
refinement:
  # choice (none | dynamic), default none. The paper's "fully refined" runs are
  # not a mode: they are plain runs at half the spacing (resolution.dx halved,
  # same h_over_dx; cases/dambreak.yaml).
  #   none - no refinement;
  #   dynamic - split particles during the run, in waves (every `every` steps),
  #     when they meet the criterion: the paper's dynamic refinement.
  mode: none
  # choice (velocity | zone), default velocity. Which particles split.
  #   velocity - split when |v| > velocity_threshold;
  #   zone - split inside any of the zones (needs at least one zone).
  criterion: velocity
  # number m/s, default 10, > 0. v_max of the velocity criterion.
  velocity_threshold: 10
  # number, default 0.55, 0 < epsilon < 1. Daughter square side / d_ref(k).
  epsilon: 0.55
  # number, default 0.7, 0 < alpha <= 1. Daughter h / parent h.
  alpha: 0.7
  # choice (aligned | random_rotation), default aligned. Orientation of the
  # daughters.
  #   aligned - the daughters' square is axis-aligned;
  #   random_rotation - rotated by an angle in [0, pi/2) drawn from (seed,
  #     parent id): the same on any number of ranks.
  pattern: aligned
  # choice (shepard | linear), default shepard. The daughters' density.
  #   shepard - the CSPM (Shepard) estimate, the paper's eq. 5;
  #   linear - its linear moving-least-squares correction, exact for a linear
  #     density also where the support is cut by the free surface (where the
  #     Shepard value is that of a deeper point).
  density: shepard
  # integer, default 12345, >= 0. Key of the random_rotation angles.
  seed: 12345
  # integer, default 1, 1 .. 7. Particles at this level are not split again: an
  # original particle is split at most max_level times (level 0 = original).
  max_level: 1
  # integer steps, default 1, >= 1 steps. Steps between refinement waves.
  every: 1
  # Regions of the zone criterion (closed boxes); unused by the velocity
  # criterion.
  # list of mappings, default empty. Keys of each item:
  #   lower: list[D] m (times length_scale), required. Lower corner.
  #   upper: list[D] m (times length_scale), required. Upper corner.
  zones:
    - lower: [-12.5, 0]
      upper: [12.5, 10]
  # Coarsening (src/refine/merge.hpp), with mode dynamic: at every refinement
  # wave a daughter that fails the criterion with a margin (velocity: |v| <
  # merge.velocity_threshold; zone: outside every zone) counts `every` calm
  # steps, any other resets its count. The 2^D daughters of one split merge
  # back into their parent (its id, mass and h) when all have been calm for
  # min_steps and lie within the parent's h of their centre of mass; a daughter
  # calm for 2 min_steps whose group cannot merge (a sibling far away or split
  # further) is an orphan, and orphans of the same level merge 2^D by 2^D with
  # their nearest (every min_steps steps; a fresh id).
  merge:
    # bool, default false. On or off.
    enabled: false
    # number m/s, default refinement.velocity_threshold / 2, > 0. Calm below
    # this |v|; below refinement.velocity_threshold with the velocity
    # criterion.
    # velocity_threshold: 5  # in this file
    # integer steps, default 100, 1 .. 60000 steps. Calm steps before a merge.
    min_steps: 100
    # integer steps, default 10, >= 1 steps. Steps between merge waves (each
    # costs a halo exchange); merges happen at the refinement waves that fall
    # on them.
    every: 10
  # Check: The zone criterion (with a mode other than none) has at least one
  #   zone.

output:
  # number s, default 0, >= 0 simulated seconds. Interval between snapshots
  # (snapshots/snapshot_NNNNNN.h5 + snapshots.xdmf); 0 = off. The time step is
  # cut to land on each snapshot time. The initial state is always written when
  # on.
  snapshot_every: 0
  # number s, default 0, >= 0 simulated seconds. Interval between checkpoints
  # (checkpoints/checkpoint_NNNNNN.h5, everything needed to go on with
  # `splitsph run CASE --out DIR --restart latest` or a file); 0 = off. A run
  # stopped by SIGTERM, SIGUSR1 or a file DIR/STOP writes one and exits.
  checkpoint_every: 0
  # number s, default 0, >= 0 wall seconds. Also a checkpoint whenever this
  # much wall-clock time has passed since the last one; 0 = off.
  checkpoint_wall_interval: 0
  # integer, default 3, >= 1. The newest this many checkpoints are kept, older
  # ones deleted.
  checkpoint_keep: 3
  # bool, default true. Write a checkpoint of the final state.
  checkpoint_at_end: true
  # integer steps, default 1, >= 1 steps. A row of diagnostics.csv every this
  # many steps.
  diagnostics_every: 1
  # number s, default 1, >= 0 wall seconds. Wall-clock interval between
  # progress lines on the terminal (--quiet turns them off).
  progress_interval: 1
  # Scene measurements, written to OUT/probes/.
  probes:
    # surge_front.csv: columns time, t_sqrt_g_over_H0, Z, Z_over_Z0, where Z =
    # max over fluid particles of (x + dx_i/2) - origin (the front's edge).
    surge_front:
      # bool, default false. On or off.
      enabled: false
      # number m (times length_scale), default tank.lower[0]. x from which Z is
      # measured.
      # origin: -12.5  # in this file
      # number m (times length_scale), default 1, > 0. Initial front distance
      # (Z/Z0 = 1 at t = 0).
      Z0: 1
      # number m (times length_scale), default 1, > 0. Height of the time scale
      # t sqrt(g/H0).
      H0: 1
    # list of positions (x in 2D, [x, y] in 3D) m (times length_scale), default
    # empty. Positions, inside the tank, where water_height.csv records the
    # water column height, one column per position named H_at_x=<x> (a detached
    # splash above is not counted). In 3D [x, y] pairs (the column along z),
    # columns H_at_x=<x>_y=<y>.
    water_height: [0, 6.25]
    # integer steps, default 1, >= 1 steps. A row of every probes/*.csv file
    # (surge_front, water_height, points) every this many steps, and at t = 0;
    # a restart keeps the schedule (it counts steps from the start).
    every: 1
    # Point probes: points.csv with columns time, then per probe in this order
    # <name>_p, <name>_vx, <name>_vy (3D: and <name>_vz), <name>_n: pressure
    # [Pa] and velocity [m/s] by a Shepard-normalised kernel interpolation over
    # the fluid particles, each with its own h, f = sum_j f_j W(|x - x_j|, h_j)
    # V_j / sum_j W(|x - x_j|, h_j) V_j, V_j = m_j / rho_j, and n = the number
    # of fluid particles whose support (2 h_j) holds the point; an empty
    # support gives p = 0, v = 0, n = 0. Wall ghosts do not take part: a point
    # on a wall plane is a one-sided estimate from the fluid side (the wall
    # pressure, measured at the mean height of the particles in the support:
    # about 0.65 dx above a floor under water at rest, a bias of rho0 g 0.65 dx
    # at h/dx = 1.3). The same to the bit on any number of ranks.
    # list of mappings, default empty. Keys of each item:
    #   name: string, required. Unique; letters, digits and '_'.
    #   position: list[D] m (times length_scale), required. Inside the tank,
    #     wall planes included.
    points:
      - {name: floor, position: [0, 0]}       # on the floor, under the drop
      - {name: wall, position: [-12.5, 2]}    # on the left wall
      - {name: layer, position: [6.25, 5]}    # inside the water layer

# Domain decomposition over MPI ranks: blocks of block_cells^D squares of the
# kernel support (2 h_max) assigned to ranks by METIS, one communication plan
# per layout (the neighbour search has its own, smaller cells).
decomposition:
  # number, default 1.05, >= 1. Repartition (METIS) when the imbalance max/mean
  # cost per rank exceeds this, checked after each refinement wave and every
  # rebalance_every steps.
  rebalance_trigger: 1.05
  # integer, default 2, 2 .. 64. Kernel supports (2 h_max) per block edge: the
  # block is the unit of work assigned to a rank.
  block_cells: 2
  # integer steps, default 50, >= 0. Also check the imbalance every this many
  # steps (0: only after refinement waves), so that the flow alone moving the
  # load is followed. The check is one pass over the owned particles and an
  # all-gather of one number (METIS runs only past the trigger).
  rebalance_every: 50
  # choice (metis | hilbert), default metis. How the blocks are given to ranks.
  # The answer is the same to the bit with either.
  #   metis - METIS on the block graph (rank 0), repartitioned from scratch at
  #     a rebalance and relabelled to overlap the old map;
  #   hilbert - the blocks ordered along a Hilbert curve, cut into one range of
  #     equal cost per rank; a rebalance moves the old cuts, moving the least
  #     cost, until every rank's cost is at most 1 + 0.8 (rebalance_trigger -
  #     1) times the mean (1.04 at the default trigger), so that few particles
  #     move (docs/hpc.md, "Space-filling-curve partition").
  partitioner: metis

# Limits of the machine, checked before anything is allocated.
run:
  # number bytes, default 0, >= 0 (bytes; 0 = from MemAvailable). Memory one
  # rank may use; 0: the node's MemAvailable (/proc/meminfo) divided among the
  # ranks on the node. A case whose estimated memory per rank (particles x
  # bytes per particle) exceeds it is refused with exit code 2.
  max_memory_per_rank: 0
