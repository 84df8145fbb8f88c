// mpi/: BlockDecomposition (halo exchange, migration, rebalance) and the
// METIS block partitioner, on any number of ranks (registered np1..np4).
//
// AMReX style: every field of a particle is a function of its global id, so
// after a halo exchange, a migration or a rebalance one comparison with the
// id-derived value catches a lost, duplicated, mixed-up or stale entry.
// Comparisons of fields and positions are exact (tolerance 0): the plan copies
// bytes (memcpy), and a periodic image adds the same double L here as in the
// plan's pack(). Particle counts, moved counts and neighbour sets are integers
// and compared exactly against a brute-force global computation (every rank
// gathers every particle). The only inexact quantity is the load imbalance
// after a rebalance, bounded by the trigger (see ForcedRebalance...).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <numeric>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "mpi/comm.hpp"
#include "mpi/decomposition.hpp"
#include "mpi/partition.hpp"
#include "src/particles.hpp"

namespace {

using sph::FieldInfo;
using sph::ParticleSet;
using V = sph::Vec<2>;
using Decomp = sph::mpi::BlockDecomposition<2>;
using PosFn = std::function<V(std::uint64_t)>;

// The tank: 4 m x 2 m, periodic along x, walls along y (open top: a few
// particles fly above it, into the clamped top row of blocks).
constexpr double kLx = 4.0, kLy = 2.0;
constexpr double kDx = 0.05;              // lattice spacing [m]
constexpr double kRange = 2 * 1.3 * kDx;  // interaction range 2h, h = 1.3 dx [m]
constexpr std::uint64_t kNx = 80, kNy = 40, kN = kNx * kNy;
constexpr double kTrigger = 1.05;  // decomposition.rebalance_trigger default (SWIFT's 5%)

V vec(double a, double b) {
  V v;
  v[0] = a;
  v[1] = b;
  return v;
}

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
/// Uniform in [0, 1), a function of `seed` only.
double unit(std::uint64_t seed) { return static_cast<double>(splitmix64(seed) >> 11) * 0x1p-53; }

/// Global id of lattice point k: every seventh is a daughter (high id bits).
std::uint64_t make_id(std::uint64_t k) {
  return k % 7 == 3 ? sph::ids::daughter(k, static_cast<unsigned>(k % 4)) : k;
}
std::uint64_t origin(std::uint64_t id) { return id & sph::ids::kOriginMask<>; }

std::vector<std::uint64_t> all_ids() {
  std::vector<std::uint64_t> ids(kN);
  for (std::uint64_t k = 0; k < kN; ++k) ids[k] = make_id(k);
  std::sort(ids.begin(), ids.end());
  return ids;
}

/// Jittered lattice (+-0.3 dx); every 37th particle 0.25 m higher (splashes,
/// some above the tank top).
V lattice(std::uint64_t id) {
  const std::uint64_t k = origin(id);
  V x = vec((static_cast<double>(k % kNx) + 0.5) * kDx + 0.6 * kDx * (unit(2 * k) - 0.5),
            (static_cast<double>(k / kNx) + 0.5) * kDx + 0.6 * kDx * (unit(2 * k + 1) - 0.5));
  if (k % 37 == 5) x[1] += 0.25;
  return x;
}

/// Periodic wrap along x; reflection at the floor y = 0 (the top is open).
V wrap(V x) {
  x[0] = std::fmod(std::fmod(x[0], kLx) + kLx, kLx);
  if (x[1] < 0) x[1] = -x[1];
  return x;
}

/// Displacement of `id` in a move numbered `seed`: uniform in [-ax, ax] x [-ay, ay].
V displacement(std::uint64_t id, std::uint64_t seed, double ax, double ay) {
  return vec(ax * (2 * unit(id * 16 + seed) - 1), ay * (2 * unit(id * 16 + seed + 8) - 1));
}

Decomp::Geometry geometry(int block_cells) {
  Decomp::Geometry g;
  g.lower = vec(0, 0);
  g.upper = vec(kLx, kLy);
  g.periodic = {true, false};
  g.min_cell = kRange;
  g.block_cells = block_cells;
  return g;
}

Decomp::Enumerator enumerate(const PosFn& pos) {
  return [pos](const std::function<void(const V&, double)>& visit) {
    for (std::uint64_t k = 0; k < kN; ++k) visit(pos(make_id(k)), 1.0);
  };
}

// --- id-derived field values ------------------------------------------------

double dvalue(std::uint64_t id, int field, int comp, int salt) {
  const std::uint64_t s = static_cast<std::uint64_t>(field * 8 + comp + 1024 * salt);
  return static_cast<double>(splitmix64(id * 4096 + s) >> 11) * 0x1p-40 - 4096.0;
}

/// The value field number `field` (its place in the field list) holds for
/// `id`; `salt` changes every value (halo refresh).
template <class T>
T expected(std::uint64_t id, int field, int salt) {
  if constexpr (std::is_same_v<T, double>) {
    return dvalue(id, field, 0, salt);
  } else if constexpr (std::is_same_v<T, float>) {
    return static_cast<float>(dvalue(id, field, 0, salt));
  } else if constexpr (std::is_same_v<T, std::uint8_t>) {
    return static_cast<std::uint8_t>(splitmix64(id * 64 + static_cast<std::uint64_t>(field + 16 * salt)) &
                                     0xFF);
  } else if constexpr (std::is_same_v<T, std::uint64_t>) {
    return id;
  } else {
    T v;
    for (int c = 0; c < v.size(); ++c) v[c] = dvalue(id, field, c + 1, salt);
    return v;
  }
}

/// The id-derived value of a field. The load-balancing cost is a small
/// positive integer (1 .. 5), so that rebalancing weighs particles as the
/// solver's measured cost does, and it still travels with its particle.
template <class T>
T field_value(const FieldInfo& info, std::uint64_t id, int field, int salt) {
  if constexpr (std::is_same_v<T, float>)
    if (info.name == "cost") return 1.0f + static_cast<float>(id % 5);
  return expected<T>(id, field, salt);
}

/// Sets every field of entry i from `id`, the position to x.
void set_fields(ParticleSet<2>& ps, std::size_t i, std::uint64_t id, const V& x, int salt) {
  int field = 0;
  ps.for_each_field([&]<class T>(const FieldInfo& info, std::vector<T>& f) {
    if (info.name == "position")
      ps.x[i] = x;
    else
      f[i] = field_value<T>(info, id, field, salt);  // the id field: expected<uint64_t> is the id
    ++field;
  });
}

/// Fields of entry k with (uses & mask) that differ from their id-derived
/// value; the position is compared with x_want.
int bad_fields(const ParticleSet<2>& ps, std::size_t k, unsigned mask, int salt, const V& x_want) {
  int field = 0, bad = 0;
  ps.for_each_field([&]<class T>(const FieldInfo& info, const std::vector<T>& f) {
    if (info.uses & mask) {
      if (info.name == "position")
        bad += ps.x[k] == x_want ? 0 : 1;
      else if (info.name != "id")
        bad += f[k] == field_value<T>(info, ps.id[k], field, salt) ? 0 : 1;
    }
    ++field;
  });
  return bad;
}

/// This rank's owned particles of the scene `pos` (all fields from the id).
ParticleSet<2> make_owned(const Decomp& d, const PosFn& pos) {
  ParticleSet<2> ps;
  for (std::uint64_t k = 0; k < kN; ++k) {
    const std::uint64_t id = make_id(k);
    const V x = pos(id);
    if (!d.owns(x)) continue;
    const std::size_t i = ps.size();
    ps.resize(i + 1);
    set_fields(ps, i, id, x, 0);
  }
  ps.n_owned = ps.size();
  return ps;
}

struct Entry {
  std::uint64_t id;
  V x;
};

/// Every rank's owned (id, position), on every rank.
std::vector<Entry> gather_owned(const sph::mpi::Comm& comm, const ParticleSet<2>& ps) {
  std::vector<std::uint64_t> mine;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    mine.push_back(ps.id[i]);
    mine.push_back(std::bit_cast<std::uint64_t>(ps.x[i][0]));
    mine.push_back(std::bit_cast<std::uint64_t>(ps.x[i][1]));
  }
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(comm.size())), displs(counts.size(), 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm.raw());
  for (std::size_t p = 1; p < counts.size(); ++p) displs[p] = displs[p - 1] + counts[p - 1];
  std::vector<std::uint64_t> all(static_cast<std::size_t>(displs.back() + counts.back()));
  MPI_Allgatherv(mine.data(), n, MPI_UINT64_T, all.data(), counts.data(), displs.data(), MPI_UINT64_T,
                 comm.raw());
  std::vector<Entry> out;
  for (std::size_t j = 0; j < all.size(); j += 3)
    out.push_back({all[j], vec(std::bit_cast<double>(all[j + 1]), std::bit_cast<double>(all[j + 2]))});
  return out;
}

