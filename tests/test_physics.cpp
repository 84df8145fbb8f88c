// Whole-solver physics checks, on any number of ranks (registered np1, np2):
// momentum conservation to round-off in a periodic box, a hydrostatic tank,
// the paper's 3600-particle dam break against Martin & Moyce, and walls that
// no fluid particle crosses.
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/runner.hpp"

namespace {

sph::app::RunOptions quiet() {
  sph::app::RunOptions o;
  o.quiet = true;
  o.write_outputs = false;
  return o;
}

double allreduce(double x, MPI_Op op) {
  double r = 0;
  MPI_Allreduce(&x, &r, 1, MPI_DOUBLE, op, MPI_COMM_WORLD);
  return r;
}

/// Fluid particles strictly inside every wall of the tank (periodic and open
/// sides excluded), over all ranks.
/// Particles found behind a wall plane after a drift, before the guard
/// (Integrator::enforce_walls) reflected them: the guard counts each one
/// before it acts, so this is what the physics let through. (Checking the
/// positions after a step could never fail: the guard has reflected every
/// crossing by then.)
template <int Dim>
double crossings_before_guard(const sph::app::Runner<Dim>& r) {
  return allreduce(static_cast<double>(r.wall_crossings()), MPI_SUM);
}

/// Runs a periodic case for `steps` steps and asserts that every component
/// of the total momentum stays within 1e-12 of sum m|v| of its start, and
/// that the kinetic content changes (the shear layers interact: not a
/// uniform drift). Sets the wall crossings counted before the guard.
template <int Dim>
void periodic_momentum_run(const char* text, int steps, double& crossings) {
  sph::mpi::Comm comm;
  const auto cfg = sph::parse_case(text, "periodic.yaml", {});
  sph::app::Runner<Dim> r(comm, cfg, quiet());
  r.initialise();
  // Momentum (Dim components) and sum m|v|, over all ranks.
  auto momentum = [&](double& mv_abs) {
    double p[Dim + 1] = {};
    const auto& ps = r.particles();
    for (std::size_t i = 0; i < ps.n_owned; ++i) {
      for (int d = 0; d < Dim; ++d) p[d] += ps.m[i] * ps.v[i][d];
      p[Dim] += ps.m[i] * ps.v[i].norm();
    }
    MPI_Allreduce(MPI_IN_PLACE, p, Dim + 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    mv_abs = p[Dim];
    std::array<double, Dim> out;
    for (int d = 0; d < Dim; ++d) out[static_cast<std::size_t>(d)] = p[d];
    return out;
  };
  double scale = 0;
  const auto p0 = momentum(scale);
  double ke_change = 0;
  for (int s = 0; s < steps; ++s) {
    r.step();
    double sc = 0;
    const auto p = momentum(sc);
    for (std::size_t d = 0; d < Dim; ++d)
      ASSERT_LT(std::abs(p[d] - p0[d]), 1e-12 * scale) << "step " << s << " axis " << d;
    ke_change = std::max(ke_change, std::abs(sc - scale));
  }
  EXPECT_GT(ke_change, 1e-3 * scale);
  crossings = crossings_before_guard(r);
}

}  // namespace

// Pair forces are antisymmetric term by term (same operands, commutative
// IEEE additions), so the only change of total momentum is the rounding of
// the per-particle sums: |dP| <= ~N * 1e-16 * sum m|v| over hundreds of steps.
TEST(Physics, PeriodicBoxConservesMomentumToRoundOff) {
  const char* text = R"(name: periodic
tank: {lower: [0, 0], upper: [1, 1], boundaries: {x_min: periodic, x_max: periodic, y_min: periodic, y_max: periodic}}
gravity: [0, 0]
fluid: {sound_speed: 20, initial_pressure: zero}
resolution: {dx: 0.05}
viscosity: {alpha: 0.5, beta: 0.5}
time: {end: 10, max_steps: 300}
blocks:
  - {shape: rectangle, lower: [0, 0], upper: [1, 0.5], velocity: [1.0, 0.2]}
  - {shape: rectangle, lower: [0, 0.5], upper: [1, 1], velocity: [-0.6, -0.5]}
)";
  double crossings = 0;
  periodic_momentum_run<2>(text, 300, crossings);
}

