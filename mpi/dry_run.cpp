#include "mpi/dry_run.hpp"

#include <metis.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "mpi/partition.hpp"
#include "mpi/plan.hpp"

namespace sph::mpi {

namespace {
Spread spread(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  return s;
}

}  // namespace

MapFigures map_figures(const std::vector<int>& map, const std::vector<double>& particles,
                       const std::vector<double>& cost, int nparts) {
  const auto P = static_cast<std::size_t>(nparts);
  std::vector<double> blocks(P, 0.0), owned(P, 0.0);
  for (std::size_t k = 0; k < map.size(); ++k) {
    blocks[static_cast<std::size_t>(map[k])] += 1;
    owned[static_cast<std::size_t>(map[k])] += particles[k];
  }
  MapFigures f;
  f.blocks = spread(blocks);
  f.particles = spread(owned);
  f.empty_ranks = static_cast<int>(std::count(owned.begin(), owned.end(), 0.0));
  f.imbalance = map_imbalance(map, cost, nparts);
  return f;
}

template <int Dim>
BlockParts<Dim>::BlockParts(const BlockLayout<Dim>& layout, double range) : layout_(layout) {
  for (int d = 0; d < Dim; ++d) {
    Axis& a = axes_[static_cast<std::size_t>(d)];
    double f = std::min(1.0, range / layout.block_size[d]);
    if (std::abs(2 * f - 1) < 1e-9) f = 0.5;  // block_cells = 2: the two halves, no sliver between
    if (std::abs(f - 1) < 1e-9) f = 1;        // block_cells = 1: one part, reaching both sides
    const auto add = [&](double from, double to, int lo, int hi) {
      if (!(to > from)) return;
      a.start[static_cast<std::size_t>(a.n)] = from;
      a.lo[static_cast<std::size_t>(a.n)] = lo;
      a.hi[static_cast<std::size_t>(a.n)] = hi;
      ++a.n;
    };
    if (2 * f <= 1) {
      add(0, f, -1, 0);
      add(f, 1 - f, 0, 0);
      add(1 - f, 1, 0, 1);
    } else {
      add(0, 1 - f, -1, 0);
      add(1 - f, f, -1, 1);
      add(f, 1, 0, 1);
    }
    n_ *= a.n;
  }
}

template <int Dim>
int BlockParts<Dim>::part_of(const Vec<Dim>& x) const {
  int p = 0;
  for (int d = 0; d < Dim; ++d) {
    const Axis& a = axes_[static_cast<std::size_t>(d)];
    const double t = (x[d] - layout_.lower[d]) / layout_.block_size[d];
    const auto c = clamped_floor(t, 0, layout_.grid.dims[static_cast<std::size_t>(d)] - 1);
    const double u = t - static_cast<double>(c);  // in [0, 1) inside the grid
    int i = 0;
    while (i + 1 < a.n && u >= a.start[static_cast<std::size_t>(i + 1)]) ++i;
    p = p * a.n + i;
  }
  return p;
}

template <int Dim>
HaloCount count_halo(const BlockParts<Dim>& parts, const std::vector<int>& map,
                     const std::vector<float>& parts_count, int nparts, int ranks_per_node) {
  const auto& g = parts.layout().grid;
  const int per_block = parts.per_block();
  HaloCount h;
  h.received.assign(static_cast<std::size_t>(nparts), 0.0);
  h.internode.assign(static_cast<std::size_t>(nparts), 0.0);
  constexpr int kNeighbours = Dim == 2 ? 9 : 27;
  const std::int64_t n = g.count();
  for (std::int64_t k = 0; k < n; ++k) {
    const float* count =
        parts_count.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(per_block);
    if (std::all_of(count, count + per_block, [](float x) { return x == 0; })) continue;
    const int own = map[static_cast<std::size_t>(k)];
    std::array<std::int64_t, Dim> c;
    std::int64_t r = k;
    for (int d = Dim - 1; d >= 0; --d) {
      c[static_cast<std::size_t>(d)] = r % g.dims[static_cast<std::size_t>(d)];
      r /= g.dims[static_cast<std::size_t>(d)];
    }
    // Owners of the 3^Dim neighbours (-1: outside the grid), offset index
    // sum_d (o_d + 1) 3^(Dim-1-d), and the periodic image each is reached
    // through (which axes wrap, and which way): the run sends one copy per
    // (rank, image).
    std::array<int, kNeighbours> owner, image;
    bool border = false;
    for (int j = 0; j < kNeighbours; ++j) {
      std::int64_t kk = 0;
      int rest = j;
      bool inside = true;
      image[static_cast<std::size_t>(j)] = 0;
      for (int d = 0, div = kNeighbours / 3; d < Dim; ++d, div /= 3) {
        const auto D = g.dims[static_cast<std::size_t>(d)];
        std::int64_t cc = c[static_cast<std::size_t>(d)] + rest / div - 1;
        rest %= div;
        if (cc < 0 || cc >= D) {
          if (!g.periodic[static_cast<std::size_t>(d)]) {
            inside = false;
            break;
          }
          image[static_cast<std::size_t>(j)] += (cc < 0 ? 1 : 2) * div;
          cc = (cc + D) % D;
        }
        kk = kk * D + cc;
      }
      owner[static_cast<std::size_t>(j)] = inside ? map[static_cast<std::size_t>(kk)] : -1;
      if (inside && owner[static_cast<std::size_t>(j)] != own) border = true;
    }
    if (!border) continue;
    // Each part: its particles, once to each (other rank, image) among the
    // neighbours it reaches.
    for (int p = 0; p < per_block; ++p) {
      const double np = count[p];
      if (np == 0) continue;
      std::array<int, Dim> lo, hi;
      for (int d = Dim - 1, rest = p; d >= 0; --d) {
        const auto& a = parts.axis(d);
        lo[static_cast<std::size_t>(d)] = a.lo[static_cast<std::size_t>(rest % a.n)];
        hi[static_cast<std::size_t>(d)] = a.hi[static_cast<std::size_t>(rest % a.n)];
        rest /= a.n;
      }
      std::array<int, kNeighbours> dest, dest_image;
      int ndest = 0;
      std::array<int, Dim> o = lo;
      while (true) {
        int j = 0;
        for (int d = 0; d < Dim; ++d) j = j * 3 + o[static_cast<std::size_t>(d)] + 1;
        const int q = owner[static_cast<std::size_t>(j)], im = image[static_cast<std::size_t>(j)];
        bool seen = q < 0 || q == own;
        for (int i = 0; i < ndest && !seen; ++i)
          seen = dest[static_cast<std::size_t>(i)] == q && dest_image[static_cast<std::size_t>(i)] == im;
        if (!seen) {
          dest[static_cast<std::size_t>(ndest)] = q;
          dest_image[static_cast<std::size_t>(ndest++)] = im;
        }
        int d = Dim - 1;
        while (d >= 0 && o[static_cast<std::size_t>(d)] == hi[static_cast<std::size_t>(d)])
          o[static_cast<std::size_t>(d)] = lo[static_cast<std::size_t>(d)], --d;
        if (d < 0) break;
        ++o[static_cast<std::size_t>(d)];
      }
      for (int i = 0; i < ndest; ++i) {
        const int q = dest[static_cast<std::size_t>(i)];
        h.received[static_cast<std::size_t>(q)] += np;
        if (ranks_per_node > 0 && q / ranks_per_node != own / ranks_per_node)
          h.internode[static_cast<std::size_t>(q)] += np;
      }
    }
  }
  h.total = std::accumulate(h.received.begin(), h.received.end(), 0.0);
  return h;
}

std::int64_t adjacency_entries(const BlockGrid& grid) {
  const std::int64_t n = grid.count();
  std::int64_t e = 0;
  for (std::size_t d = 0; d < grid.dims.size(); ++d) {
    const std::int64_t D = grid.dims[d];
    const std::int64_t lines = n / D;  // rows of blocks along axis d
    if (!grid.periodic[d])
      e += 2 * (D - 1) * lines;
    else if (D >= 3)
      e += 2 * D * lines;
    else if (D == 2)
      e += 2 * lines;  // -1 and +1 are the same block: one entry each
  }
  return e;
}

template <int Dim>
MemoryAccount memory_account(const BlockGrid& grid, int nparts, double owned, double halo,
                             Partitioner partitioner, double nonempty, double box_blocks) {
  const auto B = static_cast<double>(grid.count());
  const auto P = static_cast<double>(nparts);
  MemoryAccount m;
  // map_ (int), border_ (char); at a rebalance the costs (double) and the
  // MPI library's reduction buffer (as large, at most), the new map (int).
  m.per_block_every_rank = sizeof(int) + sizeof(char) + 2 * sizeof(double) + sizeof(int);
  // scan_, remove_ (char), owner_ (int) per owned particle; the halo plan's
  // send_index (uint32) and packed send / receive buffers per copy (copies
  // sent taken as many as received).
  const double copy = 2.0 * static_cast<double>(entry_bytes<Dim>(kEval)) + sizeof(std::uint32_t);
  m.block_bytes = m.per_block_every_rank * B;
  m.every_rank = m.block_bytes + 6.0 * owned + copy * halo;
  const auto idx = static_cast<double>(sizeof(idx_t));
  const auto adj = static_cast<double>(adjacency_entries(grid));
  // vwgt, xadj, part (idx_t per block), adj and adjw (idx_t per entry), the
  // parts copied into a std::vector<int>.
  m.metis_graph = idx * (3 * B + 1) + 2 * idx * adj + sizeof(int) * B;
  m.overlap_matrix = sizeof(double) * P * P;
  if (partitioner == Partitioner::kHilbert) {
    // Every rank: the owner box's owners and border flags (int, char per
    // box block) and the cut keys (no per-block costs: a rebalance sorts
    // (key, cost) pairs of the owned particles, 16 B each, merged by block,
    // and sends them to rank 0). Rank 0: the scene's cost per block at the
    // first partition (8 B per block), and at either partition 48 B per
    // block with cost (the (key, cost) pairs, the stable sort's buffer, the
    // keys and prefix sums of the curve), the cut keys.
    m.per_block_every_rank = 0;
    m.box_blocks = box_blocks;
    m.block_bytes = (sizeof(int) + sizeof(char)) * box_blocks + 8.0 * (P + 1);
    m.every_rank = m.block_bytes + (6.0 + 16.0) * owned + copy * halo;
    m.curve_sort = 8.0 * B + 48.0 * nonempty + 8.0 * (P + 1);
    m.metis_graph = m.overlap_matrix = 0;
  }
  m.root = m.every_rank + std::max({m.metis_graph, m.curve_sort, m.overlap_matrix + 2 * sizeof(int) * B});
  return m;
}

template class BlockParts<2>;
template class BlockParts<3>;
template HaloCount count_halo<2>(const BlockParts<2>&, const std::vector<int>&, const std::vector<float>&,
                                 int, int);
template HaloCount count_halo<3>(const BlockParts<3>&, const std::vector<int>&, const std::vector<float>&,
                                 int, int);
template MemoryAccount memory_account<2>(const BlockGrid&, int, double, double, Partitioner, double, double);
template MemoryAccount memory_account<3>(const BlockGrid&, int, double, double, Partitioner, double, double);

}  // namespace sph::mpi
