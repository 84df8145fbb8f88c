// Case files: every kind of bad input is rejected before a run with the file,
// the line and the key path in the message; --set overrides any key; the
// resolved parameters hold the defaults; the schema (src/config/case_schema.cpp)
// maps every choice word to its enum, derives the defaults that depend on
// other keys, checks the tank against the kernel support, and generates
// cases/reference.yaml and docs/case_keys.md as committed.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "src/config.hpp"
#include "src/config/schema.hpp"
#include "src/scene.hpp"

namespace {

const char* kGood = R"(name: t
tank:
  lower: [0, 0]
  upper: [2, 2]
  boundaries: {x_min: no_slip, x_max: free_slip, y_min: no_slip, y_max: open}
gravity: [0, -9.81]
resolution:
  dx: 0.1
time:
  end: 1.0
blocks:
  - shape: rectangle
    lower: [0, 0]
    upper: [1, 1]
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

/// Parsing must throw a ConfigError whose message contains every fragment.
void expect_error(const std::string& text, const std::vector<std::string>& fragments,
                  const std::vector<std::string>& overrides = {}) {
  try {
    sph::parse_case(text, "case.yaml", overrides);
    FAIL() << "no error for fragments " << fragments.front();
  } catch (const sph::ConfigError& e) {
    const std::string msg = e.what();
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "'" << f << "' not in: " << msg;
  }
}

}  // namespace

TEST(Config, GoodCaseResolvesDefaults) {
  const auto c = sph::parse_case(kGood, "case.yaml", {});
  EXPECT_EQ(c.name, "t");
  EXPECT_DOUBLE_EQ(c.dx, 0.1);
  EXPECT_DOUBLE_EQ(c.h_over_dx, 1.3);
  EXPECT_EQ(c.boundary[0][1], sph::BoundaryType::FreeSlip);
  EXPECT_EQ(c.boundary[1][1], sph::BoundaryType::Open);
  // Mach rule: c0 = sqrt(2 g H) / 0.1 with H = 1 m of water.
  EXPECT_NEAR(c.c0, std::sqrt(2 * 9.81 * 1.0) / 0.1, 1e-12);
  EXPECT_EQ(c.refinement.mode, sph::RefinementMode::None);
  EXPECT_DOUBLE_EQ(c.refinement.epsilon, 0.55);
  EXPECT_DOUBLE_EQ(c.refinement.alpha, 0.7);
  EXPECT_DOUBLE_EQ(c.decomposition.rebalance_trigger, 1.05);
  // Resolved parameters carry defaults and derived values.
  EXPECT_DOUBLE_EQ(c.resolved["fluid"]["sound_speed"].as<double>(), c.c0);
  EXPECT_DOUBLE_EQ(c.resolved["viscosity"]["alpha"].as<double>(), 0.1);
  EXPECT_EQ(c.resolved["refinement"]["mode"].as<std::string>(), "none");
}

TEST(Config, SetOverridesAnyKey) {
  const auto c = sph::parse_case(
      kGood, "case.yaml",
      {"resolution.dx=0.05", "blocks.0.upper=[1.5, 0.5]", "refinement.mode=dynamic", "fluid.sound_speed=40"});
  EXPECT_DOUBLE_EQ(c.dx, 0.05);
  EXPECT_DOUBLE_EQ(c.blocks[0].upper[0], 1.5);
  EXPECT_EQ(c.refinement.mode, sph::RefinementMode::Dynamic);
  EXPECT_DOUBLE_EQ(c.c0, 40);
}

TEST(Config, UnknownKey) {
  expect_error(replace(kGood, "  dx: 0.1\n", "  dx: 0.1\n  dxx: 3\n"),
               {"case.yaml:9", "resolution.dxx", "unknown key"});
  expect_error(kGood, {"--set", "resolution.spacing", "unknown key"}, {"resolution.spacing=2"});
}