/// After a move: N particles globally, no id twice, every id of the scene,
/// every migrated field id-derived (position pos(id)), every particle on the
/// rank that owns its position, no halo left.
void expect_set_intact(const sph::mpi::Comm& comm, const Decomp& d, const ParticleSet<2>& ps,
                       const PosFn& pos, const std::string& where) {
  EXPECT_EQ(comm.sum(static_cast<std::uint64_t>(ps.n_owned)), kN) << where;
  EXPECT_EQ(comm.sum(static_cast<std::uint64_t>(ps.size() - ps.n_owned)), 0u) << where << ": copies left";
  const auto all = gather_owned(comm, ps);
  std::vector<std::uint64_t> ids;
  for (const auto& e : all) ids.push_back(e.id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()) == ids.end(), true) << where << ": duplicate id";
  EXPECT_EQ(ids == all_ids(), true) << where << ": id set changed";
  std::uint64_t bad = 0, foreign = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    bad += static_cast<std::uint64_t>(bad_fields(ps, i, sph::kMigrate, 0, pos(ps.id[i])));
    foreign += d.owns(ps.x[i]) ? 0 : 1;
  }
  EXPECT_EQ(comm.sum(bad), 0u) << where << ": fields changed";
  EXPECT_EQ(comm.sum(foreign), 0u) << where << ": particles on a rank that does not own them";
}

