#include "mpi/decomposition.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sph::mpi {

namespace {
constexpr int kTagHalo = 100;

constexpr int kTagMigrate = 200;

/// Broadcasts a block map from rank 0, in pieces of at most max_message_bytes().
void bcast_map_from_root(std::vector<int>& map, MPI_Comm comm) {
  for_each_piece(map.size(), std::max<std::size_t>(1, max_message_bytes() / sizeof(int)),
                 [&](std::size_t at, std::size_t n) {
                   MPI_Bcast(map.data() + at, static_cast<int>(n), MPI_INT, 0, comm);
                 });
}

constexpr int kTagCosts = 300;

/// Every rank's (key, cost) pairs on rank 0, in rank order (empty
/// elsewhere); point to point, in pieces of at most max_message_bytes().
std::vector<std::pair<std::uint64_t, double>> gather_pairs_to_root(
    const std::vector<std::pair<std::uint64_t, double>>& mine, const Comm& comm) {
  const std::size_t piece = std::max<std::size_t>(1, max_message_bytes() / sizeof(double));
  std::vector<std::uint64_t> keys(mine.size());
  std::vector<double> costs(mine.size());
  for (std::size_t i = 0; i < mine.size(); ++i) keys[i] = mine[i].first, costs[i] = mine[i].second;
  if (!comm.root()) {
    std::uint64_t n = mine.size();
    MPI_Send(&n, 1, MPI_UINT64_T, 0, kTagCosts, comm.raw());
    for_each_piece(mine.size(), piece, [&](std::size_t at, std::size_t m) {
      MPI_Send(keys.data() + at, static_cast<int>(m), MPI_UINT64_T, 0, kTagCosts + 1, comm.raw());
      MPI_Send(costs.data() + at, static_cast<int>(m), MPI_DOUBLE, 0, kTagCosts + 2, comm.raw());
    });
    return {};
  }
  std::vector<std::pair<std::uint64_t, double>> all = mine;
  for (int r = 1; r < comm.size(); ++r) {
    std::uint64_t n = 0;
    MPI_Recv(&n, 1, MPI_UINT64_T, r, kTagCosts, comm.raw(), MPI_STATUS_IGNORE);
    keys.resize(n);
    costs.resize(n);
    for_each_piece(n, piece, [&](std::size_t at, std::size_t m) {
      MPI_Recv(keys.data() + at, static_cast<int>(m), MPI_UINT64_T, r, kTagCosts + 1, comm.raw(),
               MPI_STATUS_IGNORE);
      MPI_Recv(costs.data() + at, static_cast<int>(m), MPI_DOUBLE, r, kTagCosts + 2, comm.raw(),
               MPI_STATUS_IGNORE);
    });
    for (std::size_t i = 0; i < n; ++i) all.emplace_back(keys[i], costs[i]);
  }
  return all;
}

/// Broadcasts cut keys (nparts + 1 of them) from rank 0.
void bcast_cuts_from_root(CutKeys& cuts, MPI_Comm comm) {
  for_each_piece(cuts.size(), std::max<std::size_t>(1, max_message_bytes() / sizeof(std::uint64_t)),
                 [&](std::size_t at, std::size_t n) {
                   MPI_Bcast(cuts.data() + at, static_cast<int>(n), MPI_UINT64_T, 0, comm);
                 });
}
}  // namespace

template <int Dim>
BlockLayout<Dim>::BlockLayout(const BlockGeometry<Dim>& g) : lower(g.lower) {
  grid.dims.resize(Dim);
  grid.periodic.resize(Dim);
  const double bmin = g.min_cell * g.block_cells;
  for (int d = 0; d < Dim; ++d) {
    const double L = g.upper[d] - g.lower[d];
    grid.periodic[d] = g.periodic[d];
    if (g.periodic[d]) {
      // Whole blocks around a periodic axis: the block grows to L / n >= bmin.
      const auto n = static_cast<std::int64_t>(std::floor(L / bmin));
      if (n < 1)
        throw std::runtime_error("BlockDecomposition: periodic length " + std::to_string(L) +
                                 " is shorter than one block (" + std::to_string(bmin) + ")");
      grid.dims[d] = n;
      block_size[d] = L / static_cast<double>(n);
    } else {
      grid.dims[d] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(L / bmin)));
      block_size[d] = bmin;
    }
  }
}

