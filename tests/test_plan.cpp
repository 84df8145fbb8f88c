// `splitsph plan` (app/plan_cmd.hpp) against a real run of the same case on
// the same ranks (Runner::initialise: the first partition, the scene built,
// one evaluation): the plan's block -> rank map is the run's, its particles
// per rank are the run's, and its halo (mpi::count_halo, from the particles
// counted per part of a block) is, rank by rank, the number of copies the
// run's exchange_halo makes of other ranks' particles. The halo count is
// exact but for a particle on the edge of a block's part, where rounding can
// decide otherwise: none of these cases has one (the lattice points sit
// between the parts' edges). Periodic images of a rank's own particles are
// left out of both. Run under mpirun with 1, 3 and 4 ranks (main:
// mpi_main.cpp); each rank computes the plan itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "app/block_geometry.hpp"
#include "app/plan_cmd.hpp"
#include "app/runner.hpp"
#include "mpi/comm.hpp"
#include "mpi/decomposition.hpp"
#include "mpi/dry_run.hpp"
#include "src/config.hpp"

namespace {

/// A run of the case set up on this communicator (no outputs) and the plan
/// of the same case for as many ranks.
template <int Dim>
struct RunAndPlan {
  const sph::mpi::Comm comm;
  const sph::CaseConfig cfg;
  sph::app::Runner<Dim> run;
  sph::mpi::BlockDecomposition<Dim>& dec;
  const sph::app::PlanReport plan;

  RunAndPlan(const std::string& file, const std::vector<std::string>& set)
      : cfg(sph::load_case(file, set)),
        run(comm, cfg, options(file)),
        dec(initialised(run)),
        plan(sph::app::make_plan(cfg, plan_options(file, comm.size()))) {}
  static sph::app::RunOptions options(const std::string& file) {
    sph::app::RunOptions ro;
    ro.case_file = file;
    ro.write_outputs = false;
    ro.quiet = true;
    return ro;
  }
  static sph::mpi::BlockDecomposition<Dim>& initialised(sph::app::Runner<Dim>& r) {
    r.initialise();
    return dynamic_cast<sph::mpi::BlockDecomposition<Dim>&>(r.decomposition());
  }
  static sph::app::PlanOptions plan_options(const std::string& file, int ranks) {
    sph::app::PlanOptions po;
    po.case_file = file;
    po.ranks = ranks;
    return po;
  }
};

template <int Dim>
void plan_matches_run(const std::string& file, const std::vector<std::string>& set = {}) {
  RunAndPlan<Dim> rp(file, set);
  const auto& comm = rp.comm;
  const auto& cfg = rp.cfg;
  auto& run = rp.run;
  auto& dec = rp.dec;
  const auto& plan = rp.plan;

  EXPECT_EQ(plan.first.map, dec.map()) << file << ": the plan's map is not the run's first map";
  EXPECT_EQ(plan.first.cuts, dec.cuts()) << file << ": the plan's cuts are not the run's";
  if (!plan.first.box_cells.empty()) {
    // Hilbert: the rank holds the owners of its box only, the box the plan
    // counts; every block's owner (box or cut keys) is the map's.
    const auto me = static_cast<std::size_t>(comm.rank());
    EXPECT_EQ(plan.first.box_cells[me], dec.owner_box().cells()) << file << ": rank " << me;
    std::int64_t wrong = 0;
    for (std::int64_t k = 0; k < dec.grid().count(); ++k)
      wrong += dec.owner_of(k) != plan.first.map[static_cast<std::size_t>(k)] ? 1 : 0;
    EXPECT_EQ(wrong, 0) << file << ": blocks whose owner is not the map's";
    // Not every rank holds the whole grid. (A rank whose key range spans an
    // empty part of the tank holds a box over it: docs/hpc.md.)
    std::int64_t boxes = 0;
    for (const auto c : plan.first.box_cells) boxes += c;
    if (comm.size() > 1) {
      EXPECT_LT(boxes, comm.size() * dec.grid().count()) << file << ": every box is the whole grid";
    }
  }
  const auto owned = comm.allgather(static_cast<std::uint64_t>(run.particles().n_owned));
  ASSERT_EQ(plan.first.owned.size(), owned.size());
  for (std::size_t r = 0; r < owned.size(); ++r)
    EXPECT_EQ(plan.first.owned[r], static_cast<double>(owned[r])) << file << ": rank " << r;
  double all = 0;
  for (const auto n : owned) all += static_cast<double>(n);
  EXPECT_EQ(plan.particles, all);

  // The run's halo: a copy of the owned particles through exchange_halo;
  // the copies of this rank's own particles (periodic images) left out, as
  // the estimate leaves them out.
  sph::ParticleSet<Dim> ps = run.particles();
  dec.exchange_halo(ps, sph::app::interaction_range<Dim>(cfg), sph::kEval);
  const std::set<std::uint64_t> mine(ps.id.begin(), ps.id.begin() + static_cast<std::ptrdiff_t>(ps.n_owned));
  std::uint64_t copies = 0;
  for (std::size_t k = ps.n_owned; k < ps.n_local(); ++k) copies += mine.count(ps.id[k]) ? 0 : 1;
  const auto halo = comm.allgather(copies);
  ASSERT_EQ(plan.first.halo.size(), halo.size());
  double total = 0;
  for (std::size_t r = 0; r < halo.size(); ++r) {
    EXPECT_EQ(plan.first.halo[r], static_cast<double>(halo[r])) << file << ": halo copies on rank " << r;
    total += static_cast<double>(halo[r]);
  }
  EXPECT_EQ(plan.first.halo_total, total) << file;
  if (comm.size() > 1) {
    EXPECT_GT(total, 0.0) << file << ": no halo to compare";
  }
}

/// The plan's second state (the default splitting wave) against the run's
/// rebalance of the same load: each particle's cost set to its block's
/// second-state particles over its first-state particles (the wave's factor
/// or 1), then BlockDecomposition::rebalance. The same decision, the same
/// new map, the same imbalance after it (to round-off: the run sums the
/// costs per rank in another order).
template <int Dim>
void rebalance_matches_run(const std::string& file, const std::vector<std::string>& set = {}) {
  RunAndPlan<Dim> rp(file, set);
  const auto& comm = rp.comm;
  const auto& cfg = rp.cfg;
  auto& run = rp.run;
  auto& dec = rp.dec;
  const auto& plan = rp.plan;

  sph::ParticleSet<Dim> ps = run.particles();
  std::fill(ps.cost.begin(), ps.cost.end(), 1.0f);
  const std::vector<double> first = dec.block_cost(ps);  // particles per block, all ranks
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const auto k = static_cast<std::size_t>(dec.block_of(ps.x[i]));
    ps.cost[i] = static_cast<float>(plan.second.block_particles[k] / first[k]);
  }
  const auto st = dec.rebalance(ps, cfg.decomposition.rebalance_trigger, false);
  EXPECT_EQ(st.attempted, plan.second.triggered) << file;
  EXPECT_EQ(st.changed, plan.second.adopted) << file;
  EXPECT_EQ(dec.map(), plan.second.map) << file << ": the rebalance's map is not the plan's";
  EXPECT_NEAR(st.imbalance_before, plan.second.imbalance_before, 1e-12) << file;
  EXPECT_NEAR(st.imbalance_after, plan.second.imbalance_after, 1e-12) << file;
  if (comm.size() > 1) {
    EXPECT_TRUE(plan.second.adopted) << file << ": the wave should move the balance past the trigger";
  }
}