/// Particles whose owner differs between (map_a, pos_a) and (map_b, pos_b):
/// what a migration must send, from the global scene (no communication).
std::uint64_t owner_changes(const Decomp& d, const std::vector<int>& map_a, const PosFn& pos_a,
                            const std::vector<int>& map_b, const PosFn& pos_b) {
  std::uint64_t n = 0;
  for (std::uint64_t k = 0; k < kN; ++k) {
    const std::uint64_t id = make_id(k);
    n += map_a[static_cast<std::size_t>(d.block_of(pos_a(id)))] !=
         map_b[static_cast<std::size_t>(d.block_of(pos_b(id)))];
  }
  return n;
}

void report(const sph::mpi::Comm& comm, const std::string& line) {
  if (comm.root()) std::printf("[ measured ] np=%d %s\n", comm.size(), line.c_str());
}

using Key = std::tuple<std::uint64_t, double, double>;
Key key(std::uint64_t id, const V& x) { return {id, x[0], x[1]}; }

/// Halo of range kRange under the decomposition's current map, against brute
/// force: for every owned particle the (id, position) of every entry within
/// range (owned + halo) equals the set from all particles of all ranks and
/// their periodic images. Then halo fields, duplicates and a refresh.
void check_halo(const sph::mpi::Comm& comm, Decomp& d, ParticleSet<2>& ps, const std::string& what) {
  d.exchange_halo(ps, kRange, sph::kEval);
  const auto all = gather_owned(comm, ps);
  const double r2 = kRange * kRange;
  std::uint64_t missing = 0, extra = 0, pairs = 0;
  std::vector<Key> local, brute, diff;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    local.clear();
    brute.clear();
    for (std::size_t k = 0; k < ps.n_local(); ++k)
      if ((ps.x[k] - ps.x[i]).squaredNorm() < r2) local.push_back(key(ps.id[k], ps.x[k]));
    for (const auto& e : all)
      for (int s = -1; s <= 1; ++s) {
        V y = e.x;
        y[0] += s * kLx;
        if ((y - ps.x[i]).squaredNorm() < r2) brute.push_back(key(e.id, y));
      }
    std::sort(local.begin(), local.end());
    std::sort(brute.begin(), brute.end());
    pairs += brute.size();
    diff.clear();
    std::set_difference(brute.begin(), brute.end(), local.begin(), local.end(), std::back_inserter(diff));
    missing += diff.size();
    diff.clear();
    std::set_difference(local.begin(), local.end(), brute.begin(), brute.end(), std::back_inserter(diff));
    extra += diff.size();
  }
  // Halo entries: every exchanged field id-derived, the position the owner's
  // shifted by -L, 0 or +L along x; no (id, position) twice on a rank.
  std::vector<Entry> by_id = all;
  std::sort(by_id.begin(), by_id.end(), [](const Entry& a, const Entry& b) { return a.id < b.id; });
  auto at_owner = [&](std::uint64_t id) -> const V* {
    const auto it = std::lower_bound(by_id.begin(), by_id.end(), id,
                                     [](const Entry& e, std::uint64_t v) { return e.id < v; });
    return it != by_id.end() && it->id == id ? &it->x : nullptr;
  };
  auto halo_bad = [&](int salt) {
    std::uint64_t bad = 0;
    for (std::size_t k = ps.n_owned; k < ps.n_local(); ++k) {
      const V* x0 = at_owner(ps.id[k]);
      if (!x0) {
        ++bad;
        continue;
      }
      const double s = std::round((ps.x[k][0] - (*x0)[0]) / kLx);
      V want = *x0;
      want[0] += s * kLx;
      bad += std::abs(s) <= 1 && bad_fields(ps, k, sph::kEval, salt, want) == 0 &&
                     ps.kind[k] == static_cast<std::uint8_t>(sph::Kind::Fluid)
                 ? 0
                 : 1;
    }
    return comm.sum(bad);
  };
  std::vector<Key> entries;
  for (std::size_t k = 0; k < ps.n_local(); ++k) entries.push_back(key(ps.id[k], ps.x[k]));
  std::sort(entries.begin(), entries.end());
  const std::uint64_t dups =
      comm.sum(static_cast<std::uint64_t>(entries.end() - std::unique(entries.begin(), entries.end())));

  const std::uint64_t halo = comm.sum(static_cast<std::uint64_t>(ps.n_halo));
  missing = comm.sum(missing);
  extra = comm.sum(extra);
  pairs = comm.sum(pairs);
  const std::uint64_t bad0 = halo_bad(0);
  EXPECT_EQ(missing, 0u) << what << ": neighbours missing from the halo";
  EXPECT_EQ(extra, 0u) << what << ": entries within range that are no neighbours";
  EXPECT_EQ(bad0, 0u) << what << ": halo entries with wrong fields";
  EXPECT_EQ(dups, 0u) << what << ": duplicate halo entries";
  EXPECT_GT(halo, 0u) << what << ": periodic images at least";
  EXPECT_EQ(ps.size(), ps.n_local());

  // Refresh: new values on the owned particles reach the same halo entries.
  const std::size_t n_halo = ps.n_halo;
  for (std::size_t i = 0; i < ps.n_owned; ++i) set_fields(ps, i, ps.id[i], ps.x[i], 1);
  d.refresh_halo(ps, sph::kEval);
  EXPECT_EQ(ps.n_halo, n_halo);
  const std::uint64_t bad1 = halo_bad(1);
  EXPECT_EQ(bad1, 0u) << what << ": refreshed halo entries with stale fields";
  for (std::size_t i = 0; i < ps.n_owned; ++i) set_fields(ps, i, ps.id[i], ps.x[i], 0);
  report(comm, "halo " + what + ": neighbour pairs " + std::to_string(pairs) + ", halo entries " +
                   std::to_string(halo) + ", missing " + std::to_string(missing) + ", extra " +
                   std::to_string(extra) + ", bad fields " + std::to_string(bad0) + "/" +
                   std::to_string(bad1) + ", duplicates " + std::to_string(dups));
}

