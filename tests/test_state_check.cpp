// src/state_check.hpp: a restart's check that the state read is physical.
// A sound set passes, including particles on a wall plane and up to one
// smoothing length behind it, and the periodic axis' lower end; each kind of
// unphysical value is found with its field, component and value; the first
// in storage order is the one reported; duplicate ids are found.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "src/state_check.hpp"

namespace {

using sph::ParticleSet;
using sph::StateBounds;
using V = sph::Vec<2>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kH = 0.013;

/// A tank [0, 1] x [0, 2]: x periodic, y walls below (no slip) and open above.
StateBounds<2> bounds() {
  StateBounds<2> b;
  b.walls.lower = V(0, 0);
  b.walls.upper = V(1, 2);
  b.walls.type[0] = {sph::BoundaryType::Periodic, sph::BoundaryType::Periodic};
  b.walls.type[1] = {sph::BoundaryType::NoSlip, sph::BoundaryType::Open};
  b.h_max = 2 * kH;
  b.max_level = 2;
  return b;
}

/// 50 sound fluid particles, levels 0-2, h kH or h_max.
ParticleSet<2> sound() {
  ParticleSet<2> ps;
  ps.resize(50);
  ps.n_owned = 50;
  for (std::size_t i = 0; i < 50; ++i) {
    ps.id[i] = 1000 + i;
    ps.x[i] = V(0.02 * static_cast<double>(i), 0.5 + 0.01 * static_cast<double>(i));
    ps.v[i] = V(1.0, -2.0);
    ps.a[i] = V(0.0, -9.81);
    ps.rho[i] = 1000;
    ps.drho[i] = -0.5;
    ps.m[i] = 0.1;
    ps.h[i] = i % 2 == 0 ? kH : 2 * kH;
    ps.level[i] = static_cast<std::uint8_t>(i % 3);
    ps.kind[i] = 0;
  }
  return ps;
}

TEST(StateCheck, SoundStatePasses) {
  ParticleSet<2> ps = sound();
  ps.x[0] = V(0, 0);                // the periodic axis' lower end, on the wall plane
  ps.x[1] = V(0.5, -0.9 * 2 * kH);  // behind the wall by less than its h (2 kH)
  ps.x[2] = V(0.5, 2 + 0.5 * kH);   // beyond the open side by less than its h
  ps.h[3] = 2 * kH * (1 + 1e-13);   // h_max to round-off
  EXPECT_FALSE(sph::find_unphysical(ps, bounds()));
  EXPECT_FALSE(sph::find_duplicate_id(ps));
}

/// Sets one value of entry i: field by its dataset name, component or -1.
void set(ParticleSet<2>& ps, std::size_t i, const std::string& field, int c, double value) {
  if (field == "position") ps.x[i][c] = value;
  if (field == "velocity") ps.v[i][c] = value;
  if (field == "acceleration") ps.a[i][c] = value;
  if (field == "smoothing_length") ps.h[i] = value;
  if (field == "mass") ps.m[i] = value;
  if (field == "density") ps.rho[i] = value;
  if (field == "density_rate") ps.drho[i] = value;
  if (field == "level") ps.level[i] = static_cast<std::uint8_t>(value);
  if (field == "kind") ps.kind[i] = static_cast<std::uint8_t>(value);
}

struct Case {
  const char* what;
  const char* field;
  int component;
  double value;        ///< set on entries 31 and 17 (h = 2 kH = 0.026 m)
  const char* reason;  ///< a piece of the reason
};

TEST(StateCheck, EachUnphysicalValueIsFound) {
  const double h = 2 * kH;
  const Case cases[] = {
      {"NaN position", "position", 1, kNaN, "not finite"},
      {"infinite position", "position", 0, -kInf, "not finite"},
      {"behind the wall", "position", 1, -1.5 * h,
       "more than its smoothing length 0.026 m beyond the side y_min at 0 m"},
      {"beyond the open side", "position", 1, 2 + 1.01 * h, "beyond the side y_max at 2 m"},
      {"periodic upper end", "position", 0, 1, "outside the periodic axis [0, 1)"},
      {"periodic below", "position", 0, -1e-9, "outside the periodic axis"},
      {"negative h", "smoothing_length", -1, -kH, "positive"},
      {"zero h", "smoothing_length", -1, 0, "positive"},
      {"h above h_max", "smoothing_length", -1, h * (1 + 1e-9), "h_max = 0.026 m"},
      {"infinite velocity", "velocity", 1, kInf, "not finite"},
      {"zero mass", "mass", -1, 0, "positive"},
      {"NaN mass", "mass", -1, kNaN, "positive"},
      {"negative density", "density", -1, -1000, "positive"},
      {"level too deep", "level", -1, 3, "deepest level 2"},
      {"wall-ghost kind", "kind", -1, 1, "fluid"},
      {"unknown kind", "kind", -1, 200, "fluid"},
      {"NaN acceleration", "acceleration", 0, kNaN, "not finite"},
      {"NaN density rate", "density_rate", -1, kNaN, "not finite"},
  };
  for (const Case& c : cases) {
    ParticleSet<2> ps = sound();
    // Damaged twice: the first in storage order is reported.
    set(ps, 31, c.field, c.component, c.value);
    set(ps, 17, c.field, c.component, c.value);
    const auto bad = sph::find_unphysical(ps, bounds());
    ASSERT_TRUE(bad) << c.what;
    EXPECT_EQ(bad->index, 17u) << c.what;
    EXPECT_EQ(bad->field, c.field) << c.what;
    EXPECT_EQ(bad->component, c.component) << c.what;
    EXPECT_NE(bad->reason.find(c.reason), std::string::npos) << c.what << ": " << bad->reason;
    EXPECT_TRUE(bad->value == c.value || (std::isnan(bad->value) && std::isnan(c.value)))
        << c.what << ": " << bad->value;
  }
}

TEST(StateCheck, DuplicateIdsAreFound) {
  ParticleSet<2> ps = sound();
  ps.id[40] = ps.id[7];
  ps.id[45] = ps.id[3];  // the smaller id is reported
  const auto dup = sph::find_duplicate_id(ps);
  ASSERT_TRUE(dup);
  EXPECT_EQ(dup->first, 3u);
  EXPECT_EQ(dup->second, 45u);
  EXPECT_FALSE(sph::find_unphysical(ps, bounds()));  // a duplicate id alone is not a bad value
}

TEST(StateCheck, ThreeDimensionsAndEmptySets) {
  StateBounds<3> b;
  b.walls.lower = sph::Vec<3>(0, 0, 0);
  b.walls.upper = sph::Vec<3>(1, 1, 1);
  for (auto& t : b.walls.type) t = {sph::BoundaryType::FreeSlip, sph::BoundaryType::FreeSlip};
  b.h_max = kH;
  ParticleSet<3> ps;
  EXPECT_FALSE(sph::find_unphysical(ps, b));
  EXPECT_FALSE(sph::find_duplicate_id(ps));
  ps.resize(1);
  ps.n_owned = 1;
  ps.x[0] = sph::Vec<3>(0.5, 0.5, 1 + 2 * kH);
  ps.v[0] = ps.a[0] = sph::Vec<3>::Zero();
  ps.rho[0] = 1000;
  ps.m[0] = 1;
  ps.h[0] = kH;
  const auto bad = sph::find_unphysical(ps, b);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->field, "position");
  EXPECT_EQ(bad->component, 2);
  EXPECT_NE(bad->reason.find("z_max"), std::string::npos) << bad->reason;
}

}  // namespace