TEST(Config, WrongType) {
  expect_error(replace(kGood, "dx: 0.1", "dx: fine"),
               {"case.yaml:8", "resolution.dx", "expected a number", "fine"});
  expect_error(replace(kGood, "upper: [2, 2]", "upper: [2, 2, 2]"),
               {"case.yaml:4", "tank.upper", "list of 2"});
  expect_error(replace(kGood, "y_max: open", "y_max: sticky"),
               {"case.yaml:5", "tank.boundaries.y_max", "sticky"});
  expect_error(kGood, {"--set time.end", "expected a number"}, {"time.end=soon"});
}

TEST(Config, ShiftDensityCorrectionNeedsTheKernelCorrection) {
  expect_error(kGood, {"case.yaml", "particle_shifting.correct_density", "kernel_correction.enabled"},
               {"particle_shifting.enabled=true", "particle_shifting.correct_density=true"});
  const auto c =
      sph::parse_case(kGood, "case.yaml",
                      {"particle_shifting.enabled=true", "particle_shifting.correct_density=true",
                       "kernel_correction.enabled=true", "particle_shifting.free_surface=tangential",
                       "particle_shifting.interface=0.5", "refinement.density=linear"});
  EXPECT_TRUE(c.physics.correction.enabled);
  EXPECT_TRUE(c.physics.shifting.correct_density);
  EXPECT_EQ(c.physics.shifting.free_surface, sph::ShiftSurface::Tangential);
  EXPECT_EQ(c.physics.shifting.interface, 0.5);
  EXPECT_EQ(c.refinement.density, sph::DaughterDensity::Linear);
  expect_error(kGood, {"particle_shifting.interface"}, {"particle_shifting.interface=0"});
  EXPECT_EQ(c.physics.correction.surface, sph::CorrectionSurface::Symmetric);
  const auto t = sph::parse_case(kGood, "case.yaml",
                                 {"kernel_correction.enabled=true", "kernel_correction.surface=tangential"});
  EXPECT_EQ(t.physics.correction.surface, sph::CorrectionSurface::Tangential);
  expect_error(kGood, {"kernel_correction.surface", "symmetric", "tangential"},
               {"kernel_correction.surface=normal"});
}

TEST(Config, MissingKey) {
  expect_error(replace(kGood, "time:\n  end: 1.0\n", ""), {"case.yaml", "time.end", "missing"});
  expect_error(replace(kGood, "resolution:\n  dx: 0.1\n", ""), {"case.yaml", "resolution.dx", "missing"});
  expect_error(replace(kGood, "name: t\n", ""), {"case.yaml", "'name'", "missing"});
}

TEST(Config, ImpossibleValues) {
  expect_error(replace(kGood, "dx: 0.1", "dx: 0"), {"case.yaml:8", "resolution.dx", "out of range"});
  expect_error(replace(kGood, "dx: 0.1", "dx: -0.1"), {"case.yaml:8", "resolution.dx", "out of range"});
  expect_error(replace(kGood, "end: 1.0", "end: 0"), {"case.yaml:10", "time.end", "out of range"});
  expect_error(replace(kGood, "upper: [1, 1]", "upper: [3, 1]"),
               {"case.yaml", "blocks.0", "outside the tank"});
  expect_error(replace(kGood, "upper: [2, 2]", "upper: [-1, 2]"), {"case.yaml:4", "tank.upper"});
  expect_error(replace(kGood, "x_max: free_slip", "x_max: periodic"),
               {"case.yaml", "periodic", "both sides"});
  expect_error(kGood, {"--set refinement.epsilon", "out of range"}, {"refinement.epsilon=1.5"});
}

TEST(Config, SyntaxAndOverrideErrors) {
  expect_error("name: [unclosed\n", {"case.yaml:", "YAML syntax error"});
  expect_error(kGood, {"--set", "key.path=value"}, {"resolution.dx"});
  expect_error(kGood, {"--set blocks.3.dx", "past the end"}, {"blocks.3.dx=0.1"});
}

TEST(Config, YamlToJson) {
  const auto c = sph::parse_case(kGood, "case.yaml", {});
  const std::string j = sph::yaml_to_json(c.resolved);
  EXPECT_NE(j.find("\"name\": \"t\""), std::string::npos);
  EXPECT_NE(j.find("\"dx\": 0.1"), std::string::npos);
}