template <int Dim>
BlockDecomposition<Dim>::BlockDecomposition(const Comm& comm, const Geometry& g)
    : comm_(comm), geom_(g), layout_(g) {
  if (g.partitioner == Partitioner::kHilbert) {
    curve_.emplace(layout_.grid);
    cuts_ = all_on_rank0(layout_.grid, size());
  } else {
    map_.assign(static_cast<std::size_t>(layout_.grid.count()), 0);
  }
  update_peers();
}

namespace {
/// The coordinates of block k (row-major, the last axis fastest).
template <int Dim>
std::array<std::int64_t, Dim> block_coords(const BlockGrid& grid, std::int64_t k) {
  std::array<std::int64_t, Dim> c;
  for (int d = Dim - 1; d >= 0; --d) {
    c[static_cast<std::size_t>(d)] = k % grid.dims[static_cast<std::size_t>(d)];
    k /= grid.dims[static_cast<std::size_t>(d)];
  }
  return c;
}
}  // namespace

template <int Dim>
int BlockDecomposition<Dim>::owner_of(std::int64_t k) const {
  if (!curve_) return map_[static_cast<std::size_t>(k)];
  const auto c = block_coords<Dim>(layout_.grid, k);
  const std::int64_t i = box_.cell(c.data());
  return i >= 0 ? box_owner_[static_cast<std::size_t>(i)] : owner_of_key(cuts_, curve_->key(c.data()));
}

template <int Dim>
bool BlockDecomposition<Dim>::border_of(std::int64_t k) const {
  if (!curve_) return border_[static_cast<std::size_t>(k)] != 0;
  const auto c = block_coords<Dim>(layout_.grid, k);
  const std::int64_t i = box_.cell(c.data());
  return i < 0 || box_border_[static_cast<std::size_t>(i)] != 0;
}

template <int Dim>
template <class F>
void BlockDecomposition<Dim>::for_each_own_block(F&& f) const {
  if (!curve_) {
    const std::int64_t n = layout_.grid.count();
    for (std::int64_t k = 0; k < n; ++k)
      if (map_[static_cast<std::size_t>(k)] == rank()) f(k);
    return;
  }
  const std::int64_t cells = box_.cells();
  std::array<std::int64_t, Dim> o{};  // the cell's offset in the box
  for (std::int64_t i = 0; i < cells; ++i) {
    if (box_owner_[static_cast<std::size_t>(i)] == rank()) {
      std::int64_t k = 0;
      for (int d = 0; d < Dim; ++d) {
        const auto ud = static_cast<std::size_t>(d);
        k = k * layout_.grid.dims[ud] + box_.lo[ud] + o[ud];
      }
      f(k);
    }
    for (int d = Dim - 1; d >= 0; --d) {
      const auto ud = static_cast<std::size_t>(d);
      if (++o[ud] < box_.n[ud]) break;
      o[ud] = 0;
    }
  }
}

template <int Dim>
void BlockDecomposition<Dim>::rebuild_box(int pad) {
  box_pad_ = pad;
  box_ = own_box(*curve_, layout_.grid, cuts_, rank(), pad);
  const std::int64_t cells = box_.cells();
  box_owner_.assign(static_cast<std::size_t>(cells), 0);
  box_border_.assign(static_cast<std::size_t>(cells), 1);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < cells; ++i) {
    std::array<std::int64_t, Dim> c;
    std::int64_t r = i;
    for (int d = Dim - 1; d >= 0; --d) {
      const auto ud = static_cast<std::size_t>(d);
      c[ud] = box_.lo[ud] + r % box_.n[ud];
      r /= box_.n[ud];
    }
    box_owner_[static_cast<std::size_t>(i)] = owner_of_key(cuts_, curve_->key(c.data()));
  }
  box_owner_.shrink_to_fit();
  box_border_.shrink_to_fit();
}