TEST(Decomposition, HaloHoldsEveryNeighbourOfTheGlobalSet) {
  sph::mpi::Comm comm;
  Decomp d(comm, geometry(2));
  const PosFn pos = lattice;
  d.initial_partition(enumerate(pos));
  auto ps = make_owned(d, pos);
  expect_set_intact(comm, d, ps, pos, "initial");
  check_halo(comm, d, ps, "METIS map");

  // A scattered map: every block to a pseudo-random rank, so that a rank's
  // region is many islands with corners, diagonal neighbours and many peers.
  std::vector<int> scattered(d.map().size());
  for (std::size_t k = 0; k < scattered.size(); ++k)
    scattered[k] = static_cast<int>(splitmix64(k + 99) % static_cast<std::uint64_t>(comm.size()));
  d.set_map(ps, scattered);
  expect_set_intact(comm, d, ps, pos, "scattered map");
  check_halo(comm, d, ps, "scattered map");
}

TEST(Decomposition, MigrationKeepsEveryParticleAndField) {
  sph::mpi::Comm comm;
  Decomp d(comm, geometry(2));
  const double block = d.cell_size()[0] * 2;
  const PosFn pos0 = lattice;
  d.initial_partition(enumerate(pos0));
  auto ps = make_owned(d, pos0);

  // 1. Small steps (up to 0.4 block, wrapped across x = 0 / x = L): only
  //    neighbouring ranks exchange.
  const PosFn pos1 = [block](std::uint64_t id) {
    return wrap(lattice(id) + displacement(id, 1, 0.4 * block, 0.4 * block));
  };
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.x[i] = pos1(ps.id[i]);
  const auto want1 = owner_changes(d, d.map(), pos0, d.map(), pos1);
  auto st = d.migrate(ps);
  EXPECT_EQ(comm.sum(st.sent), want1);
  EXPECT_EQ(comm.sum(st.received), want1);
  if (comm.size() > 1) {
    EXPECT_GT(want1, 0u);
  }
  expect_set_intact(comm, d, ps, pos1, "small steps");
  report(comm, "migration small steps: moved " + std::to_string(comm.sum(st.sent)) + " (brute force " +
                   std::to_string(want1) + ")");

  // 2. A slab map (on 4 ranks, slabs 0 and 2 are no peers), then large steps
  //    (up to 1.5 L along x: several periodic crossings, jumps past the
  //    neighbouring ranks) that need the all-ranks exchange.
  const auto old_map = d.map();
  const auto slab = sph::mpi::slab_partition(d.grid(), std::vector<double>(old_map.size(), 1.0), comm.size());
  st = d.set_map(ps, slab);
  EXPECT_EQ(comm.sum(st.sent), owner_changes(d, old_map, pos1, slab, pos1));
  expect_set_intact(comm, d, ps, pos1, "slab map");
  const PosFn pos2 = [pos1](std::uint64_t id) {
    return wrap(pos1(id) + displacement(id, 2, 1.5 * kLx, 0.5));
  };
  for (std::size_t i = 0; i < ps.n_owned; ++i) ps.x[i] = pos2(ps.id[i]);
  const auto want2 = owner_changes(d, slab, pos1, slab, pos2);
  st = d.migrate(ps);
  EXPECT_EQ(comm.sum(st.sent), want2);
  EXPECT_EQ(comm.sum(st.received), want2);
  expect_set_intact(comm, d, ps, pos2, "large steps");
  report(comm, "migration large steps: moved " + std::to_string(comm.sum(st.sent)) + " (brute force " +
                   std::to_string(want2) + ")");
}