// output.probes.points: [{name, position}], output.probes.every.
TEST(Config, PointProbes) {
  const std::string probes = std::string(kGood) + R"(output:
  probes:
    every: 5
    points:
      - {name: S1, position: [2, 0]}
      - name: mid_2
        position: [0.5, 0.5]
)";
  const auto c = sph::parse_case(probes, "case.yaml", {});
  ASSERT_EQ(c.output.points.size(), 2u);
  EXPECT_EQ(c.output.points[0].name, "S1");
  EXPECT_DOUBLE_EQ(c.output.points[0].position[0], 2.0);  // on the wall plane x = 2: allowed
  EXPECT_EQ(c.output.points[1].name, "mid_2");
  EXPECT_EQ(c.output.probes_every, 5);
  EXPECT_EQ(c.resolved["output"]["probes"]["points"][1]["name"].as<std::string>(), "mid_2");
  EXPECT_EQ(c.resolved["output"]["probes"]["every"].as<int>(), 5);
  // Defaults: no points, every step.
  const auto d = sph::parse_case(kGood, "case.yaml", {});
  EXPECT_TRUE(d.output.points.empty());
  EXPECT_EQ(d.output.probes_every, 1);
  // Lines: every 17, points 18, S1 19, mid_2 20 (name) and 21 (position).
  expect_error(replace(probes, "every: 5", "every: 0"),
               {"case.yaml:17", "output.probes.every", "out of range"});
  expect_error(replace(probes, "name: S1", "name: S 1"),
               {"case.yaml:19", "output.probes.points.0.name", "[A-Za-z0-9_]"});
  expect_error(replace(probes, "name: S1", "name: 'a,b'"), {"case.yaml:19", "output.probes.points.0.name"});
  expect_error(replace(probes, "name: S1", "name: ''"),
               {"case.yaml:19", "output.probes.points.0.name", "non-empty"});
  expect_error(replace(probes, "name: mid_2", "name: S1"),
               {"case.yaml:20", "output.probes.points.1.name", "'S1' is used twice"});
  expect_error(replace(probes, "position: [0.5, 0.5]", "position: [0.5, 2.5]"),
               {"case.yaml:21", "output.probes.points.1.position", "outside the tank"});
  expect_error(replace(probes, "position: [2, 0]", "position: [2.001, 0]"),
               {"case.yaml:19", "output.probes.points.0.position", "outside the tank"});
  expect_error(replace(probes, "position: [0.5, 0.5]", "position: [0.5]"),
               {"case.yaml:21", "output.probes.points.1.position", "list of 2"});
  expect_error(replace(probes, "{name: S1, position: [2, 0]}", "{name: S1}"),
               {"case.yaml:19", "output.probes.points.0.position", "missing"});
  expect_error(replace(probes, "{name: S1, position: [2, 0]}", "{name: S1, position: [2, 0], field: p}"),
               {"case.yaml:19", "output.probes.points.0.field", "unknown key"});
  expect_error(replace(probes, "    points:\n", "    points: 3\n    pointz:\n"),
               {"case.yaml:18", "output.probes.points", "expected a list"});
  // --set with a flow list, and errors in it named as --set.
  const auto s = sph::parse_case(kGood, "case.yaml", {"output.probes.points=[{name: A, position: [1, 1]}]"});
  ASSERT_EQ(s.output.points.size(), 1u);
  EXPECT_EQ(s.output.points[0].name, "A");
  expect_error(kGood, {"--set output.probes.points", "outside the tank"},
               {"output.probes.points=[{name: A, position: [9, 1]}]"});
}