template <int Dim>
void BlockDecomposition<Dim>::update_peers() {
  border_valid_ = false;  // the map changed: update_border recomputes
  if (curve_) {
    std::int64_t reach = kOwnerBoxPad - 1;
    for (const auto r : border_reach_) reach = std::max(reach, r);
    rebuild_box(static_cast<int>(reach) + 1);
  }
  std::vector<char> is_peer(static_cast<std::size_t>(size()), 0);
  for_each_own_block([&](std::int64_t k) {
    std::array<std::int64_t, Dim> c;
    std::int64_t r = k;
    for (int d = Dim - 1; d >= 0; --d) {
      c[static_cast<std::size_t>(d)] = r % layout_.grid.dims[static_cast<std::size_t>(d)];
      r /= layout_.grid.dims[static_cast<std::size_t>(d)];
    }
    std::array<int, Dim> off;
    off.fill(-1);
    while (true) {
      std::int64_t kk = 0;
      bool ok = true;
      for (int d = 0; d < Dim; ++d) {
        const auto D = layout_.grid.dims[static_cast<std::size_t>(d)];
        std::int64_t cc = c[static_cast<std::size_t>(d)] + off[static_cast<std::size_t>(d)];
        if (cc < 0 || cc >= D) {
          if (!layout_.grid.periodic[static_cast<std::size_t>(d)]) {
            ok = false;
            break;
          }
          cc = (cc + D) % D;
        }
        kk = kk * D + cc;
      }
      if (ok) is_peer[static_cast<std::size_t>(owner_of(kk))] = 1;
      int d = Dim - 1;
      while (d >= 0 && off[static_cast<std::size_t>(d)] == 1) off[static_cast<std::size_t>(d--)] = -1;
      if (d < 0) break;
      ++off[static_cast<std::size_t>(d)];
    }
  });
  peers_.clear();
  for (int p = 0; p < size(); ++p)
    if (is_peer[static_cast<std::size_t>(p)] && p != rank()) peers_.push_back(p);
}

template <int Dim>
std::vector<double> BlockDecomposition<Dim>::allgatherv(const std::vector<double>& x) const {
  // 64-bit counts and offsets; one MPI_Allgatherv when everything fits in
  // one message (int counts and displacements), else each rank's part
  // broadcast in pieces of at most max_message_bytes().
  const auto counts = comm_.allgather(static_cast<std::uint64_t>(x.size()));
  std::vector<std::uint64_t> offsets(counts.size() + 1, 0);
  for (std::size_t p = 0; p < counts.size(); ++p) offsets[p + 1] = offsets[p] + counts[p];
  std::vector<double> all(static_cast<std::size_t>(offsets.back()));
  const std::size_t piece = std::max<std::size_t>(1, max_message_bytes() / sizeof(double));
  if (offsets.back() <= piece) {
    std::vector<int> c(counts.size()), d(counts.size());
    for (std::size_t p = 0; p < counts.size(); ++p) {
      c[p] = static_cast<int>(counts[p]);
      d[p] = static_cast<int>(offsets[p]);
    }
    MPI_Allgatherv(x.data(), static_cast<int>(x.size()), MPI_DOUBLE, all.data(), c.data(), d.data(),
                   MPI_DOUBLE, comm_.raw());
    return all;
  }
  std::copy(x.begin(), x.end(),
            all.begin() + static_cast<std::ptrdiff_t>(offsets[static_cast<std::size_t>(rank())]));
  for (int p = 0; p < size(); ++p) {
    const auto up = static_cast<std::size_t>(p);
    for_each_piece(static_cast<std::size_t>(counts[up]), piece, [&](std::size_t at, std::size_t n) {
      MPI_Bcast(all.data() + offsets[up] + at, static_cast<int>(n), MPI_DOUBLE, p, comm_.raw());
    });
  }
  return all;
}