/// Rebalance outcome checks shared by the skewed scenes.
void expect_rebalanced(const sph::mpi::Comm& comm, Decomp& d, ParticleSet<2>& ps, const PosFn& pos,
                       const std::vector<int>& old_map, const sph::RebalanceStats& st,
                       const std::string& what) {
  const auto cost = d.block_cost(ps);
  const double mean = std::accumulate(cost.begin(), cost.end(), 0.0) / comm.size();
  const double bound = 1 + *std::max_element(cost.begin(), cost.end()) / mean;
  report(comm, "rebalance " + what + ": imbalance " + std::to_string(st.imbalance_before) + " -> " +
                   std::to_string(st.imbalance_after) +
                   " (granularity bound 1 + max block/mean = " + std::to_string(bound) + "), moved " +
                   std::to_string(st.moved) + ", " + std::to_string(st.seconds) + " s");
  if (comm.size() == 1) {
    EXPECT_FALSE(st.attempted);
    EXPECT_EQ(st.imbalance_after, 1.0);
    return;
  }
  EXPECT_TRUE(st.attempted);
  EXPECT_TRUE(st.changed);
  EXPECT_GT(st.imbalance_before, 1.5) << what << ": the scene is not skewed";
  // Max/mean cost per rank (the cost is 1..5 per particle, as the solver's
  // measured cost varies). Block granularity: the fullest block holds ~1% of
  // the total cost, ~1% P of a rank's mean share, so a greedy fill reaches
  // 1 + max block / mean <= 1.05 at np 4: the trigger is reachable, and is
  // the bound asserted.
  EXPECT_LT(bound, kTrigger) << what << ": blocks too coarse for the trigger";
  EXPECT_LT(st.imbalance_after, kTrigger) << what;
  EXPECT_EQ(st.imbalance_after, d.imbalance(ps));
  EXPECT_EQ(st.imbalance_after, sph::mpi::map_imbalance(d.map(), cost, comm.size()));
  EXPECT_GT(st.moved, 0u);
  EXPECT_EQ(st.moved, owner_changes(d, old_map, pos, d.map(), pos)) << what;
  expect_set_intact(comm, d, ps, pos, what);
  // Balanced now: an unforced rebalance does nothing.
  const auto map = d.map();
  const auto again = d.rebalance(ps, kTrigger, false);
  EXPECT_FALSE(again.attempted);
  EXPECT_EQ(d.map() == map, true);
}