TEST(Plan, DamBreakMatchesTheRun) { plan_matches_run<2>(SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml"); }
TEST(Plan, DropSplashMatchesTheRun) { plan_matches_run<2>(SPLITSPH_SOURCE_DIR "/cases/drop_splash.yaml"); }
TEST(Plan, PeriodicLayerMatchesTheRun) {
  plan_matches_run<2>(SPLITSPH_SOURCE_DIR "/tests/cases/plan_periodic.yaml");
}
TEST(Plan, DamBreak3DMatchesTheRun) { plan_matches_run<3>(SPLITSPH_SOURCE_DIR "/cases/dambreak_3d.yaml"); }
TEST(Plan, WaveRebalanceMatchesTheRun) {
  rebalance_matches_run<2>(SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml");
}
TEST(Plan, WaveRebalanceMatchesTheRun3D) {
  rebalance_matches_run<3>(SPLITSPH_SOURCE_DIR "/cases/dambreak_3d.yaml");
}
TEST(Plan, WaveRebalanceMatchesTheRunPeriodic) {
  rebalance_matches_run<2>(SPLITSPH_SOURCE_DIR "/tests/cases/plan_periodic.yaml");
}

// The same with the Hilbert partitioner (mpi/sfc.hpp).
const std::vector<std::string> kHilbert{"decomposition.partitioner=hilbert"};
TEST(PlanHilbert, DamBreakMatchesTheRun) {
  plan_matches_run<2>(SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml", kHilbert);
}
TEST(PlanHilbert, PeriodicLayerMatchesTheRun) {
  plan_matches_run<2>(SPLITSPH_SOURCE_DIR "/tests/cases/plan_periodic.yaml", kHilbert);
}
TEST(PlanHilbert, DamBreak3DMatchesTheRun) {
  plan_matches_run<3>(SPLITSPH_SOURCE_DIR "/cases/dambreak_3d.yaml", kHilbert);
}
TEST(PlanHilbert, WaveRebalanceMatchesTheRun) {
  rebalance_matches_run<2>(SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml", kHilbert);
}
TEST(PlanHilbert, WaveRebalanceMatchesTheRun3D) {
  rebalance_matches_run<3>(SPLITSPH_SOURCE_DIR "/cases/dambreak_3d.yaml", kHilbert);
}

}  // namespace
