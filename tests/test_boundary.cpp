// Mirror ghosts (src/boundary.hpp add_wall_ghosts), by hand: a particle near
// one wall gets one ghost, near a corner of two walls three (two single
// mirrors and the double mirror), each with the position, velocity v,
// viscous velocity vvisc (per wall type: no-slip reverses all components,
// free-slip the normal one; at a corner both rules in turn), extrapolated
// pressure p + rho g.(x_g - x), density from it, m, h as the particle's,
// kind WallGhost, and an id that is distinct and names the particle and
// the walls. Corners: no-slip x no-slip, no-slip x free-slip (both ways
// round), free-slip x free-slip; open and periodic sides make no ghost.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>

#include "src/boundary.hpp"
#include "tests/test_eos.hpp"

namespace {
using V = sph::Vec<2>;
using PS = sph::ParticleSet<2>;
using BT = sph::BoundaryType;

sph::TaitEos eos() { return sph::testing::water_eos(20); }

sph::Walls<2> walls(BT left, BT right, BT bottom, BT top) {
  sph::Walls<2> w;
  w.lower = V(0, 0);
  w.upper = V(1, 2);
  w.type[0] = {left, right};
  w.type[1] = {bottom, top};
  return w;
}

PS one(const V& x, const V& v, std::uint64_t id) {
  const auto e = eos();
  PS ps;
  ps.resize(1);
  ps.x[0] = x;
  ps.v[0] = v;
  ps.id[0] = id;
  ps.m[0] = 0.4;
  ps.h[0] = 0.026;
  ps.level[0] = 1;
  ps.rho[0] = 1003;
  ps.p[0] = e.pressure(ps.rho[0]);
  ps.grad_rho[0] = V(30, -50);
  ps.kind[0] = static_cast<std::uint8_t>(sph::Kind::Fluid);
  ps.n_owned = 1;
  return ps;
}

struct Expected {
  V x, v, vvisc;
};

/// Ghosts keyed by their wall code (bit 2 d + s: wall s of axis d).
std::map<unsigned, std::size_t> ghosts_by_code(const PS& ps) {
  std::map<unsigned, std::size_t> out;
  for (std::size_t k = ps.n_local(); k < ps.size(); ++k)
    out[static_cast<unsigned>(ps.id[k] >> sph::ids::kGhostShift)] = k;
  return out;
}

void expect_ghosts(const sph::Walls<2>& w, const V& x, const V& v, const std::map<unsigned, Expected>& want) {
  const auto e = eos();
  const V g(0, -9.81);
  const std::uint64_t id = 4711;
  PS ps = one(x, v, id);
  sph::add_wall_ghosts(ps, w, 0.052, e, g, true);
  ASSERT_EQ(ps.n_ghost(), want.size());
  const auto got = ghosts_by_code(ps);
  ASSERT_EQ(got.size(), want.size()) << "ghost ids are not distinct";
  std::set<std::uint64_t> ids{id};
  for (const auto& [code, E] : want) {
    SCOPED_TRACE("ghost code " + std::to_string(code));
    ASSERT_TRUE(got.count(code));
    const std::size_t k = got.at(code);
    EXPECT_TRUE(ids.insert(ps.id[k]).second);
    EXPECT_EQ(ps.id[k] & sph::ids::kRealMask, id);
    EXPECT_EQ(ps.kind[k], static_cast<std::uint8_t>(sph::Kind::WallGhost));
    // Mirroring is 2 w - x and sign flips: exact in floating point.
    EXPECT_EQ(ps.x[k], E.x);
    EXPECT_EQ(ps.v[k], E.v);
    EXPECT_EQ(ps.vvisc[k - ps.n_local()], E.vvisc);
    const double pg = ps.p[0] + ps.rho[0] * g.dot(E.x - x);
    EXPECT_DOUBLE_EQ(ps.p[k], pg);
    EXPECT_DOUBLE_EQ(ps.rho[k], e.density(pg));
    EXPECT_EQ(ps.m[k], ps.m[0]);
    EXPECT_EQ(ps.h[k], ps.h[0]);
    EXPECT_EQ(ps.level[k], ps.level[0]);
    // Density gradient: G_H + R (grad - G_H), R reversing each mirrored axis.
    const double c = e.sound_speed(ps.rho[0]);
    const V gh = ps.rho[0] / (c * c) * g;
    V gr = ps.grad_rho[0] - gh;
    for (int d = 0; d < 2; ++d)
      if (code & (3u << (2 * d))) gr[d] = -gr[d];
    EXPECT_NEAR((ps.grad_rho[k] - (gr + gh)).norm(), 0, 1e-12 * ps.grad_rho[0].norm());
  }
}

const V kV(1.5, -0.7);

TEST(WallGhosts, FarFromWallsNone) {
  expect_ghosts(walls(BT::NoSlip, BT::NoSlip, BT::NoSlip, BT::NoSlip), V(0.5, 1.0), kV, {});
}

TEST(WallGhosts, OneWallEach) {
  // Left no-slip: position and normal velocity mirrored, vvisc = -v.
  expect_ghosts(walls(BT::NoSlip, BT::FreeSlip, BT::FreeSlip, BT::FreeSlip), V(0.01, 1.0), kV,
                {{1u, {V(-0.01, 1.0), V(-1.5, -0.7), V(-1.5, 0.7)}}});
  // Top free-slip (upper plane y = 2): vvisc = v with the normal reversed.
  expect_ghosts(walls(BT::NoSlip, BT::NoSlip, BT::NoSlip, BT::FreeSlip), V(0.5, 1.98), kV,
                {{8u, {V(0.5, 2.0 * 2 - 1.98), V(1.5, 0.7), V(1.5, 0.7)}}});
}

TEST(WallGhosts, CornerNoSlipNoSlip) {
  // Bottom-left: x-mirror (code 1), y-mirror (code 4), double mirror (5).
  // The double mirror's vvisc is v (reversed twice): zero at both walls.
  expect_ghosts(walls(BT::NoSlip, BT::FreeSlip, BT::NoSlip, BT::FreeSlip), V(0.01, 0.02), kV,
                {{1u, {V(-0.01, 0.02), V(-1.5, -0.7), V(-1.5, 0.7)}},
                 {4u, {V(0.01, -0.02), V(1.5, 0.7), V(-1.5, 0.7)}},
                 {5u, {V(-0.01, -0.02), V(-1.5, 0.7), V(1.5, -0.7)}}});
}

TEST(WallGhosts, CornerFreeSlipFreeSlip) {
  // Top-right (planes x = 1, y = 2): vvisc reverses the normals only, so at
  // the corner vvisc = v of the double mirror = -v.
  const double x = 0.985, y = 1.97, xg = 2.0 * 1 - x, yg = 2.0 * 2 - y;
  expect_ghosts(walls(BT::NoSlip, BT::FreeSlip, BT::NoSlip, BT::FreeSlip), V(x, y), kV,
                {{2u, {V(xg, y), V(-1.5, -0.7), V(-1.5, -0.7)}},
                 {8u, {V(x, yg), V(1.5, 0.7), V(1.5, 0.7)}},
                 {10u, {V(xg, yg), V(-1.5, 0.7), V(-1.5, 0.7)}}});
}

TEST(WallGhosts, CornerNoSlipFreeSlip) {
  // Bottom-right: right wall free-slip, floor no-slip.
  const double x = 0.97, y = 0.015, xg = 2.0 * 1 - x;
  expect_ghosts(walls(BT::NoSlip, BT::FreeSlip, BT::NoSlip, BT::FreeSlip), V(x, y), kV,
                {{2u, {V(xg, y), V(-1.5, -0.7), V(-1.5, -0.7)}},
                 {4u, {V(x, -y), V(1.5, 0.7), V(-1.5, 0.7)}},
                 // free-slip across x: (-vx, vy), then no-slip across y: all reversed.
                 {6u, {V(xg, -y), V(-1.5, 0.7), V(1.5, 0.7)}}});
  // Top-left the other way round: left wall no-slip, top free-slip.
  const double y2 = 1.99, yg2 = 2.0 * 2 - y2;
  expect_ghosts(walls(BT::NoSlip, BT::FreeSlip, BT::NoSlip, BT::FreeSlip), V(0.02, y2), kV,
                {{1u, {V(-0.02, y2), V(-1.5, -0.7), V(-1.5, 0.7)}},
                 {8u, {V(0.02, yg2), V(1.5, 0.7), V(1.5, 0.7)}},
                 // no-slip across x: -v, then free-slip across y: (-vx, vy).
                 {9u, {V(-0.02, yg2), V(-1.5, 0.7), V(-1.5, -0.7)}}});
}

TEST(WallGhosts, OpenAndPeriodicSidesMakeNone) {
  auto w = walls(BT::Open, BT::Open, BT::Periodic, BT::Periodic);
  expect_ghosts(w, V(0.01, 0.02), kV, {});
  // A corner of an open side and a wall: only the wall's single mirror.
  w = walls(BT::Open, BT::Open, BT::NoSlip, BT::FreeSlip);
  expect_ghosts(w, V(0.01, 0.02), kV, {{4u, {V(0.01, -0.02), V(1.5, 0.7), V(-1.5, 0.7)}}});
}

TEST(WallGhosts, GhostsOfManyParticlesHaveDistinctIds) {
  const auto e = eos();
  PS ps;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 100; ++j) {
      const std::size_t k = ps.size();
      ps.resize(k + 1);
      ps.x[k] = V((i + 0.5) * 0.02, (j + 0.5) * 0.02);
      ps.id[k] = k;
      ps.rho[k] = 1000;
      ps.p[k] = 0;
      ps.h[k] = 0.026;
      ps.m[k] = 0.4;
    }
  ps.n_owned = ps.size();
  sph::add_wall_ghosts(ps, walls(BT::NoSlip, BT::FreeSlip, BT::NoSlip, BT::FreeSlip), 0.052, e, V(0, -9.81));
  // 3 layers within 0.052 of each wall: 3*(100+100+50+50) single mirrors, 4*9 double.
  EXPECT_EQ(ps.n_ghost(), 3u * 300u + 4u * 9u);
  std::set<std::uint64_t> ids(ps.id.begin(), ps.id.end());
  EXPECT_EQ(ids.size(), ps.size());
}

}  // namespace