/// Every particle in the bottom-left quarter of the tank (lattice halved).
V corner(std::uint64_t id) { return 0.5 * lattice(id); }

TEST(Decomposition, ForcedRebalanceBalancesSkewedLoad) {
  sph::mpi::Comm comm;
  {
    // a. Uniform particles, a map that gives every block to rank 0.
    Decomp d(comm, geometry(2));
    const PosFn pos = lattice;
    d.initial_partition(enumerate(pos));
    auto ps = make_owned(d, pos);
    d.set_map(ps, std::vector<int>(d.map().size(), 0));
    expect_set_intact(comm, d, ps, pos, "all on rank 0");
    EXPECT_NEAR(d.imbalance(ps), comm.size(), 1e-12);
    const auto old_map = d.map();
    const auto st = d.rebalance(ps, kTrigger, true);
    expect_rebalanced(comm, d, ps, pos, old_map, st, "all on rank 0");
  }
  {
    // b. The map of a uniform scene, the particles crowded into one corner
    //    (4x denser): the ranks away from it own nothing. Not forced: the
    //    trigger fires. Blocks of one cell for granularity.
    Decomp d(comm, geometry(1));
    d.initial_partition(enumerate(lattice));
    const PosFn pos = corner;
    auto ps = make_owned(d, pos);
    const auto old_map = d.map();
    const auto st = d.rebalance(ps, kTrigger, false);
    expect_rebalanced(comm, d, ps, pos, old_map, st, "corner");
  }
}

