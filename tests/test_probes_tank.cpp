// Point probes in the whole solver (Runner::point_probes): accuracy in the
// tank at rest (cases/hydrostatic.yaml), including the one-sided estimate on
// the floor, and the same values on every rank. Registered np1 and np2,
// label slow (a 0.5 s run: ~5 s in Release, minutes under the sanitizers).
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "app/runner.hpp"
#include "src/probes.hpp"
#include "src/scene.hpp"

namespace {
using V = sph::Vec<2>;
using K = sph::CubicSpline<2>;
}  // namespace

namespace {

sph::app::RunOptions quiet() {
  sph::app::RunOptions o;
  o.quiet = true;
  o.write_outputs = false;
  return o;
}

/// W-weighted mean height of the initial lattice particles in the support of
/// a probe at (x, 0): the height whose hydrostatic pressure a one-sided
/// Shepard estimate on the floor returns (V_j = m/rho_j, equal here, varies
/// by 2.5e-4 over the 2.6 dx of the support, which moves the estimate by
/// ~0.01 Pa = 2e-6 rho0 g H).
double floor_mean_height(double x, double dx, double h, int nx, int ny) {
  double w = 0, wy = 0;
  for (int i = 0; i < nx; ++i)
    for (int k = 0; k < ny; ++k) {
      const V xj((i + 0.5) * dx, (k + 0.5) * dx);
      const double wj = K::W((V(x, 0) - xj).norm(), h);
      w += wj;
      wy += wj * xj[1];
    }
  return wy / w;
}

}  // namespace

// The tank at rest, H = 0.5 m, dx = 0.0125 m, h = 1.3 dx (cases/hydrostatic.yaml).
//  - mid-depth (0.25, 0.25): p within 2% of rho0 g (H - y), |v| < 1e-3 sqrt(g H);
//  - on the floor (0.25, 0): the one-sided estimate sees only the fluid above
//    the wall, so it returns the hydrostatic pressure at the W-weighted mean
//    height y_bar of the particles in its support, p = rho0 g (H - y_bar),
//    y_bar = 0.643 dx here: 1.6% of rho0 g H below the wall pressure. At
//    t = 0 (exact hydrostatic particle pressures) it matches to 1e-5; after
//    0.5 s within 0.5% of rho0 g H, a third of the bias (the settled particle
//    pressures are within ~0.3% of rho0 g H of the hydrostatic line);
//  - above the water (0.25, 0.6): n = 0, p = 0, v = 0.
// Measured after 0.5 s: mid-depth -0.47% (2441.0 Pa), floor 4825.7 Pa against
// 4826.2 expected (-0.01% of rho0 g H; -0.08% after 1 s), |v| 7e-5 m/s;
// n = 24, 12, 0.
TEST(Probes, TankAtRest) {
  sph::mpi::Comm comm;
  const auto cfg = sph::load_case(
      SPLITSPH_SOURCE_DIR "/cases/hydrostatic.yaml",
      {"time.end=0.5", "output.snapshot_every=0",
       "output.probes.points=[{name: mid, position: [0.25, 0.25]}, {name: floor, position: [0.25, 0]},"
       " {name: air, position: [0.25, 0.6]}]"});
  const double H = 0.5, g = 9.81, rho0 = 1000, dx = cfg.dx, h = cfg.h_over_dx * dx;
  const double y_bar = floor_mean_height(0.25, dx, h, 40, 40);
  const double p_floor = rho0 * g * (H - y_bar), pH = rho0 * g * H;
  EXPECT_NEAR(y_bar / dx, 0.643, 0.001);

  sph::app::Runner<2> r(comm, cfg, quiet());
  r.initialise();
  auto pr = r.point_probes();
  ASSERT_EQ(pr.size(), 3u);
  // The scene's pressure is the compressible hydrostatic solution (p = rho0 g
  // depth to first order; 0.12% above it at mid-depth at M = 0.1).
  const sph::TaitEos eos = sph::make_eos(cfg);
  EXPECT_NEAR(pr[0].p, eos.hydrostatic_pressure(rho0 * g * (H - 0.25)), 1e-5 * pH);  // symmetric support
  EXPECT_NEAR(pr[1].p, eos.hydrostatic_pressure(p_floor), 1e-5 * pH);
  while (!r.finished()) r.step();
  pr = r.point_probes();

  const double p_mid = rho0 * g * (H - 0.25);
  EXPECT_LT(std::abs(pr[0].p - p_mid), 0.02 * p_mid) << pr[0].p;
  EXPECT_LT(pr[0].v.norm(), 1e-3 * std::sqrt(g * H));
  EXPECT_GE(pr[0].n, 20u);  // pi (2h)^2 / dx^2 = 21 on average

  EXPECT_LT(std::abs(pr[1].p - p_floor), 0.005 * pH) << pr[1].p;
  EXPECT_GT(pH - pr[1].p, 0.01 * pH) << "the one-sided floor estimate is biased low";
  EXPECT_LT(pr[1].v.norm(), 1e-3 * std::sqrt(g * H));
  EXPECT_GE(pr[1].n, 10u);  // half a support

  EXPECT_EQ(pr[2].n, 0u);
  EXPECT_EQ(pr[2].p, 0.0);
  EXPECT_EQ(pr[2].v[0], 0.0);
  EXPECT_EQ(pr[2].v[1], 0.0);

  // Every rank holds the same values, to the bit.
  for (const auto& v : pr) {
    double mine[3] = {v.p, v.v[0], v.v[1]}, lo[3], hi[3];
    MPI_Allreduce(mine, lo, 3, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(mine, hi, 3, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(lo[k], hi[k]);
  }
  if (comm.root())
    std::printf(
        "tank at rest after 0.5 s: mid %.2f Pa (%.3f%% of rho0 g (H-y)), floor %.2f Pa (expected %.2f,"
        " %.3f%% of rho0 g H off; bias %.2f%%), |v| mid %.2e m/s, n %llu %llu %llu\n",
        pr[0].p, 100 * (pr[0].p / p_mid - 1), pr[1].p, p_floor, 100 * (pr[1].p - p_floor) / pH,
        100 * (pH - p_floor) / pH, pr[0].v.norm(), static_cast<unsigned long long>(pr[0].n),
        static_cast<unsigned long long>(pr[1].n), static_cast<unsigned long long>(pr[2].n));
}

// The water-height probe reads a particle's lattice spacing from its h and
// its dynamic splits (ids::level_of), not from `level`: a statically split
// block (level = split = 1 by default, h/2 on the lattice dx/2) under
// dynamic refinement (alpha = 0.7) reads the depth H at t = 0, as the
// unsplit tank does; with h/(h/dx)/alpha^level it read H + 0.107 dx.
TEST(Probes, WaterHeightOfAStaticallySplitBlock) {
  sph::mpi::Comm comm;
  for (const char* split : {"blocks.0.split=0", "blocks.0.split=1"}) {
    const auto cfg = sph::load_case(SPLITSPH_SOURCE_DIR "/cases/hydrostatic.yaml",
                                    {"output.snapshot_every=0", "refinement.mode=dynamic", split});
    sph::app::Runner<2> r(comm, cfg, quiet());
    r.initialise();
    EXPECT_NEAR(r.water_height(0.25), 0.5, 1e-9 * 0.5) << split;
  }
}