template <int Dim>
void BlockDecomposition<Dim>::initial_partition(const Enumerator& scene) {
  const auto weigh = [&] {
    std::vector<double> cost(static_cast<std::size_t>(layout_.grid.count()), 0.0);
    scene([&](const V& x, double c) { cost[static_cast<std::size_t>(block_of(x))] += c; });
    return cost;
  };
  if (curve_) {
    // Rank 0 alone weighs the scene; every rank makes its map from rank 0's cuts, in place.
    CutKeys cuts(static_cast<std::size_t>(size()) + 1);
    if (comm_.root()) cuts = first_cuts(layout_.grid, weigh(), size());
    bcast_cuts_from_root(cuts, comm_.raw());
    cuts_ = std::move(cuts);
    update_peers();
    return;
  }
  const std::vector<double> cost = weigh();
  std::vector<int> map;
  if (comm_.root()) {
    std::string why;
    map = first_map(layout_.grid, cost, size(), !fail_partition_, &why);
    if (!why.empty()) std::fprintf(stderr, "splitsph: METIS not used (%s): slab partition\n", why.c_str());
  } else {
    map.resize(cost.size());
  }
  bcast_map_from_root(map, comm_.raw());
  map_ = std::move(map);
  update_peers();
}

template <int Dim>
MigrationStats BlockDecomposition<Dim>::migrate_to_owners(ParticleSet<Dim>& ps, bool all_peers) {
  ps.drop_copies();
  std::vector<int>& peers = mig_peers_;  // scratch kept across steps
  peers = peers_;
  bool need_all = all_peers;
  std::vector<int>& owner = owner_;  // scratch kept across steps
  owner.resize(ps.n_owned);
  const auto n_owned = static_cast<std::int64_t>(ps.n_owned);
  const int me = rank();
#pragma omp parallel for schedule(static) reduction(|| : need_all)
  for (std::int64_t i = 0; i < n_owned; ++i) {
    owner[i] = owner_of(block_of(ps.x[i]));
    if (owner[i] != me && !std::binary_search(peers.begin(), peers.end(), owner[i])) need_all = true;
  }
  // A particle that jumped past the neighbouring ranks (or a new map) needs
  // the all-ranks exchange; everyone must agree to take part in it.
  if (comm_.any(need_all)) {
    peers.clear();
    for (int p = 0; p < size(); ++p)
      if (p != rank()) peers.push_back(p);
  }
  CommPlan<Dim>& plan = migrate_plan_;
  plan.reset(peers);
  std::vector<char>& remove = remove_;
  remove.assign(ps.n_owned, 0);
  MigrationStats st;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (owner[i] == rank()) continue;
    const auto it = std::lower_bound(peers.begin(), peers.end(), owner[i]);
    plan.send_index[static_cast<std::size_t>(it - peers.begin())].push_back(static_cast<std::uint32_t>(i));
    remove[i] = 1;
    ++st.sent;
  }
  const std::size_t n0 = ps.n_owned;
  execute(comm_, plan, ps, kMigrate, n0, true, kTagMigrate);
  st.received = plan.received;
  if (st.sent == 0 && st.received == 0) return st;  // nothing moved: no compaction
  // Received particles sit at [n0, n0 + received): mark them kept, remove the sent.
  remove.resize(n0 + plan.received, 0);
  ps.n_owned = n0 + plan.received;
  ps.remove_owned(remove);
  return st;
}

template <int Dim>
MigrationStats BlockDecomposition<Dim>::migrate(ParticleSet<Dim>& ps) {
  return migrate_to_owners(ps, false);
}