namespace {
TEST(PeriodicWrap, IntoTheHalfOpenBox) {
  sph::Walls<2> w = walls(BT::Periodic, BT::Periodic, BT::NoSlip, BT::NoSlip);
  V x(1.25, 0.5);
  sph::wrap_periodic(x, w);
  EXPECT_EQ(x, V(1.25 - 1.0, 0.5));
  x = V(-0.25, 2.5);  // the wall axis is left alone
  sph::wrap_periodic(x, w);
  EXPECT_EQ(x, V(-0.25 + 1.0, 2.5));
  x = V(1.0, 0.5);  // x == upper is the image of lower
  sph::wrap_periodic(x, w);
  EXPECT_EQ(x[0], 0.0);
  x = V(-1e-17, 0.5);  // -tiny + L rounds to upper: taken as lower
  sph::wrap_periodic(x, w);
  EXPECT_EQ(x[0], 0.0);
}
}  // namespace

// 3D: near a corner of three walls a particle has 7 ghosts (3 single
// mirrors, 3 edge double mirrors, the corner triple mirror), each the
// particle mirrored across its subset of walls, with distinct ids; in a
// box of particles every ghost id is distinct.
namespace {
using V3 = sph::Vec<3>;
sph::Walls<3> box3(BT x, BT y, BT z) {
  sph::Walls<3> w;
  w.lower = V3(0, 0, 0);
  w.upper = V3(1, 0.5, 2);
  w.type[0] = {x, x};
  w.type[1] = {y, y};
  w.type[2] = {z, BT::Open};
  return w;
}

TEST(WallGhosts3D, CornerOfThreeWallsHasSevenGhosts) {
  const auto e = eos();
  const V3 g(0, 0, -9.81);
  const auto w = box3(BT::NoSlip, BT::FreeSlip, BT::NoSlip);
  sph::ParticleSet<3> ps;
  ps.resize(1);
  ps.x[0] = V3(0.99, 0.01, 0.02);  // near x_max, y_min, z_min
  ps.v[0] = V3(1.5, -0.7, 0.3);
  ps.id[0] = 4711;
  ps.m[0] = 0.4;
  ps.h[0] = 0.026;
  ps.rho[0] = 1003;
  ps.p[0] = e.pressure(ps.rho[0]);
  ps.n_owned = 1;
  sph::add_wall_ghosts(ps, w, 0.052, e, g);
  ASSERT_EQ(ps.n_ghost(), 7u);
  std::set<std::uint64_t> ids{ps.id[0]};
  const double plane[3] = {1.0, 0.0, 0.0};
  std::set<std::array<double, 3>> positions;
  for (std::size_t k = 1; k < ps.size(); ++k) {
    EXPECT_TRUE(ids.insert(ps.id[k]).second) << "ghost " << k;
    EXPECT_EQ(ps.id[k] & sph::ids::kRealMask, 4711u);
    // Each coordinate is either the particle's or its mirror 2 w - x; the
    // velocity's normal components are reversed exactly where it is mirrored.
    for (int d = 0; d < 3; ++d) {
      const bool mirrored = ps.x[k][d] != ps.x[0][d];
      if (mirrored) {
        EXPECT_EQ(ps.x[k][d], 2 * plane[d] - ps.x[0][d]);
      }
      EXPECT_EQ(ps.v[k][d], mirrored ? -ps.v[0][d] : ps.v[0][d]);
    }
    positions.insert({ps.x[k][0], ps.x[k][1], ps.x[k][2]});
    const double pg = ps.p[0] + ps.rho[0] * g.dot(ps.x[k] - ps.x[0]);
    EXPECT_DOUBLE_EQ(ps.p[k], pg);
  }
  EXPECT_EQ(positions.size(), 7u);  // the 7 non-empty subsets of the 3 walls
}

TEST(WallGhosts3D, GhostsOfABoxHaveDistinctIds) {
  const auto e = eos();
  sph::ParticleSet<3> ps;
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 25; ++j)
      for (int k = 0; k < 20; ++k) {
        const std::size_t n = ps.size();
        ps.resize(n + 1);
        ps.x[n] = V3((i + 0.5) * 0.02, (j + 0.5) * 0.02, (k + 0.5) * 0.02);
        ps.id[n] = n;
        ps.rho[n] = 1000;
        ps.h[n] = 0.026;
        ps.m[n] = 0.008;
      }
  ps.n_owned = ps.size();
  sph::add_wall_ghosts(ps, box3(BT::NoSlip, BT::FreeSlip, BT::NoSlip), 0.052, e, V3(0, 0, -9.81));
  // 3 layers within 0.052 of each of the 5 walls (z_max open): faces, edges
  // (3 x 3 x length) and corners (27 each, 4 corners at the floor).
  const std::size_t faces = 3 * (2 * 25 * 20 + 2 * 50 * 20 + 50 * 25);
  const std::size_t edges = 9 * (4 * 20 + 2 * 50 + 2 * 25);
  const std::size_t corners = 27 * 4;
  EXPECT_EQ(ps.n_ghost(), faces + edges + corners);
  std::set<std::uint64_t> ids(ps.id.begin(), ps.id.end());
  EXPECT_EQ(ids.size(), ps.size());
}
}  // namespace