TEST(Decomposition, FailedPartitionKeepsTheOldMap) {
  sph::mpi::Comm comm;
  Decomp d(comm, geometry(1));
  d.initial_partition(enumerate(lattice));
  const PosFn pos = corner;
  auto ps = make_owned(d, pos);
  const auto old_map = d.map();
  const std::vector<std::uint64_t> old_ids(ps.id.begin(), ps.id.end());
  const double before = d.imbalance(ps);

  // a. Injected METIS failure: nothing changes, nothing moves.
  d.inject_partition_failure(true);
  auto st = d.rebalance(ps, kTrigger, true);
  EXPECT_EQ(st.attempted, comm.size() > 1);
  EXPECT_FALSE(st.changed);
  EXPECT_EQ(st.moved, 0u);
  EXPECT_EQ(st.imbalance_after, st.imbalance_before);
  EXPECT_EQ(st.imbalance_before, before);
  EXPECT_EQ(d.map() == old_map, true);
  EXPECT_EQ(
      comm.sum(static_cast<std::uint64_t>(std::vector<std::uint64_t>(ps.id.begin(), ps.id.end()) != old_ids)),
      0u)
      << "particles moved although the map was kept";
  expect_set_intact(comm, d, ps, pos, "injected failure");

  // b. Failure off again: the next rebalance succeeds.
  d.inject_partition_failure(false);
  st = d.rebalance(ps, kTrigger, true);
  EXPECT_EQ(st.changed, comm.size() > 1);
  if (comm.size() > 1) {
    EXPECT_LT(st.imbalance_after, kTrigger);
  }
  expect_set_intact(comm, d, ps, pos, "after recovery");
  report(comm, "failure fallback: imbalance kept at " + std::to_string(before) + ", then " +
                   std::to_string(st.imbalance_before) + " -> " + std::to_string(st.imbalance_after));

  // c. A real METIS outcome the rebalancer must refuse: every particle in one
  //    block leaves parts without particles (partition_blocks -> nullopt).
  const PosFn one_block = [](std::uint64_t id) {
    return vec(0.01 + 0.1 * unit(3 * id), 0.01 + 0.1 * unit(3 * id + 1));
  };
  Decomp d1(comm, geometry(1));
  d1.initial_partition(enumerate(lattice));
  auto ps1 = make_owned(d1, one_block);
  const auto map1 = d1.map();
  st = d1.rebalance(ps1, kTrigger, true);
  EXPECT_EQ(st.attempted, comm.size() > 1);
  EXPECT_FALSE(st.changed);
  EXPECT_EQ(d1.map() == map1, true);
  EXPECT_NEAR(st.imbalance_after, comm.size(), 1e-12);
  expect_set_intact(comm, d1, ps1, one_block, "one block");
}

TEST(Partition, RefusesMorePartsThanBlocksOrEmptyParts) {
  sph::mpi::BlockGrid grid{{3, 2}, {true, false}};
  std::string why;
  EXPECT_FALSE(sph::mpi::partition_blocks(grid, std::vector<double>(6, 1.0), 7, &why).has_value());
  EXPECT_NE(why.find("fewer blocks than ranks"), std::string::npos) << why;

  const auto one = sph::mpi::partition_blocks(grid, std::vector<double>(6, 1.0), 1, &why);
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(*one, std::vector<int>(6, 0));

  sph::mpi::BlockGrid g4{{4, 4}, {false, false}};
  std::vector<double> cost(16, 0.0);
  cost[5] = 100;
  why.clear();
  EXPECT_FALSE(sph::mpi::partition_blocks(g4, cost, 3, &why).has_value());
  EXPECT_NE(why.find("without particles"), std::string::npos) << why;
}

TEST(Partition, RelabelUndoesAPermutation) {
  sph::mpi::BlockGrid grid{{24, 10}, {true, false}};
  const auto n = static_cast<std::size_t>(grid.count());
  std::vector<double> cost(n);
  for (std::size_t k = 0; k < n; ++k)
    cost[k] = k % 10 < 6 ? 1.0 + static_cast<double>(k % 7) : 0.0;  // empty top rows
  const int P = 7;
  std::string why;
  const auto map = sph::mpi::partition_blocks(grid, cost, P, &why);
  ASSERT_TRUE(map.has_value()) << why;
  const std::vector<int> perm{3, 6, 0, 5, 1, 4, 2};
  std::vector<int> permuted(n);
  for (std::size_t k = 0; k < n; ++k) permuted[k] = perm[static_cast<std::size_t>((*map)[k])];
  EXPECT_EQ(sph::mpi::relabel_to_overlap(*map, permuted, cost, P), *map);
  EXPECT_EQ(sph::mpi::relabel_to_overlap(*map, *map, cost, P), *map);
  // Zero cost everywhere: the block count (1e-9 per block) still decides.
  EXPECT_EQ(sph::mpi::relabel_to_overlap(*map, permuted, std::vector<double>(n, 0.0), P), *map);
  // A slab map shifted by one label: relabelled back.
  const auto slab = sph::mpi::slab_partition(grid, cost, P);
  std::vector<int> shifted(n);
  for (std::size_t k = 0; k < n; ++k) shifted[k] = (slab[k] + 1) % P;
  EXPECT_EQ(sph::mpi::relabel_to_overlap(slab, shifted, cost, P), slab);
}

}  // namespace