template <int Dim>
void BlockDecomposition<Dim>::exchange_halo(ParticleSet<Dim>& ps, double range, unsigned uses) {
  ps.drop_copies();
  range_ = range;
  halo_.reset(peers_);
  std::array<double, Dim> L;
  for (int d = 0; d < Dim; ++d) L[static_cast<std::size_t>(d)] = geom_.upper[d] - geom_.lower[d];
  // Destinations of one particle: (rank, image) pairs, deduplicated.
  std::vector<std::pair<int, int>>& dest = dest_;
  int nimages = 1;
  for (int d = 0; d < Dim; ++d) nimages *= 3;
  update_border(range);
  // Interior blocks (every block within reach ours, no periodic wrap) send
  // nothing: only the border blocks' particles are scanned (which: threaded).
  const auto n_owned = static_cast<std::int64_t>(ps.n_owned);
  scan_.resize(ps.n_owned);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n_owned; ++i)
    scan_[static_cast<std::size_t>(i)] = border_of(block_of(ps.x[i])) ? 1 : 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (!scan_[i]) continue;
    dest.clear();
    for (int img = 0; img < nimages; ++img) {
      // Image shift s[d] in {-1, 0, 1} (only on periodic axes).
      std::array<int, Dim> s;
      int r = img;
      bool valid = true;
      for (int d = 0; d < Dim; ++d) {
        s[static_cast<std::size_t>(d)] = r % 3 - 1;
        r /= 3;
        if (s[static_cast<std::size_t>(d)] != 0 && !geom_.periodic[static_cast<std::size_t>(d)])
          valid = false;
      }
      if (!valid) continue;
      // Blocks overlapped by the box [x' - range, x' + range].
      std::array<std::int64_t, Dim> lo, hi;
      for (int d = 0; d < Dim; ++d) {
        const auto D = layout_.grid.dims[static_cast<std::size_t>(d)];
        const double xd = ps.x[i][d] + s[static_cast<std::size_t>(d)] * L[static_cast<std::size_t>(d)];
        auto a = clamped_floor((xd - range - geom_.lower[d]) / layout_.block_size[d], -1, D);
        auto b = clamped_floor((xd + range - geom_.lower[d]) / layout_.block_size[d], -1, D);
        if (geom_.periodic[static_cast<std::size_t>(d)]) {
          a = std::max<std::int64_t>(a, 0);
          b = std::min<std::int64_t>(b, D - 1);
          if (a > b) {
            valid = false;
            break;
          }
        } else {
          a = std::clamp<std::int64_t>(a, 0, D - 1);
          b = std::clamp<std::int64_t>(b, 0, D - 1);
        }
        lo[static_cast<std::size_t>(d)] = a;
        hi[static_cast<std::size_t>(d)] = b;
      }
      if (!valid) continue;
      std::array<std::int64_t, Dim> c = lo;
      while (true) {
        std::int64_t k = 0;
        for (int d = 0; d < Dim; ++d)
          k = k * layout_.grid.dims[static_cast<std::size_t>(d)] + c[static_cast<std::size_t>(d)];
        const int owner = owner_of(k);
        if (owner != rank() || img != nimages / 2) {
          const std::pair<int, int> key{owner, img};
          if (std::find(dest.begin(), dest.end(), key) == dest.end()) dest.push_back(key);
        }
        int d = Dim - 1;
        while (d >= 0 && c[static_cast<std::size_t>(d)] == hi[static_cast<std::size_t>(d)]) {
          c[static_cast<std::size_t>(d)] = lo[static_cast<std::size_t>(d)];
          --d;
        }
        if (d < 0) break;
        ++c[static_cast<std::size_t>(d)];
      }
    }
    for (const auto& [owner, img] : dest) {
      V shift = V::Zero();
      int r = img;
      bool shifted = false;
      for (int d = 0; d < Dim; ++d) {
        const int sd = r % 3 - 1;
        r /= 3;
        shift[d] = sd * L[static_cast<std::size_t>(d)];
        shifted = shifted || sd != 0;
      }
      if (owner == rank()) {
        halo_.self_index.push_back(static_cast<std::uint32_t>(i));
        halo_.self_shift.push_back(shift);
        continue;
      }
      const auto it = std::lower_bound(halo_.peers.begin(), halo_.peers.end(), owner);
      if (it == halo_.peers.end() || *it != owner)
        throw std::logic_error("exchange_halo: destination rank " + std::to_string(owner) + " is not a peer");
      const auto p = static_cast<std::size_t>(it - halo_.peers.begin());
      halo_.send_index[p].push_back(static_cast<std::uint32_t>(i));
      halo_.send_shift[p].push_back(shift);
    }
  }
  const std::size_t n0 = ps.n_owned;
  execute(comm_, halo_, ps, uses, n0, true, kTagHalo);
  ps.n_halo = halo_.received;
  // Fields not exchanged are not meaningful on halo entries; mark them.
  for (std::size_t k = n0; k < ps.size(); ++k) ps.kind[k] = static_cast<std::uint8_t>(Kind::Fluid);
}