// The same in 3D, periodic on all three axes (the images come from the
// halo, on any number of ranks): two shear layers, 1000 particles, 150 steps.
TEST(Physics, PeriodicBox3DConservesMomentumToRoundOff) {
  const char* text = R"(name: periodic3d
dimension: 3
tank: {lower: [0, 0, 0], upper: [1, 1, 1], boundaries: {x_min: periodic, x_max: periodic, y_min: periodic, y_max: periodic, z_min: periodic, z_max: periodic}}
gravity: [0, 0, 0]
fluid: {sound_speed: 20, initial_pressure: zero}
resolution: {dx: 0.1}
viscosity: {alpha: 0.5, beta: 0.5}
time: {end: 10, max_steps: 150}
blocks:
  - {shape: box, lower: [0, 0, 0], upper: [1, 1, 0.5], velocity: [1.0, 0.2, -0.3]}
  - {shape: box, lower: [0, 0, 0.5], upper: [1, 1, 1], velocity: [-0.6, -0.5, 0.4]}
)";
  double crossings = 0;
  periodic_momentum_run<3>(text, 150, crossings);
  EXPECT_EQ(crossings, 0.0);
}

// After settling (alpha = 0.5, see cases/hydrostatic.yaml) the pressure of
// every particle below the three surface layers is within 2% of rho0 g (H-y)
// and every speed below 1% of sqrt(g H). Measured: 1.2% and 1e-5.
TEST(Physics, HydrostaticTank) {
  sph::mpi::Comm comm;
  const auto cfg = sph::load_case(SPLITSPH_SOURCE_DIR "/cases/hydrostatic.yaml",
                                  {"time.end=1.5", "output.snapshot_every=0"});
  sph::app::Runner<2> r(comm, cfg, quiet());
  r.initialise();
  while (!r.finished()) r.step();
  const double H = 0.5, g = 9.81, rho0 = 1000, dx = cfg.dx;
  const auto& ps = r.particles();
  double err = 0, vmax = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    vmax = std::max(vmax, ps.v[i].norm());
    const double depth = H - ps.x[i][1];
    if (depth < 3 * dx) continue;
    err = std::max(err, std::abs(ps.p[i] - rho0 * g * depth) / (rho0 * g * depth));
  }
  err = allreduce(err, MPI_MAX);
  vmax = allreduce(vmax, MPI_MAX);
  EXPECT_LT(err, 0.02);
  EXPECT_LT(vmax, 0.01 * std::sqrt(g * H));
  EXPECT_EQ(crossings_before_guard(r), 0.0);
}