TEST(Config, MergeKeys) {
  // Defaults: off, half the split threshold, 100 calm steps, a wave every 10 steps.
  const sph::CaseConfig c = sph::parse_case(kGood, "case.yaml", {"refinement.velocity_threshold=8"});
  EXPECT_FALSE(c.refinement.merge.enabled);
  EXPECT_DOUBLE_EQ(c.refinement.merge.velocity_threshold, 4.0);
  EXPECT_EQ(c.refinement.merge.min_steps, 100);
  EXPECT_EQ(c.refinement.merge.every, 10);
  EXPECT_DOUBLE_EQ(c.resolved["refinement"]["merge"]["velocity_threshold"].as<double>(), 4.0);
  // The merge threshold must lie below the split threshold (velocity criterion).
  expect_error(kGood, {"refinement.merge.velocity_threshold", "below refinement.velocity_threshold"},
               {"refinement.merge.velocity_threshold=12"});
  expect_error(kGood, {"refinement.merge.min_steps", "out of range"}, {"refinement.merge.min_steps=0"});
  expect_error(kGood, {"refinement.merge", "unknown"}, {"refinement.merge.enable=true"});
}

// 3D: every list key has three entries, blocks are box | sphere, water-height
// probes are (x, y) pairs; 2D names and the rings layout are refused in 3D.
TEST(Config, ThreeDimensionalCase) {
  const char* k3 = R"(name: t3
dimension: 3
tank:
  lower: [0, 0, 0]
  upper: [2, 1, 2]
  boundaries: {x_min: no_slip, x_max: free_slip, y_min: free_slip, y_max: free_slip, z_min: no_slip, z_max: open}
gravity: [0, 0, -9.81]
resolution:
  dx: 0.1
time:
  end: 1.0
blocks:
  - shape: box
    lower: [0, 0, 0]
    upper: [1, 1, 1]
  - shape: sphere
    center: [1.5, 0.5, 1.5]
    radius: 0.2
output:
  probes:
    water_height: [[0.5, 0.5], [1.5, 0.25]]
)";
  const auto c = sph::parse_case(k3, "case.yaml", {});
  EXPECT_EQ(c.dimension, 3);
  ASSERT_EQ(c.boundary.size(), 3u);
  EXPECT_EQ(c.boundary[2][1], sph::BoundaryType::Open);
  EXPECT_EQ(c.blocks[1].shape, sph::BlockSpec::Shape::Circle);
  EXPECT_EQ(c.blocks[1].layout, sph::BlockSpec::Layout::Lattice);  // the 3D default
  ASSERT_EQ(c.output.water_height.size(), 2u);
  EXPECT_DOUBLE_EQ(c.output.water_height[1][0], 1.5);
  EXPECT_DOUBLE_EQ(c.output.water_height[1][1], 0.25);
  expect_error(k3, {"tank.lower"}, {"tank.lower=[0, 0]"});
  expect_error(k3, {"gravity"}, {"gravity=[0, -9.81]"});
  expect_error(k3, {"blocks.0.shape", "box or a sphere"}, {"blocks.0.shape=rectangle"});
  expect_error(k3, {"blocks.1.layout", "2D layout"}, {"blocks.1.layout=rings"});
  expect_error(k3, {"water_height", "[x, y]"}, {"output.probes.water_height=[0.5]"});
  expect_error(k3, {"water_height", "outside the tank"}, {"output.probes.water_height=[[0.5, 1.5]]"});
  expect_error(k3, {"z_max"}, {"tank.boundaries.z_max=periodic"});
  expect_error(kGood, {"blocks.0.shape", "rectangle or a circle"}, {"blocks.0.shape=box"});
  expect_error(kGood, {"dimension", "2 or 3"}, {"dimension=4"});
}

