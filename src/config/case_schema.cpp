// Every key of a case, declared once: type (the member it binds to), unit,
// default or derived default, range, enum words, length scaling, doc text,
// and the checks across keys next to the keys they involve. The machinery
// that reads and documents them is src/config/schema.hpp; cases/reference.yaml
// and docs/case_keys.md are generated from this file by
//   splitsph keys --reference cases/reference.yaml --markdown docs/case_keys.md
//
// Declaration order is reading order: a derived default, range or check may
// use the keys declared before it (fluid.reference_speed needs the blocks,
// wall_repulsion.strength the fluid, particle_shifting.coefficient the time
// step's cfl), and the resolved parameters (parameters.yaml) keep this order.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "src/config/schema.hpp"
#include "src/kernel.hpp"
#include "src/scene.hpp"

namespace sph::schema {
namespace {

using C = CaseConfig;
using Shape = BlockSpec::Shape;
using Layout = BlockSpec::Layout;

constexpr const char* kAxes = "xyz";

const char* kPrologue =
    "splitsph case reference: EVERY key of the case schema, with its type, unit,\n"
    "default, allowed values and what it does. Generated from\n"
    "src/config/case_schema.cpp by\n"
    "  splitsph keys --reference cases/reference.yaml --markdown docs/case_keys.md\n"
    "(tests/test_config.cpp fails when this file differs from what the schema\n"
    "generates: edit the schema, not this file). docs/case_keys.md has the same\n"
    "keys as a table.\n"
    "\n"
    "This file is also a valid case (a water layer with a falling drop; it is\n"
    "not a tuned case):\n"
    "  splitsph run cases/reference.yaml --set time.max_steps=1 --out /tmp/ref\n"
    "\n"
    "Rules that hold for every key:\n"
    "- Unknown keys are an error (a typo never passes silently).\n"
    "- A key marked \"required\" has no default; every other key may be left out\n"
    "  and takes the default shown. Keys shown commented out (\"# key: ...\") have\n"
    "  a default derived from other keys (the value it takes in this file is\n"
    "  shown), or exist only in another dimension or for another shape.\n"
    "- Any key can be overridden from the command line, before validation:\n"
    "    --set resolution.dx=0.4  --set blocks.0.upper.1=12  --set refinement.mode=dynamic\n"
    "  (list elements by index, counted from 0; the value is parsed as YAML, so\n"
    "  --set tank.lower=[0,0] works too).\n"
    "- Errors name the file, the line and the key path, e.g.\n"
    "    case.yaml:8: key 'resolution.dx': value 0 out of range (> 0)\n"
    "  (for a value given by --set: \"case.yaml: --set resolution.dx: key ...\").\n"
    "- Every run writes the fully resolved parameters (defaults and derived\n"
    "  values such as the sound speed filled in) to OUT/parameters.yaml and into\n"
    "  OUT/run.json.\n"
    "Units are SI: m, s, kg, Pa. Types: number (real), integer, bool (true|false),\n"
    "string, choice (one of the listed words), list[D] (D numbers, D = dimension).\n"
    "A length marked \"times length_scale\" is in units of length_scale metres.";

std::string fmt(double v) { return std::to_string(v); }

/// "2D" or "3D" words of a block shape, refused in the other dimension.
std::string shape_for_dimension(const std::string& word, const C& c) {
  const bool three = word == "box" || word == "sphere";
  if (c.dimension == 2 && three) return "in 2D a block is a rectangle or a circle";
  if (c.dimension == 3 && !three) return "in 3D a block is a box or a sphere";
  return "";
}

void declare_top(Section<C>& s) {
  s.key("name", &C::name)
      .example("reference")
      .check([](const std::string& v) {
        return v.empty() || v.find('/') != std::string::npos ? "must be a non-empty name without '/'" : "";
      })
      .doc("Case name: the default output folder is out/<name>; must be non-empty and contain no '/'.");
  s.key("dimension", &C::dimension)
      .def(2)
      .range([](std::int64_t d) { return d == 2 || d == 3; }, "2 or 3")
      .doc(
          "Space dimension. Every list[D] key has D entries; in 3D the axes are x, y, z (tank.boundaries "
          "z_min/z_max), gravity usually points along -z, blocks are box | sphere, and a split makes 8 "
          "daughters (cases/dambreak_3d.yaml, tank_at_rest_3d.yaml, drop_splash_3d.yaml).");
  s.key("length_scale", &C::length_scale)
      .def(1.0)
      .range([](double v) { return v > 0; }, "> 0 (m per length unit of the case)")
      .doc(
          "Metres per length unit of this file: every key marked \"times length_scale\" (tank, spacings, "
          "blocks, zones, probe positions) is multiplied by it, so one --set rescales a whole scene "
          "(cases/dambreak_impact.yaml is written in units of its water depth H). Times, speeds, "
          "densities and gravity are not scaled.");
}

void declare_tank(Section<C>& top) {
  auto t =
      top.section("tank").doc("The tank: an axis-aligned box holding the fluid, one boundary type per side.");
  t.key("lower", &C::lower).unit("m").scaled().example("[-12.5, 0]").doc("Lower corner.");
  t.key("upper", &C::upper).unit("m").scaled().example("[12.5, 20]").doc("Upper corner.");
  t.check(
      [](const C& c) {
        for (std::size_t d = 0; d < c.lower.size(); ++d)
          if (!(c.upper[d] > c.lower[d])) return Issue{"must be above tank.lower on every axis", "upper"};
        return Issue{};
      },
      "tank.upper is above tank.lower on every axis.");
  auto b =
      t.section("boundaries")
          .doc(
              "Boundary type of each side: no_slip - a wall by mirror (ghost) particles, zero velocity at "
              "the wall in the viscous terms; free_slip - a wall by mirror particles, tangential velocity "
              "free; open - no wall: a particle that crosses the side's plane is removed, counted "
              "(particles_left) and its mass booked (mass_left) in run.json and diagnostics.csv; "
              "periodic - the axis wraps around (both sides of the axis).");
  for (std::size_t d = 0; d < 3; ++d) {
    for (int side = 0; side < 2; ++side) {
      const std::string name = std::string(1, kAxes[d]) + (side == 0 ? "_min" : "_max");
      auto k = b.choice(name,
                        [d, side](C& c) -> BoundaryType& {
                          if (c.boundary.size() <= d) c.boundary.resize(d + 1);
                          return c.boundary[d][static_cast<std::size_t>(side)];
                        },
                        {{"no_slip", BoundaryType::NoSlip},
                         {"free_slip", BoundaryType::FreeSlip},
                         {"open", BoundaryType::Open},
                         {"periodic", BoundaryType::Periodic}});
      k.def(BoundaryType::NoSlip)
          .doc(std::string("The side ") + kAxes[d] + " = tank." + (side == 0 ? "lower" : "upper") + "[" +
               std::to_string(d) + "].");
      if (d == 2) k.when([](const C& c) { return c.dimension == 3; }, "in 3D");
      if (d == 1 && side == 1) k.example("open");
    }
    b.check(
        [d](const C& c) {
          if (d >= c.boundary.size()) return Issue{};
          const bool lo = c.boundary[d][0] == BoundaryType::Periodic,
                     hi = c.boundary[d][1] == BoundaryType::Periodic;
          if (lo == hi) return Issue{};
          return Issue{"periodic must be set on both sides of an axis", std::string(1, kAxes[d]) + "_max"};
        },
        std::string("periodic is set on both sides of axis ") + kAxes[d] + " or on neither.");
  }
  top.key("gravity", &C::gravity)
      .unit("m/s^2")
      .zero()
      .example("[0, -9.81]")
      .doc(
          "Gravity vector. Its norm g is used for the automatic reference speed (fluid) and for the "
          "surge-front time axis.");
  auto r = top.section("resolution");
  r.key("dx", &C::dx)
      .unit("m")
      .scaled()
      .range([](double v) { return v > 0; }, "> 0")
      .example("0.833334")
      .doc(
          "Initial particle spacing d_ref of the blocks (a block may set its own dx). The particle mass is "
          "rho0 dx^D.");
  r.key("h_over_dx", &C::h_over_dx)
      .def(1.3)
      .range([](double v) { return v >= 0.5 && v <= 4; }, "0.5 .. 4")
      .doc(
          "Smoothing length over spacing: h = h_over_dx * dx (kernel support 2h). Daughters of a split get "
          "h_d = refinement.alpha * h.");
}

/// A block lies inside the tank (1e-9 m of round-off allowed).
std::string block_inside(const C& c, const BlockSpec& b) {
  for (std::size_t d = 0; d < c.lower.size(); ++d) {
    const double lo = b.shape == Shape::Rectangle ? b.lower[d] : b.center[d] - b.radius;
    const double hi = b.shape == Shape::Rectangle ? b.upper[d] : b.center[d] + b.radius;
    if (lo < c.lower[d] - 1e-9 || hi > c.upper[d] + 1e-9) return "fluid block lies outside the tank";
  }
  return "";
}

void declare_blocks(Section<C>& top) {
  auto b = top.list("blocks", &C::blocks, "a non-empty list of fluid blocks");
  b.at_least(1)
      .doc(
          "Fluid blocks. Particles are placed on a lattice per block, ids in block order then lattice order.")
      .example(
          "- shape: rectangle        # the water layer\n"
          "  lower: [-12.5, 0]\n"
          "  upper: [12.5, 10]\n"
          "- shape: circle           # the drop\n"
          "  center: [0, 13.3]\n"
          "  radius: 2\n"
          "  layout: rings\n"
          "  velocity: [0, -2]");
  const auto rectangle = [](const C&, const BlockSpec& k) { return k.shape == Shape::Rectangle; };
  const auto circle = [](const C&, const BlockSpec& k) { return k.shape == Shape::Circle; };
  b.choice("shape", &BlockSpec::shape,
           {{"rectangle", Shape::Rectangle,
             "(2D) particle centres at lower + (k + 1/2) dx, so that the block's edges are the particle "
             "volumes' edges;"},
            {"box", Shape::Rectangle, "(3D) the same;"},
            {"circle", Shape::Circle, "(2D) a disc (a drop);"},
            {"sphere", Shape::Circle, "(3D) a ball."}})
      .check([](const std::string& w, const C& c) { return shape_for_dimension(w, c); })
      .doc("The block's shape.");
  b.key("dx", &BlockSpec::dx)
      .unit("m")
      .scaled()
      .derive([](const C& c) { return c.dx / c.length_scale; }, "resolution.dx")
      .range([](double v) { return v > 0; }, "> 0")
      .doc("Spacing of this block.");
  b.key("velocity", &BlockSpec::velocity).unit("m/s").zero().doc("Initial velocity of the block.");
  b.key("split", &BlockSpec::split)
      .def(0)
      .range([](std::int64_t v) { return v >= 0 && v <= 4; }, "0 .. 4")
      .doc(
          "Static splits of every particle of the block: each split replaces a particle by 2^D at +-d/4 per "
          "axis (the lattice of half the spacing), m/2^D, h/2; the paper's fully refined drop (19 -> 76).");
  b.key("level", &BlockSpec::level)
      .derive([](const C&, const BlockSpec& k) { return k.split; }, "split")
      .range([](std::int64_t v) { return v >= 0 && v <= 7; }, "0 .. 7")
      .doc(
          "Refinement level recorded on the block's particles: the number of splits behind them (snapshot "
          "field `level`; particles at refinement.max_level are not split again, so the paper's dynamic "
          "drop splash, split 1, starts its 76-particle drop at level 1).");
  b.key("lower", &BlockSpec::lower)
      .unit("m")
      .scaled()
      .when(rectangle, "for a rectangle or box")
      .doc("Lower corner.");
  b.key("upper", &BlockSpec::upper)
      .unit("m")
      .scaled()
      .when(rectangle, "for a rectangle or box")
      .check([](const std::vector<double>&, const C&, const BlockSpec& k) {
        for (std::size_t d = 0; d < k.lower.size(); ++d)
          if (!(k.upper[d] > k.lower[d])) return "must be above lower";
        return "";
      })
      .doc("Upper corner; above lower on every axis.");
  b.key("center", &BlockSpec::center)
      .unit("m")
      .scaled()
      .when(circle, "for a circle or sphere")
      .doc("Centre.");
  b.key("radius", &BlockSpec::radius)
      .unit("m")
      .scaled()
      .when(circle, "for a circle or sphere")
      .range([](double v) { return v > 0; }, "> 0")
      .doc("Radius.");
  b.choice("layout", &BlockSpec::layout,
           {{"rings", Layout::Rings,
             "concentric rings at radius k dx with 6k particles each, the disc's area shared equally (2D "
             "only);"},
            {"lattice", Layout::Lattice,
             "the square lattice points (through the centre) within radius - dx/2, mass rho0 dx^D."}})
      .derive([](const C& c) { return c.dimension == 2 ? Layout::Rings : Layout::Lattice; },
              "rings in 2D, lattice in 3D")
      .when(circle, "for a circle or sphere")
      .check([](const std::string& w, const C& c) {
        return c.dimension == 3 && w == "rings" ? "rings is a 2D layout; a sphere uses lattice" : "";
      })
      .doc("How a circle's particles are placed.");
  b.check(
      [](const C& c, const BlockSpec& k) {
        return Issue{block_inside(c, k), "", k.shape == Shape::Rectangle ? "lower" : "center"};
      },
      "Every block lies inside the tank.");
}

/// The checks of the tank against the blocks' kernel support.
void declare_scene_checks(Section<C>& top) {
  top.check(
      [](const C& c) {
        const double range = CubicSpline<2>::support * max_smoothing_length(c);
        for (std::size_t d = 0; d < c.lower.size(); ++d) {
          const double length = c.upper[d] - c.lower[d];
          const auto wall = [&](int s) {
            return c.boundary[d][static_cast<std::size_t>(s)] == BoundaryType::NoSlip ||
                   c.boundary[d][static_cast<std::size_t>(s)] == BoundaryType::FreeSlip;
          };
          // A particle near both walls would get the mirror ghosts of one only.
          if (wall(0) && wall(1) && length < 2.0 * range)
            return Issue{
                "the walls of axis " + std::string(1, kAxes[d]) + " are " + fmt(length) +
                    " m apart, less than twice the kernel support (4 h_max = " + fmt(2.0 * range) +
                    " m, h_max from resolution.h_over_dx and the blocks' dx and split): mirror ghosts "
                    "of one wall would miss the other",
                "tank.upper"};
          if (c.boundary[d][0] == BoundaryType::Periodic && length < 2.0 * range)
            return Issue{
                "a periodic axis must be at least twice the kernel support (4 h_max = " + fmt(2.0 * range) +
                    " m) long; axis " + std::string(1, kAxes[d]) + " is " + fmt(length) + " m",
                "tank.upper"};
        }
        return Issue{};
      },
      "Two walls of one axis are at least twice the kernel support (4 h_max) apart, and so is a periodic "
      "axis long: h_max = resolution.h_over_dx times the largest block dx / 2^split.");
  top.check(
      [](const C& c) {
        if (std::any_of(c.blocks.begin(), c.blocks.end(), block_has_particles)) return Issue{};
        return Issue{"the scene has no particles (a lattice circle or sphere of radius below dx/2 has none)",
                     "blocks"};
      },
      "The blocks hold at least one particle.");
}

void declare_fluid(Section<C>& top) {
  auto f = top.section("fluid").doc(
      "Weakly compressible fluid, Tait equation of state: p = B ((rho/rho0)^gamma - 1), B = c0^2 rho0 / "
      "gamma.");
  f.key("density", &C::rho0)
      .unit("kg/m^3")
      .def(1000.0)
      .range([](double v) { return v > 0; }, "> 0")
      .doc("Reference density rho0.");
  f.key("gamma", &C::gamma).def(7.0).range([](double v) { return v >= 1; }, ">= 1").doc("Tait exponent.");
  f.key("mach", &C::mach)
      .def(0.1)
      .range([](double v) { return v > 0 && v < 1; }, "0 < mach < 1")
      .doc(
          "Mach number of the reference speed: c0 = reference_speed / mach (Mach 0.1 keeps density "
          "fluctuations ~1%).");
  f.key("reference_speed", &C::reference_speed)
      .unit("m/s")
      .derive(
          [](const C& c) {
            const std::size_t up = c.lower.size() - 1;
            double top_y = -1e300;  // the highest block top
            for (const auto& b : c.blocks)
              top_y = std::max(top_y, b.shape == Shape::Rectangle ? b.upper[up] : b.center[up] + b.radius);
            double g = 0;
            for (double x : c.gravity) g += x * x;
            g = std::sqrt(g);
            return std::sqrt(2.0 * g * (top_y - c.lower[up]));
          },
          "sqrt(2 g H), H = the highest block top above the tank floor (tank.lower of the last axis), g = "
          "|gravity|")
      .range([](double v) { return v >= 0; }, ">= 0")
      .doc("The speed scale of the Mach rule.");
  f.key("sound_speed", &C::c0)
      .unit("m/s")
      .derive([](const C& c) { return c.reference_speed / c.mach; }, "fluid.reference_speed / fluid.mach")
      .range([](double v) { return v > 0; }, "> 0 (give it when there is no gravity)")
      .doc("c0. Give it explicitly when there is no gravity (the derived value would be 0, an error).");
  f.choice("negative_pressure", &C::negative_pressure,
           {{"allow", NegativePressure::Allow, "the equation of state as it is;"},
            {"clamp", NegativePressure::Clamp,
             "p = max(p, 0), no tension (keeps a spreading front from pulling itself through a wall)."}})
      .def(NegativePressure::Allow)
      .doc("Negative pressures.");
  f.choice("initial_pressure", &C::initial_pressure,
           {{"hydrostatic", InitialPressure::Hydrostatic,
             "rectangle blocks start with p = rho0 |g| (top - y) below their own top, and the matching "
             "density;"},
            {"zero", InitialPressure::Zero, "p = 0, rho = rho0."}})
      .def(InitialPressure::Hydrostatic)
      .doc("The initial pressure. Circles always start at rho0.");
  f.key("density_min", &C::density_min)
      .unit("kg/m^3")
      .derive([](const C& c) { return 0.5 * c.rho0; }, "0.5 fluid.density")
      .range([](double v, const C& c) { return v >= 0 && v < c.rho0; }, ">= 0 and < fluid.density")
      .doc(
          "Blow-up bound: a fluid density outside [density_min, density_max] (or a non-finite position, "
          "velocity or density) stops the run on every rank at that step with one message naming the "
          "particle, a last snapshot snapshots/blowup_NNNNNN.h5 and exit code 4.");
  f.key("density_max", &C::density_max)
      .unit("kg/m^3")
      .derive([](const C& c) { return 2.0 * c.rho0; }, "2 fluid.density")
      .range([](double v, const C& c) { return v > c.rho0; }, "> fluid.density")
      .doc("Blow-up bound (see density_min).");
  auto v = top.section("viscosity")
               .doc(
                   "Monaghan artificial viscosity (applied only for approaching pairs) and an optional "
                   "laminar viscosity "
                   "(Morris, Fox & Zhu 1997).");
  v.key("alpha", [](C& c) -> double& { return c.physics.viscosity.alpha; })
      .def(0.1)
      .range([](double x) { return x >= 0; }, ">= 0")
      .doc("alpha_Pi (linear term).");
  v.key("beta", [](C& c) -> double& { return c.physics.viscosity.beta; })
      .def(0.0)
      .range([](double x) { return x >= 0; }, ">= 0")
      .doc("beta_Pi (quadratic term).");
  v.key("laminar", [](C& c) -> double& { return c.physics.laminar.nu; })
      .unit("m^2/s")
      .def(0.0)
      .range([](double x) { return x >= 0; }, ">= 0 (kinematic viscosity, m^2/s; 0 = off)")
      .doc("Kinematic viscosity nu; 0 = off.");
}

void declare_walls_and_diffusion(Section<C>& top) {
  using W = WallRepulsionParams;
  auto w =
      top.section("wall_repulsion", [](C& c) -> W& { return c.physics.repulsion; })
          .doc(
              "Wall repulsion (Monaghan 1994's Lennard-Jones form, exponents 4 and 2): a fluid particle "
              "closer to a wall plane (no_slip or free_slip side) than r0 = distance * its spacing d = "
              "h/(h/dx) is pushed back with D ((r0/y)^4 - (r0/y)^2) / y. Zero on any lattice whose first "
              "layer sits at d/2; it is what keeps wall_crossings at 0.");
  w.key("enabled", &W::enabled).def(true).doc("On or off.");
  w.key("distance", &W::distance)
      .def(0.25)
      .range([](double x) { return x > 0 && x <= 0.5; }, "0 < distance <= 0.5 (fraction of the spacing)")
      .doc("r0 / d.");
  w.key("strength", &W::strength)
      .unit("m^2/s^2")
      .derive(
          [](const C& c) {
            const double vref = c.reference_speed > 0 ? c.reference_speed : c.mach * c.c0;
            return vref * vref;
          },
          "fluid.reference_speed^2 (2 g H with the Mach rule; (mach sound_speed)^2 when it is 0)")
      .range([](double x) { return x > 0; }, "> 0 (m^2/s^2)")
      .doc("D.");
  using DD = DensityDiffusionParams;
  auto dd =
      top.section("density_diffusion", [](C& c) -> DD& { return c.physics.diffusion; })
          .doc(
              "Density diffusion (delta-SPH) in the continuity equation: + delta c0 sum_j h_ij psi_ij . "
              "grad_i W_ij V_j (src/physics.hpp).");
  dd.choice(
        "model", &DD::model,
        {{"none", Diffusion::None, "off;"},
         {"molteni", Diffusion::Molteni, "Molteni & Colagrossi 2009;"},
         {"fourtakas", Diffusion::Fourtakas,
          "Molteni's form on the density less its hydrostatic part (Fourtakas et al. 2019): keeps a column "
          "at rest in equilibrium at walls;"},
         {"antuono", Diffusion::Antuono,
          "renormalised density gradient from a first pass (Antuono et al. 2010/2012); one more loop and "
          "one more halo exchange per step."}})
      .def(Diffusion::None)
      .doc("The form of psi_ij.");
  dd.key("delta", &DD::delta)
      .def(0.1)
      .range([](double x) { return x >= 0 && x <= 1; }, "0 <= delta <= 1")
      .doc("delta.");
  auto t = top.section("time");
  t.key("end", &C::t_end)
      .unit("s")
      .range([](double x) { return x > 0; }, "> 0")
      .example("2.0")
      .doc("Simulated end time.");
  t.key("cfl", &C::cfl)
      .def(0.2)
      .range([](double x) { return x > 0 && x <= 1; }, "0 < cfl <= 1")
      .doc(
          "Time-step factor: dt = cfl min(h/(c + max|mu|), sqrt(h/|a|)) (and <= 0.125 h^2/nu with laminar).");
  t.key("max_steps", &C::max_steps)
      .unit("steps")
      .def(0)
      .range([](std::int64_t x) { return x >= 0; }, ">= 0")
      .doc("Stop after this many steps; 0 = no limit.");
}

void declare_corrections(Section<C>& top) {
  using P = ShiftingParams;
  auto ps =
      top.section("particle_shifting", [](C& c) -> P& { return c.physics.shifting; })
          .doc(
              "Particle shifting (Sun et al. 2017, delta+-SPH): after each step every fluid particle with "
              "a full support (Shepard sum >= 0.95, so not the free surface or a splash) moves by dr = -A "
              "(2h)^2 sum_j (1 + R (W_ij/W(d))^4) grad_i W(h_j) V_j (R = tensile), at most 0.1 h; velocity "
              "and density "
              "unchanged. Keeps a low-viscosity square lattice from rearranging "
              "(cases/tank_at_rest_long.yaml).");
  ps.key("enabled", &P::enabled).def(false).doc("On or off.");
  ps.key("coefficient", &P::coefficient)
      .derive([](const C& c) { return c.cfl * c.mach; }, "time.cfl * fluid.mach")
      .range([](double x) { return x > 0 && x <= 0.1; }, "0 < coefficient <= 0.1")
      .doc("A.");
  ps.choice(
        "free_surface", &P::free_surface,
        {{"none", ShiftSurface::None, "no shift where the Shepard sum is below 0.95;"},
         {"tangential", ShiftSurface::Tangential,
          "where it is in [0.5, 0.95) (the surface layers), the part of dr along the surface, dr - (dr.n) "
          "n, n = -grad C/|grad C| (Sun et al. 2017): the surface layers are regularised along the surface, "
          "not pushed out of it."}})
      .def(ShiftSurface::None)
      .doc("The shift near the free surface.");
  ps.key("interface", &P::interface)
      .def(1.0)
      .range([](double x) { return x > 0 && x <= 1; }, "0 < interface <= 1")
      .doc(
          "Factor of dr for a particle with a neighbour of another smoothing length in its sum (a refinement "
          "interface), where no arrangement makes the two lattices' concentration uniform, so a full shift "
          "never vanishes and drifts particles across the interface.");
  ps.key("tensile", &P::tensile)
      .def(0.2)
      .range([](double x) { return x >= 0 && x <= 1; }, "0 <= tensile <= 1")
      .doc(
          "R of the tensile term (1 + R (W_ij/W(d))^4): it pushes apart pairs closer than the spacing d, "
          "against the clustering of the tensile instability (Sun et al. 2017 use 0.2); 0 = the plain "
          "gradient of the concentration.");
  ps.key("correct_density", &P::correct_density)
      .def(false)
      .doc(
          "With kernel_correction: a shifted particle with a full support takes the density of its new "
          "place to first order, rho += dr . grad rho, grad rho = (corrected pressure gradient) / c^2.");
  using K = KernelCorrectionParams;
  auto kc =
      top.section("kernel_correction", [](C& c) -> K& { return c.physics.correction; })
          .doc(
              "Kernel-gradient correction of the pressure term (Bonet & Lok 1999): every fluid particle "
              "with a full support (Shepard sum sum_j V_j W(x_ij, h_j) >= 0.95, each neighbour's own "
              "kernel) takes -(1/rho_i) sum_j V_j (p_j - p_i) L_i grad_i W_ij instead of the symmetric "
              "form, L_i = [sum_j V_j x_ji (x) grad_i W_ij]^-1: exact for a linear pressure on any "
              "arrangement and across a jump of h (daughters next to parents). Momentum is then "
              "conserved only to the accuracy of the correction. One more pass over the neighbours per "
              "step.");
  kc.key("enabled", &K::enabled).def(false).doc("On or off.");
  kc.choice(
        "surface", &K::surface,
        {{"symmetric", CorrectionSurface::Symmetric, "the symmetric form;"},
         {"tangential", CorrectionSurface::Tangential,
          "the symmetric form's part along the surface normal n = -grad C/|grad C| (its p_i term holds the "
          "surface) and the corrected form's part along the surface, so that a jump of h along the surface "
          "(the edge of a refined zone) pushes no particle sideways."}})
      .def(CorrectionSurface::Symmetric)
      .doc("The pressure term near the free surface (Shepard sum in [0.5, 0.95), det >= 0.25).");
  top.check(
      [](const C& c) {
        const auto& ph = c.physics;
        if (!ph.shifting.enabled || !ph.shifting.correct_density || ph.correction.enabled) return Issue{};
        return Issue{
            "needs kernel_correction.enabled: true (the density gradient is the corrected pressure "
            "gradient)",
            "particle_shifting.correct_density"};
      },
      "particle_shifting.correct_density needs kernel_correction.enabled.");
}

void declare_merge(Section<C::Refinement>& r) {
  using M = C::Refinement::Merge;
  auto m =
      r.section("merge", &C::Refinement::merge)
          .doc(
              "Coarsening (src/refine/merge.hpp), with mode dynamic: at every refinement wave a daughter "
              "that fails the criterion with a margin (velocity: |v| < merge.velocity_threshold; zone: "
              "outside every zone) counts `every` calm steps, any other resets its count. The 2^D "
              "daughters of one split merge back into their parent (its id, mass and h) when all have "
              "been calm for min_steps and lie within the parent's h of their centre of mass; a daughter "
              "calm for 2 min_steps whose group cannot merge (a sibling far away or split further) is an "
              "orphan, and orphans of the same level merge 2^D by 2^D with their nearest (every "
              "min_steps steps; a fresh id).");
  m.key("enabled", &M::enabled).def(false).doc("On or off.");
  m.key("velocity_threshold", &M::velocity_threshold)
      .unit("m/s")
      .derive([](const C& c) { return 0.5 * c.refinement.velocity_threshold; },
              "refinement.velocity_threshold / 2")
      .range([](double x) { return x > 0; }, "> 0")
      .check([](double x, const C& c) {
        return c.refinement.criterion == RefinementCriterion::Velocity &&
                       !(x < c.refinement.velocity_threshold)
                   ? "must be below refinement.velocity_threshold (the band between them keeps a merged "
                     "particle from splitting again at once)"
                   : "";
      })
      .doc("Calm below this |v|; below refinement.velocity_threshold with the velocity criterion.");
  m.key("min_steps", &M::min_steps)
      .unit("steps")
      .def(100)
      .range([](std::int64_t x) { return x >= 1 && x <= 60000; }, "1 .. 60000 steps")
      .doc("Calm steps before a merge.");
  m.key("every", &M::every)
      .unit("steps")
      .def(10)
      .range([](std::int64_t x) { return x >= 1; }, ">= 1 steps")
      .doc(
          "Steps between merge waves (each costs a halo exchange); merges happen at the refinement waves "
          "that fall on them.");
}

void declare_refinement(Section<C>& top) {
  using R = C::Refinement;
  auto r =
      top.section("refinement", &C::refinement)
          .doc(
              "Particle refinement (src/refine/refine.hpp). A refined particle of level k is replaced by 2^D "
              "daughters at the corners of a square (cube) of side epsilon*d_ref(k) centred on it, d_ref(k) "
              "= "
              "dx / 2^k, with m/2^D, the parent's velocity, h_d = alpha h and level k + 1; their density "
              "is the CSPM interpolation at their positions (or its linear correction). A parent whose "
              "daughters would come closer than d_ref(k+1)/4 to a wall is left unsplit in that wave.");
  r.choice("mode", &R::mode,
           {{"none", RefinementMode::None, "no refinement;"},
            {"dynamic", RefinementMode::Dynamic,
             "split particles during the run, in waves (every `every` steps), when they meet the criterion: "
             "the paper's dynamic refinement."}})
      .def(RefinementMode::None)
      .doc(
          "The paper's \"fully refined\" runs are not a mode: they are plain runs at half the spacing "
          "(resolution.dx halved, same h_over_dx; cases/dambreak.yaml).");
  r.choice("criterion", &R::criterion,
           {{"velocity", RefinementCriterion::Velocity, "split when |v| > velocity_threshold;"},
            {"zone", RefinementCriterion::Zone, "split inside any of the zones (needs at least one zone)."}})
      .def(RefinementCriterion::Velocity)
      .doc("Which particles split.");
  r.key("velocity_threshold", &R::velocity_threshold)
      .unit("m/s")
      .def(10.0)
      .range([](double x) { return x > 0; }, "> 0")
      .doc("v_max of the velocity criterion.");
  r.key("epsilon", &R::epsilon)
      .def(0.55)
      .range([](double x) { return x > 0 && x < 1; }, "0 < epsilon < 1")
      .doc("Daughter square side / d_ref(k).");
  r.key("alpha", &R::alpha)
      .def(0.7)
      .range([](double x) { return x > 0 && x <= 1; }, "0 < alpha <= 1")
      .doc("Daughter h / parent h.");
  r.choice(
       "pattern", &R::pattern,
       {{"aligned", SplitPattern::Aligned, "the daughters' square is axis-aligned;"},
        {"random_rotation", SplitPattern::RandomRotation,
         "rotated by an angle in [0, pi/2) drawn from (seed, parent id): the same on any number of ranks."}})
      .def(SplitPattern::Aligned)
      .doc("Orientation of the daughters.");
  r.choice("density", &R::density,
           {{"shepard", DaughterDensity::Shepard, "the CSPM (Shepard) estimate, the paper's eq. 5;"},
            {"linear", DaughterDensity::Linear,
             "its linear moving-least-squares correction, exact for a linear density also where the support "
             "is cut by the free surface (where the Shepard value is that of a deeper point)."}})
      .def(DaughterDensity::Shepard)
      .doc("The daughters' density.");
  r.key("seed", &R::seed)
      .def(12345)
      .range([](std::int64_t x) { return x >= 0; }, ">= 0")
      .doc("Key of the random_rotation angles.");
  r.key("max_level", &R::max_level)
      .def(1)
      .range([](std::int64_t x) { return x >= 1 && x <= 7; }, "1 .. 7")
      .doc(
          "Particles at this level are not split again: an original particle is split at most max_level "
          "times (level 0 = original).");
  r.key("every", &R::every)
      .unit("steps")
      .def(1)
      .range([](std::int64_t x) { return x >= 1; }, ">= 1 steps")
      .doc("Steps between refinement waves.");
  auto z = r.list("zones", &R::zones, "a list of boxes")
               .doc("Regions of the zone criterion (closed boxes); unused by the velocity criterion.")
               .example("- lower: [-12.5, 0]\n  upper: [12.5, 10]");
  z.key("lower", &ZoneSpec::lower).unit("m").scaled().doc("Lower corner.");
  z.key("upper", &ZoneSpec::upper).unit("m").scaled().doc("Upper corner.");
  declare_merge(r);
  r.check(
      [](const C& c) {
        const auto& ref = c.refinement;
        if (ref.mode == RefinementMode::None || ref.criterion != RefinementCriterion::Zone ||
            !ref.zones.empty())
          return Issue{};
        return Issue{"criterion 'zone' needs at least one zone", "zones"};
      },
      "The zone criterion (with a mode other than none) has at least one zone.");
}

std::string inside_tank(const std::vector<double>& x, const C& c) {
  for (std::size_t a = 0; a < x.size(); ++a)
    if (x[a] < c.lower[a] || x[a] > c.upper[a]) return "outside";
  return "";
}

void declare_probes(Section<C::Output>& o) {
  using O = C::Output;
  auto p = o.section("probes").doc("Scene measurements, written to OUT/probes/.");
  auto sf = p.section("surge_front")
                .doc(
                    "surge_front.csv: columns time, t_sqrt_g_over_H0, Z, Z_over_Z0, where Z = max over fluid "
                    "particles of (x + dx_i/2) - origin (the front's edge).");
  sf.key("enabled", &O::surge_front).def(false).doc("On or off.");
  sf.key("origin", &O::surge_origin)
      .unit("m")
      .scaled()
      .derive([](const C& c) { return c.lower[0] / c.length_scale; }, "tank.lower[0]")
      .doc("x from which Z is measured.");
  sf.key("Z0", &O::surge_Z0)
      .unit("m")
      .scaled()
      .def(1.0)
      .range([](double x) { return x > 0; }, "> 0")
      .doc("Initial front distance (Z/Z0 = 1 at t = 0).");
  sf.key("H0", &O::surge_H0)
      .unit("m")
      .scaled()
      .def(1.0)
      .range([](double x) { return x > 0; }, "> 0")
      .doc("Height of the time scale t sqrt(g/H0).");
  p.key("water_height", &O::water_height)
      .unit("m")
      .scaled()
      .each([](const std::vector<double>& x, const C& c) {
        return inside_tank(x, c).empty() ? "" : "probe outside the tank";
      })
      .example("[0, 6.25]")
      .doc(
          "Positions, inside the tank, where water_height.csv records the water column height, one column "
          "per position named H_at_x=<x> (a detached splash above is not counted). In 3D [x, y] pairs (the "
          "column along z), columns H_at_x=<x>_y=<y>.");
  p.key("every", &O::probes_every)
      .unit("steps")
      .def(1)
      .range([](std::int64_t x) { return x >= 1; }, ">= 1 steps")
      .doc(
          "A row of every probes/*.csv file (surge_front, water_height, points) every this many steps, and "
          "at "
          "t = 0; a restart keeps the schedule (it counts steps from the start).");
  auto pt =
      p.list("points", &O::points, "a list of {name, position}")
          .doc(
              "Point probes: points.csv with columns time, then per probe in this order <name>_p, "
              "<name>_vx, <name>_vy (3D: and <name>_vz), <name>_n: pressure [Pa] and velocity [m/s] by a "
              "Shepard-normalised kernel interpolation over the fluid particles, each with its own h, f = "
              "sum_j f_j W(|x - x_j|, h_j) V_j / sum_j W(|x - x_j|, h_j) V_j, V_j = m_j / rho_j, and n = "
              "the number of fluid particles whose support (2 h_j) holds the point; an empty support "
              "gives p = 0, v = 0, n = 0. Wall ghosts do not take part: a point on a wall plane is a "
              "one-sided estimate from the fluid side (the wall pressure, measured at the mean height of "
              "the particles in the support: about 0.65 dx above a floor under water at rest, a bias of "
              "rho0 g 0.65 dx at h/dx = 1.3). The same to the bit on any number of ranks.")
          .example(
              "- {name: floor, position: [0, 0]}       # on the floor, under the drop\n"
              "- {name: wall, position: [-12.5, 2]}    # on the left wall\n"
              "- {name: layer, position: [6.25, 5]}    # inside the water layer");
  pt.key("name", &PointProbeSpec::name)
      .check([](const std::string& n) {
        const bool word = !n.empty() && std::all_of(n.begin(), n.end(), [](char ch) {
          return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_';
        });
        return word ? std::string()
                    : "'" + n +
                          "': a probe name must be non-empty and made of [A-Za-z0-9_] (it names CSV columns)";
      })
      .check([](const std::string& n, const C& c, const PointProbeSpec& self) {
        for (const auto& q : c.output.points)
          if (&q != &self && q.name == n) return "probe name '" + n + "' is used twice";
        return std::string();
      })
      .doc("Unique; letters, digits and '_'.");
  pt.key("position", &PointProbeSpec::position)
      .unit("m")
      .scaled()
      .check([](const std::vector<double>&, const C& c, const PointProbeSpec& self) {
        return inside_tank(self.position, c).empty()
                   ? std::string()
                   : "probe '" + self.name + "' lies outside the tank (wall planes are allowed)";
      })
      .doc("Inside the tank, wall planes included.");
}

void declare_output(Section<C>& top) {
  using O = C::Output;
  auto o = top.section("output", &C::output);
  o.key("snapshot_every", &O::snapshot_every)
      .unit("s")
      .def(0.0)
      .range([](double x) { return x >= 0; }, ">= 0 simulated seconds")
      .doc(
          "Interval between snapshots (snapshots/snapshot_NNNNNN.h5 + snapshots.xdmf); 0 = off. The time "
          "step "
          "is cut to land on each snapshot time. The initial state is always written when on.");
  o.key("checkpoint_every", &O::checkpoint_every)
      .unit("s")
      .def(0.0)
      .range([](double x) { return x >= 0; }, ">= 0 simulated seconds")
      .doc(
          "Interval between checkpoints (checkpoints/checkpoint_NNNNNN.h5, everything needed to go on with "
          "`splitsph run CASE --out DIR --restart latest` or a file); 0 = off. A run stopped by SIGTERM, "
          "SIGUSR1 or a file DIR/STOP writes one and exits.");
  o.key("checkpoint_wall_interval", &O::checkpoint_wall_interval)
      .unit("s")
      .def(0.0)
      .range([](double x) { return x >= 0; }, ">= 0 wall seconds")
      .doc("Also a checkpoint whenever this much wall-clock time has passed since the last one; 0 = off.");
  o.key("checkpoint_keep", &O::checkpoint_keep)
      .def(3)
      .range([](std::int64_t x) { return x >= 1; }, ">= 1")
      .doc("The newest this many checkpoints are kept, older ones deleted.");
  o.key("checkpoint_at_end", &O::checkpoint_at_end).def(true).doc("Write a checkpoint of the final state.");
  o.key("diagnostics_every", &O::diagnostics_every)
      .unit("steps")
      .def(1)
      .range([](std::int64_t x) { return x >= 1; }, ">= 1 steps")
      .doc("A row of diagnostics.csv every this many steps.");
  o.key("progress_interval", &O::progress_interval)
      .unit("s")
      .def(1.0)
      .range([](double x) { return x >= 0; }, ">= 0 wall seconds")
      .doc("Wall-clock interval between progress lines on the terminal (--quiet turns them off).");
  declare_probes(o);
}

void declare_machine(Section<C>& top) {
  using Dc = C::Decomposition;
  auto d =
      top.section("decomposition", &C::decomposition)
          .doc(
              "Domain decomposition over MPI ranks: blocks of block_cells^D squares of the kernel support "
              "(2 h_max) assigned to ranks by METIS, one communication plan per layout (the neighbour "
              "search has its own, smaller cells).");
  d.key("rebalance_trigger", &Dc::rebalance_trigger)
      .def(1.05)
      .range([](double x) { return x >= 1; }, ">= 1")
      .doc(
          "Repartition (METIS) when the imbalance max/mean cost per rank exceeds this, checked after each "
          "refinement wave and every rebalance_every steps.");
  d.key("block_cells", &Dc::block_cells)
      .def(2)
      .range([](std::int64_t x) { return x >= 2 && x <= 64; }, "2 .. 64")
      .doc("Kernel supports (2 h_max) per block edge: the block is the unit of work assigned to a rank.");
  d.key("rebalance_every", &Dc::rebalance_every)
      .unit("steps")
      .def(50)
      .range([](std::int64_t x) { return x >= 0; }, ">= 0")
      .doc(
          "Also check the imbalance every this many steps (0: only after refinement waves), so that the flow "
          "alone moving the load is followed. The check is one pass over the owned particles and an "
          "all-gather of one number (METIS runs only past the trigger).");
  d.choice(
       "partitioner", &Dc::partitioner,
       {{"metis", PartitionerChoice::Metis,
         "METIS on the block graph (rank 0), repartitioned from scratch at a rebalance and relabelled "
         "to overlap the old map;"},
        {"hilbert", PartitionerChoice::Hilbert,
         "the blocks ordered along a Hilbert curve, cut into one range of equal cost per rank; a "
         "rebalance moves the old cuts, moving the least cost, until every rank's cost is at most 1 + 0.8 "
         "(rebalance_trigger - 1) times the mean (1.04 at the default trigger), so that few particles "
         "move (docs/hpc.md, \"Space-filling-curve partition\")."}})
      .def(PartitionerChoice::Metis)
      .doc("How the blocks are given to ranks. The answer is the same to the bit with either.");
  auto r = top.section("run").doc("Limits of the machine, checked before anything is allocated.");
  r.key("max_memory_per_rank", &C::max_memory_per_rank)
      .unit("bytes")
      .def(0.0)
      .range([](double x) { return x >= 0; }, ">= 0 (bytes; 0 = from MemAvailable)")
      .doc(
          "Memory one rank may use; 0: the node's MemAvailable (/proc/meminfo) divided among the ranks on "
          "the "
          "node. A case whose estimated memory per rank (particles x bytes per particle) exceeds it is "
          "refused with exit code 2.");
}

Entry build() {
  Entry root;
  root.doc = kPrologue;
  Section<C> top(root);
  declare_top(top);
  declare_tank(top);
  declare_blocks(top);
  declare_scene_checks(top);
  declare_fluid(top);
  declare_walls_and_diffusion(top);
  declare_corrections(top);
  declare_refinement(top);
  declare_output(top);
  declare_machine(top);
  return root;
}

}  // namespace

const Entry& case_schema() {
  static const Entry root = build();
  return root;
}

}  // namespace sph::schema