// The paper's finer, fully refined dam break (3600 particles). Martin &
// Moyce's front lags an idealised inviscid SPH front (gate release, bed
// friction; docs/validation/dambreak.md, data/README.md): the band is "ahead of the experiment
// by 0 to 15%". Measured ahead by 9.7, 7.9, 6.9, 6.2% at t* = 1, 1.5, 2, 2.5.
TEST(Physics, DamBreak3600FrontAgainstMartinMoyce) {
  sph::mpi::Comm comm;
  const double tstar_end = 2.55;
  const double t_end = tstar_end / std::sqrt(9.81 / 25.0);
  const auto cfg = sph::load_case(
      SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml",
      {"resolution.dx=0.416667", "time.end=" + std::to_string(t_end), "output.snapshot_every=0"});
  sph::app::Runner<2> r(comm, cfg, quiet());
  r.initialise();
  std::vector<double> ts{0}, zs{r.surge_front() / 25.0};
  while (!r.finished()) {
    r.step();
    ts.push_back(r.time() * std::sqrt(9.81 / 25.0));
    zs.push_back(r.surge_front() / 25.0);
  }
  // docs/method.md, "Wall repulsion": the wall repulsion holds every particle in
  // front of the walls; the guard is never needed (before it: 22 crossings).
  const double crossings = crossings_before_guard(r);
  std::printf("wall crossings before the guard: %.0f in %.3g particle-steps\n", crossings,
              r.particle_steps());
  EXPECT_EQ(crossings, 0.0);
  // Martin & Moyce, n^2 = 1 series, linear interpolation of all transcriptions.
  std::ifstream f(SPLITSPH_SOURCE_DIR "/data/martin_moyce_1952_surge.csv");
  ASSERT_TRUE(f.good());
  std::vector<std::pair<double, double>> exp;
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("MM_n2_1", 0) != 0) continue;
    std::stringstream ss(line);
    std::vector<std::string> c;
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    exp.emplace_back(std::stod(c[5]), std::stod(c[6]));
  }
  std::sort(exp.begin(), exp.end());
  auto interp = [](const auto& xs, const auto& ys, double t) {
    for (std::size_t k = 1; k < xs.size(); ++k)
      if (xs[k] >= t) return ys[k - 1] + (ys[k] - ys[k - 1]) * (t - xs[k - 1]) / (xs[k] - xs[k - 1]);
    return ys.back();
  };
  std::vector<double> et, ez;
  for (auto& [t, z] : exp) {
    et.push_back(t);
    ez.push_back(z);
  }
  for (double t : {1.0, 1.5, 2.0, 2.5}) {
    const double zsim = interp(ts, zs, t), zexp = interp(et, ez, t);
    const double rel = (zsim - zexp) / zexp;
    EXPECT_GE(rel, 0.0) << "t* = " << t << ": Z/Z0 " << zsim << " vs " << zexp;
    EXPECT_LE(rel, 0.15) << "t* = " << t << ": Z/Z0 " << zsim << " vs " << zexp;
  }
}

// The dam break that hits the opposite wall (cases/dambreak_impact.yaml, H =
// 0.6 m, H/40) to t sqrt(g/H) = 8, against Lobovsky et al. (2014) and Buchner
// (2002) (data/; docs/validation/dambreak_impact.md). Measured: the front reaches the wall
// (P1 > 0.1 rho g H) at t* = 2.42 (experiment 2.44); the water heights at
// x = 2.883 H and 4.542 H differ from Lobovsky's by at most 0.02 H at t* = 1.6,
// 3, 4.5; no wall crossing. Bounds: arrival within 0.15 t* (the experiment's
// gate release and a run-to-run scatter of a few hundredths), heights within
// 0.05 H (the particle spacing is 0.025 H), crossings exactly 0.
TEST(Physics, DamBreakImpactAgainstExperiment) {
  sph::mpi::Comm comm;
  auto cfg = sph::load_case(SPLITSPH_SOURCE_DIR "/cases/dambreak_impact.yaml", {"output.snapshot_every=0"});
  sph::app::Runner<2> r(comm, cfg, quiet());
  r.initialise();
  const double H = cfg.length_scale, rho_gH = 1000 * 9.81 * H, s = std::sqrt(9.81 / H);
  double arrival = -1;
  std::vector<std::pair<double, double>> h2, h4;
  while (!r.finished()) {
    r.step();
    const double ts = r.time() * s;
    if (arrival < 0 && r.point_probes()[0].p > 0.1 * rho_gH) arrival = ts;
    h2.emplace_back(ts, r.water_height(2.883 * H) / H);
    h4.emplace_back(ts, r.water_height(4.542 * H) / H);
  }
  auto at = [](const std::vector<std::pair<double, double>>& v, double t) {
    for (const auto& [ts, h] : v)
      if (ts >= t) return h;
    return v.back().second;
  };
  std::printf("impact: arrival t* %.3f; H2 %.3f %.3f %.3f; H4 %.3f %.3f %.3f\n", arrival, at(h2, 1.6),
              at(h2, 3), at(h2, 4.5), at(h4, 1.6), at(h4, 3), at(h4, 4.5));
  EXPECT_NEAR(arrival, 2.44, 0.15);
  // Lobovsky's H2 and H4 (data/lobovsky2014_water_level_H*.csv) at t* = 1.6, 3, 4.5.
  const double e2[] = {0.20, 0.27, 0.30}, e4[] = {0.0, 0.13, 0.18}, tt[] = {1.6, 3.0, 4.5};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(at(h2, tt[k]), e2[k], 0.05) << "H2 at t* = " << tt[k];
    EXPECT_NEAR(at(h4, tt[k]), e4[k], 0.05) << "H4 at t* = " << tt[k];
  }
  EXPECT_EQ(crossings_before_guard(r), 0.0);
}