// Every choice word parses to its enum (the one place the words live is the
// schema), and any other word is refused naming the key and the words.
TEST(Config, ChoiceWordsParseOnceIntoEnums) {
  const auto c = sph::parse_case(
      kGood, "case.yaml",
      {"refinement.mode=dynamic", "refinement.criterion=velocity", "refinement.pattern=random_rotation",
       "refinement.density=linear", "density_diffusion.model=antuono", "fluid.negative_pressure=clamp",
       "fluid.initial_pressure=zero", "particle_shifting.free_surface=tangential",
       "kernel_correction.surface=tangential", "tank.boundaries.y_min=free_slip"});
  EXPECT_EQ(c.refinement.mode, sph::RefinementMode::Dynamic);
  EXPECT_EQ(c.refinement.criterion, sph::RefinementCriterion::Velocity);
  EXPECT_EQ(c.refinement.pattern, sph::SplitPattern::RandomRotation);
  EXPECT_EQ(c.refinement.density, sph::DaughterDensity::Linear);
  EXPECT_EQ(c.physics.diffusion.model, sph::Diffusion::Antuono);
  EXPECT_EQ(c.negative_pressure, sph::NegativePressure::Clamp);
  EXPECT_EQ(c.initial_pressure, sph::InitialPressure::Zero);
  EXPECT_EQ(c.physics.shifting.free_surface, sph::ShiftSurface::Tangential);
  EXPECT_EQ(c.physics.correction.surface, sph::CorrectionSurface::Tangential);
  EXPECT_EQ(c.boundary[1][0], sph::BoundaryType::FreeSlip);
  EXPECT_EQ(c.resolved["refinement"]["pattern"].as<std::string>(), "random_rotation");
  expect_error(kGood, {"--set refinement.mode", "'static' is not one of: none | dynamic"},
               {"refinement.mode=static"});
  expect_error(replace(kGood, "x_max: free_slip", "x_max: sticky"),
               {"case.yaml:5", "tank.boundaries.x_max", "'sticky' is not one of: no_slip | free_slip"});

  // Every word of every choice key outside the lists is accepted and kept as
  // given; a word no key has is refused by each of them.
  int keys = 0;
  std::function<void(const sph::schema::Entry&, const std::string&)> visit =
      [&](const sph::schema::Entry& sec, const std::string& prefix) {
        for (const auto& ch : sec.children) {
          const auto& e = *ch;
          const std::string path = prefix + e.name;
          if (e.type == sph::schema::Type::Section) visit(e, path + ".");
          if (e.type != sph::schema::Type::Choice || e.applies) continue;
          ++keys;
          for (const auto& w : e.words) {
            try {
              const auto r = sph::parse_case(kGood, "case.yaml", {path + "=" + w.word});
              std::stringstream p(path);
              YAML::Node n = r.resolved;
              for (std::string part; std::getline(p, part, '.');) {
                const YAML::Node& cn = n;
                n.reset(YAML::Node(cn[part]));
              }
              EXPECT_EQ(n.as<std::string>(), w.word) << path;
            } catch (const sph::ConfigError& err) {  // a cross-key check (one periodic side), not the word
              EXPECT_EQ(std::string(err.what()).find("is not one of"), std::string::npos) << err.what();
            }
          }
          expect_error(kGood, {"--set " + path, "'nonsense' is not one of"}, {path + "=nonsense"});
        }
      };
  visit(sph::schema::case_schema(), "");
  EXPECT_GE(keys, 13);  // 4 sides, mode, criterion, pattern, density, model, 2 fluid, free_surface, surface
}