template <int Dim>
void BlockDecomposition<Dim>::update_border(double range) {
  std::array<std::int64_t, Dim> reach;
  for (int d = 0; d < Dim; ++d)
    reach[static_cast<std::size_t>(d)] =
        std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(range / layout_.block_size[d])));
  if (border_valid_ && reach == border_reach_) return;
  border_reach_ = reach;
  border_valid_ = true;
  // Another rank's block counts as a border: an owned particle can sit in
  // one between a migration and the next (a shifting displacement, a wave).
  if (curve_) {
    const std::int64_t r = *std::max_element(reach.begin(), reach.end());
    if (r + 1 > box_pad_) rebuild_box(static_cast<int>(r) + 1);  // the reach's owners inside the box
    std::fill(box_border_.begin(), box_border_.end(), 1);
  } else {
    border_.assign(static_cast<std::size_t>(layout_.grid.count()), 1);
  }
  for_each_own_block([&](std::int64_t k) {
    std::array<std::int64_t, Dim> c, off;
    std::int64_t r = k;
    for (int d = Dim - 1; d >= 0; --d) {
      c[static_cast<std::size_t>(d)] = r % layout_.grid.dims[static_cast<std::size_t>(d)];
      r /= layout_.grid.dims[static_cast<std::size_t>(d)];
    }
    for (int d = 0; d < Dim; ++d) off[static_cast<std::size_t>(d)] = -reach[static_cast<std::size_t>(d)];
    bool border = false;
    while (!border) {
      std::int64_t kk = 0;
      bool inside = true;
      for (int d = 0; d < Dim; ++d) {
        const auto D = layout_.grid.dims[static_cast<std::size_t>(d)];
        const std::int64_t cc = c[static_cast<std::size_t>(d)] + off[static_cast<std::size_t>(d)];
        if (cc < 0 || cc >= D) {
          // Outside the grid: a periodic image (a border), or nothing.
          if (geom_.periodic[static_cast<std::size_t>(d)]) border = true;
          inside = false;
          break;
        }
        kk = kk * D + cc;
      }
      if (inside && owner_of(kk) != rank()) border = true;
      int d = Dim - 1;
      while (d >= 0 && off[static_cast<std::size_t>(d)] == reach[static_cast<std::size_t>(d)])
        off[static_cast<std::size_t>(d)] = -reach[static_cast<std::size_t>(d)], --d;
      if (d < 0) break;
      ++off[static_cast<std::size_t>(d)];
    }
    if (curve_) {
      const auto cc = block_coords<Dim>(layout_.grid, k);
      box_border_[static_cast<std::size_t>(box_.cell(cc.data()))] = border ? 1 : 0;
    } else {
      border_[static_cast<std::size_t>(k)] = border ? 1 : 0;
    }
  });
}

template <int Dim>
void BlockDecomposition<Dim>::refresh_halo(ParticleSet<Dim>& ps, unsigned uses) {
  ps.resize(ps.n_local());
  execute(comm_, halo_, ps, uses, ps.n_owned, false, kTagHalo);
}

template <int Dim>
std::vector<double> BlockDecomposition<Dim>::block_cost(const ParticleSet<Dim>& ps) const {
  std::vector<double> cost(static_cast<std::size_t>(layout_.grid.count()), 0.0);
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    cost[static_cast<std::size_t>(block_of(ps.x[i]))] += particle_cost(ps, i);
  comm_.sum(std::span<double>(cost));
  return cost;
}

template <int Dim>
double BlockDecomposition<Dim>::imbalance(const ParticleSet<Dim>& ps) const {
  // Cost = measured work (1 + pair interactions per particle, integer-valued,
  // so the sums are exact), 1 per particle before the first evaluation.
  double mine = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) mine += particle_cost(ps, i);
  const auto all = comm_.allgather(mine);
  const double total = std::accumulate(all.begin(), all.end(), 0.0);
  if (!(total > 0)) return 1.0;
  return *std::max_element(all.begin(), all.end()) / (total / size());
}

template <int Dim>
std::vector<int> BlockDecomposition<Dim>::map() const {
  return curve_ ? map_of_cuts(*curve_, layout_.grid, cuts_) : map_;
}