// Laminar (Morris) viscosity: a periodic shear wave u = U sin(k y) decays as
// exp(-nu k^2 t) (Stokes; u.grad u = 0 for this flow). Artificial viscosity
// off, so nu is the only physical dissipation. The initial profile is exact
// at the particle rows (one block per row). U is small (rows slide by 0.4 dx
// in 1 s): at U = 0.1 the sliding square lattice itself dissipates, 5.7% of
// the amplitude in 1 s with nu = 0, which is not what this test is about.
// Measured after 1 s: amplitude / exact = 0.9973 (nu = 0.01), 0.9992
// (nu = 0.02); with nu = 0 the amplitude stays within 0.5%. Tolerance 2%.
TEST(Physics, LaminarShearWaveDecaysAtViscousRate) {
  const double L = 1.0, dx = 0.025, U = 0.01, nu = 0.01, k = 2 * std::acos(-1.0) / L, t_end = 1.0;
  std::ostringstream text;
  text << "name: shear_wave\n"
       << "tank: {lower: [0, 0], upper: [1, 1], boundaries: {x_min: periodic, x_max: periodic, y_min: "
          "periodic, "
          "y_max: periodic}}\n"
       << "gravity: [0, 0]\nfluid: {sound_speed: 10, initial_pressure: zero}\n"
       << "resolution: {dx: " << dx << "}\nviscosity: {alpha: 0, beta: 0, laminar: " << nu << "}\n"
       << "time: {end: " << t_end << "}\nblocks:\n";
  text.precision(17);
  const int rows = static_cast<int>(std::lround(L / dx));
  for (int j = 0; j < rows; ++j) {
    const double y0 = j * dx, yc = (j + 0.5) * dx;
    text << "  - {shape: rectangle, lower: [0, " << y0 << "], upper: [1, " << y0 + dx << "], velocity: ["
         << U * std::sin(k * yc) << ", 0]}\n";
  }
  sph::mpi::Comm comm;
  const auto cfg = sph::parse_case(text.str(), "shear_wave.yaml", {});
  sph::app::Runner<2> r(comm, cfg, quiet());
  r.initialise();
  auto amplitude = [&] {
    double s[2] = {0, 0};
    const auto& ps = r.particles();
    for (std::size_t i = 0; i < ps.n_owned; ++i) {
      s[0] += ps.v[i][0] * std::sin(k * ps.x[i][1]);
      s[1] += 1;
    }
    MPI_Allreduce(MPI_IN_PLACE, s, 2, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    return 2 * s[0] / s[1];
  };
  const double a0 = amplitude();
  EXPECT_NEAR(a0, U, 1e-3 * U);
  while (!r.finished()) r.step();
  const double ratio = amplitude() / a0, exact = std::exp(-nu * k * k * r.time());
  EXPECT_NEAR(ratio / exact, 1.0, 0.02) << "amplitude ratio " << ratio << ", exact " << exact;
}

// Walls hold by physics (pressure, the mirror ghosts and the repulsion) in
// the shipped free-surface cases at their default resolution, to their end
// time: no particle is ever found behind a wall before the guard. (The dam
// break at 3600 particles, the impact case and the tank at rest are asserted
// in their own tests.) Before the wall repulsion: 21 crossings (dam break).
TEST(Physics, WallsHoldInTheShippedCases) {
  sph::mpi::Comm comm;
  for (const char* name : {"dambreak", "drop_splash"}) {
    const auto cfg = sph::load_case(std::string(SPLITSPH_SOURCE_DIR "/cases/") + name + ".yaml",
                                    {"output.snapshot_every=0"});
    sph::app::Runner<2> r(comm, cfg, quiet());
    r.initialise();
    while (!r.finished()) r.step();
    EXPECT_EQ(crossings_before_guard(r), 0.0) << name;
  }
}