// Defaults that are functions of keys read before them.
TEST(Config, DerivedDefaults) {
  const auto c =
      sph::parse_case(kGood, "case.yaml",
                      {"time.cfl=0.4", "fluid.mach=0.05", "fluid.density=900", "tank.lower=[-0.5, 0]",
                       "blocks.0.lower=[-0.5, 0]", "blocks.0.split=2", "refinement.velocity_threshold=3"});
  const double vref = std::sqrt(2 * 9.81 * 1.0);  // the block's top is 1 m above the floor
  EXPECT_DOUBLE_EQ(c.reference_speed, vref);
  EXPECT_DOUBLE_EQ(c.c0, vref / 0.05);
  EXPECT_DOUBLE_EQ(c.physics.repulsion.strength, vref * vref);
  EXPECT_DOUBLE_EQ(c.physics.shifting.coefficient, 0.4 * 0.05);
  EXPECT_DOUBLE_EQ(c.refinement.merge.velocity_threshold, 1.5);
  EXPECT_DOUBLE_EQ(c.density_min, 450);
  EXPECT_DOUBLE_EQ(c.density_max, 1800);
  EXPECT_DOUBLE_EQ(c.blocks[0].dx, 0.1);
  EXPECT_EQ(c.blocks[0].level, 2);
  EXPECT_DOUBLE_EQ(c.output.surge_origin, -0.5);
  EXPECT_DOUBLE_EQ(c.resolved["particle_shifting"]["coefficient"].as<double>(), 0.4 * 0.05);
  // Given, a derived key wins, and what derives from it follows.
  const auto g = sph::parse_case(kGood, "case.yaml", {"fluid.reference_speed=5", "fluid.sound_speed=40"});
  EXPECT_DOUBLE_EQ(g.c0, 40);
  EXPECT_DOUBLE_EQ(g.physics.repulsion.strength, 25);
  // A block's layout: rings in 2D; its dx follows resolution.dx in the file's
  // units, scaled once (the resolved parameters keep the file's values).
  const auto d = sph::parse_case(kGood, "case.yaml",
                                 {"length_scale=2", "blocks=[{shape: circle, center: [1, 1], radius: 0.5}]"});
  EXPECT_EQ(d.blocks[0].layout, sph::BlockSpec::Layout::Rings);
  EXPECT_DOUBLE_EQ(d.dx, 0.2);
  EXPECT_DOUBLE_EQ(d.blocks[0].dx, 0.2);
  EXPECT_DOUBLE_EQ(d.blocks[0].radius, 1.0);
  EXPECT_DOUBLE_EQ(d.resolved["blocks"][0]["dx"].as<double>(), 0.1);
  // A derived default is range-checked too: no gravity and no sound speed.
  expect_error(kGood, {"fluid.sound_speed", "out of range", "give it when there is no gravity"},
               {"gravity=[0, 0]"});
}

// What the Runner's constructor and initialise() checked, now checks of the
// schema with the file and the keys in the message.
TEST(Config, TankAgainstTheKernelSupport) {
  // kGood: h = 1.3 * 0.1, twice the support 4 h = 0.52 m.
  expect_error(kGood,
               {"case.yaml", "tank.upper", "walls of axis x are 0.500000 m apart", "4 h_max = 0.520000"},
               {"tank.upper=[0.5, 2]", "blocks.0.upper=[0.5, 1]"});
  expect_error(replace(kGood, "upper: [2, 2]", "upper: [2, 0.51]"),
               {"case.yaml:4", "tank.upper", "walls of axis y"},
               {"tank.boundaries.y_max=no_slip", "blocks.0.upper=[1, 0.5]"});
  // One wall and an open side: no mirror on the other side, no limit.
  EXPECT_NO_THROW(sph::parse_case(
      kGood, "case.yaml", {"tank.upper=[0.5, 2]", "blocks.0.upper=[0.5, 1]", "tank.boundaries.x_max=open"}));
  expect_error(kGood, {"case.yaml", "tank.upper", "periodic axis", "axis x is 0.500000 m"},
               {"tank.upper=[0.5, 2]", "blocks.0.upper=[0.5, 1]", "tank.boundaries.x_min=periodic",
                "tank.boundaries.x_max=periodic"});
  // A smaller h (static splits halve it) makes the same tank fit.
  EXPECT_NO_THROW(sph::parse_case(kGood, "case.yaml",
                                  {"tank.upper=[0.5, 2]", "blocks.0.upper=[0.5, 1]", "blocks.0.split=1"}));
}