template <int Dim>
MigrationStats BlockDecomposition<Dim>::set_map(ParticleSet<Dim>& ps, const std::vector<int>& map) {
  if (curve_) throw std::logic_error("set_map: the Hilbert partitioner has no map to set");
  if (map.size() != map_.size()) throw std::invalid_argument("set_map: wrong map size");
  map_ = map;
  update_peers();
  return migrate_to_owners(ps, true);
}

template <int Dim>
RebalanceStats BlockDecomposition<Dim>::rebalance(ParticleSet<Dim>& ps, double trigger, bool force) {
  const auto t0 = std::chrono::steady_clock::now();
  RebalanceStats st;
  ps.drop_copies();
  // The cheap check first (one pass, one all-gather of a double); the block
  // costs (an allreduce over every block) only when a repartition is tried.
  st.imbalance_before = imbalance(ps);
  st.imbalance_after = st.imbalance_before;
  if (size() == 1 || (!force && st.imbalance_before <= trigger)) return st;
  st.attempted = true;
  if (curve_) {
    if (rebalanced_curve(ps, trigger)) {
      const auto m = migrate_to_owners(ps, true);
      st.moved = comm_.sum(m.sent);
      st.changed = true;
      st.imbalance_after = imbalance(ps);
    }
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return st;
  }
  const auto cost = block_cost(ps);
  std::vector<int> map;
  if (rebalanced(cost, &map)) {
    const auto m = set_map(ps, map);
    st.moved = comm_.sum(m.sent);
    st.changed = true;
    st.imbalance_after = imbalance(ps);
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

template <int Dim>
bool BlockDecomposition<Dim>::rebalanced_curve(const ParticleSet<Dim>& ps, double trigger) {
  // Each rank's cost per block of its particles, (key, cost) pairs merged
  // by key: on rank 0, in rank order, the blocks along the curve.
  std::vector<std::pair<std::uint64_t, double>> mine(ps.n_owned);
  for (std::size_t i = 0; i < ps.n_owned; ++i)
    mine[i] = {curve_->key_of_block(block_of(ps.x[i])), particle_cost(ps, i)};
  std::stable_sort(mine.begin(), mine.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t n = 0;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    if (n > 0 && mine[n - 1].first == mine[i].first)
      mine[n - 1].second += mine[i].second;
    else
      mine[n++] = mine[i];
  }
  mine.resize(n);
  mine.shrink_to_fit();
  auto all = gather_pairs_to_root(mine, comm_);
  mine = {};
  int adopt = 0;
  CutKeys cuts(cuts_.size());
  if (comm_.root()) {
    auto fresh = rebalanced_cuts(curve_load(std::move(all), curve_->end()), cuts_, size(), trigger);
    if (fresh) cuts = std::move(*fresh), adopt = 1;
  }
  MPI_Bcast(&adopt, 1, MPI_INT, 0, comm_.raw());
  if (!adopt) return false;
  // Rank 0's cuts to every rank, each making its map from them in place.
  bcast_cuts_from_root(cuts, comm_.raw());
  cuts_ = std::move(cuts);
  update_peers();
  return true;
}

template <int Dim>
bool BlockDecomposition<Dim>::rebalanced(const std::vector<double>& cost, std::vector<int>* map) {
  int adopt = 0;
  map->assign(map_.size(), 0);
  if (comm_.root()) {
    std::string why;
    auto fresh = rebalanced_map(layout_.grid, map_, cost, size(), !fail_partition_, &why);
    if (!why.empty() && why != "fewer blocks than ranks")
      std::fprintf(stderr, "splitsph: METIS not used (%s): the old map is kept\n", why.c_str());
    if (fresh) {
      *map = std::move(*fresh);
      adopt = 1;
    }
  }
  MPI_Bcast(&adopt, 1, MPI_INT, 0, comm_.raw());
  if (!adopt) return false;
  bcast_map_from_root(*map, comm_.raw());
  return true;
}

template struct BlockLayout<2>;
template struct BlockLayout<3>;
template class BlockDecomposition<2>;
template class BlockDecomposition<3>;

}  // namespace sph::mpi