// The scene-has-particles check agrees with the particles the scene makes:
// a lattice disc keeps its centre point up to radius dx/2 (less 1e-12 dx).
TEST(Config, SceneWithoutParticles) {
  for (const double r : {0.03, 0.05 - 2e-13, 0.05 - 0.5e-13, 0.05, 0.07}) {
    const std::string blocks =
        "blocks=[{shape: circle, layout: lattice, center: [1, 1], radius: " + std::to_string(r) + "}]";
    char exact[64];
    std::snprintf(exact, sizeof exact, "blocks.0.radius=%.17g", r);
    const bool makes_particles = r >= 0.05 - 1e-13;
    if (!makes_particles) {
      expect_error(kGood, {"case.yaml", "'blocks'", "no particles"}, {blocks, exact});
      continue;
    }
    const auto c = sph::parse_case(kGood, "case.yaml", {blocks, exact});
    std::size_t n = 0;
    sph::enumerate_scene<2>(c, sph::make_eos(c), [&](const sph::SceneParticle<2>&) { ++n; });
    EXPECT_GT(n, 0u) << r;
    EXPECT_TRUE(sph::block_has_particles(c.blocks[0])) << r;
  }
  // A rectangle or a ring disc always has a particle; one empty block among others is no error.
  EXPECT_NO_THROW(sph::parse_case(kGood, "case.yaml",
                                  {"blocks=[{shape: circle, layout: lattice, center: [1, 1], radius: 0.01}, "
                                   "{shape: circle, center: [1, 1], "
                                   "radius: 0.01}]"}));
}

// The memory check's estimate reads the parsed case alone: the block count of
// the decomposition from the tank, h_max and decomposition.block_cells.
TEST(Config, MemoryEstimateFromTheCase) {
  const auto c = sph::load_case(SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml", {});
  // 150 m x 60 m, edge 2 (support) x 1.3 x 0.833334 x 2 (block_cells) = 4.33 m: 35 x 14 blocks.
  EXPECT_DOUBLE_EQ(sph::estimate_block_count(c), 35.0 * 14.0);
  EXPECT_DOUBLE_EQ(sph::estimate_particle_count(c), 30.0 * 30.0);
}

namespace {
std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

// cases/reference.yaml and docs/case_keys.md are what the schema generates;
// regenerate them with the command in the message.
TEST(Config, ReferenceFilesAreGeneratedFromTheSchema) {
  const char* regenerate =
      "regenerate: build/splitsph keys --reference cases/reference.yaml --markdown docs/case_keys.md";
  EXPECT_EQ(read_file(SPLITSPH_SOURCE_DIR "/cases/reference.yaml"), sph::case_reference_yaml()) << regenerate;
  EXPECT_EQ(read_file(SPLITSPH_SOURCE_DIR "/docs/case_keys.md"), sph::case_keys_markdown()) << regenerate;
}

// The generated reference is a valid case that names every key of the
// schema (in 2D), and its resolved parameters hold every key.
TEST(Config, ReferenceCoversEverySchemaKey) {
  const std::string text = sph::case_reference_yaml();
  const auto c = sph::parse_case(text, "reference.yaml", {});
  EXPECT_EQ(c.blocks.size(), 2u);
  EXPECT_FALSE(c.output.points.empty());
  int keys = 0;
  std::function<void(const sph::schema::Entry&, const YAML::Node&, const std::string&)> visit =
      [&](const sph::schema::Entry& sec, const YAML::Node& res, const std::string& prefix) {
        std::set<std::string> names;
        for (const auto& ch : sec.children) {
          const auto& e = *ch;
          if (e.type == sph::schema::Type::Check) {
            EXPECT_FALSE(e.doc.empty()) << prefix << ": a check without doc";
            continue;
          }
          EXPECT_TRUE(names.insert(e.name).second) << prefix + e.name << " declared twice";
          EXPECT_TRUE(!e.doc.empty() || e.type == sph::schema::Type::Section)
              << prefix + e.name << ": no doc";
          if (e.applies) continue;  // 3D only
          ++keys;
          EXPECT_TRUE(res[e.name].IsDefined()) << prefix + e.name << " not in the resolved parameters";
          EXPECT_NE(text.find(e.name + ":"), std::string::npos)
              << prefix + e.name << " not in reference.yaml";
          if (e.type == sph::schema::Type::Section) visit(e, res[e.name], prefix + e.name + ".");
        }
      };
  visit(sph::schema::case_schema(), c.resolved, "");
  EXPECT_GE(keys, 80);
}
