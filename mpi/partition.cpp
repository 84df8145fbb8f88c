#include "mpi/partition.hpp"

#include <metis.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

namespace sph::mpi {

namespace {
std::int64_t linear(const BlockGrid& g, const std::vector<std::int64_t>& c) {
  std::int64_t k = 0;
  for (std::size_t d = 0; d < g.dims.size(); ++d) k = k * g.dims[d] + c[d];
  return k;
}
std::vector<std::int64_t> coords(const BlockGrid& g, std::int64_t k) {
  std::vector<std::int64_t> c(g.dims.size());
  for (std::size_t d = g.dims.size(); d-- > 0;) {
    c[d] = k % g.dims[d];
    k /= g.dims[d];
  }
  return c;
}
}  // namespace

std::optional<std::vector<int>> partition_blocks(const BlockGrid& grid, const std::vector<double>& cost,
                                                 int nparts, std::string* why) {
  const std::int64_t n = grid.count();
  if (nparts <= 1) return std::vector<int>(static_cast<std::size_t>(n), 0);
  if (n < nparts) {
    if (why) *why = "fewer blocks than ranks";
    return std::nullopt;
  }
  // METIS's idx_t may be 32-bit: the vertex count, the adjacency length
  // (at most 2 * dim per block) and the weight sum must fit, checked here
  // before anything is built.
  constexpr auto idx_max = static_cast<double>(std::numeric_limits<idx_t>::max());
  if (static_cast<double>(n) * (2.0 * static_cast<double>(grid.dims.size()) + 1.0) > idx_max) {
    if (why)
      *why = std::to_string(n) + " blocks (with their adjacency) exceed METIS's idx_t (" +
             std::to_string(sizeof(idx_t) * 8) + "-bit); use larger blocks (decomposition.block_cells)";
    return std::nullopt;
  }
  // Integer weights: the largest block weighs up to ~1e6, and the total (a
  // 32-bit idx_t in Debian's METIS) stays below ~1e9 with the +1 per block.
  const double cmax = *std::max_element(cost.begin(), cost.end());
  const double total = std::accumulate(cost.begin(), cost.end(), 0.0);
  double scale = cmax > 0 ? 1e6 / cmax : 1.0;
  if (total > 0) scale = std::min(scale, 1e9 / total);
  std::vector<idx_t> vwgt(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k)
    vwgt[static_cast<std::size_t>(k)] =
        static_cast<idx_t>(std::llround(cost[static_cast<std::size_t>(k)] * scale)) + 1;
  // The weights sum to at most 1e9 + n by the scaling above; checked anyway.
  double wsum = 0;
  for (const idx_t w : vwgt) wsum += static_cast<double>(w);
  if (wsum > idx_max) {
    if (why) *why = "vertex weight sum " + std::to_string(wsum) + " exceeds METIS's idx_t";
    return std::nullopt;
  }
  std::vector<idx_t> xadj{0}, adj, adjw;
  for (std::int64_t k = 0; k < n; ++k) {
    const auto c = coords(grid, k);
    std::vector<std::int64_t> seen;
    for (std::size_t d = 0; d < grid.dims.size(); ++d) {
      for (int s : {-1, 1}) {
        auto cc = c;
        cc[d] += s;
        if (cc[d] < 0 || cc[d] >= grid.dims[d]) {
          if (!grid.periodic[d]) continue;
          cc[d] = (cc[d] + grid.dims[d]) % grid.dims[d];
        }
        const std::int64_t kk = linear(grid, cc);
        if (kk == k || std::find(seen.begin(), seen.end(), kk) != seen.end()) continue;
        seen.push_back(kk);
        adj.push_back(static_cast<idx_t>(kk));
        adjw.push_back(std::min(vwgt[static_cast<std::size_t>(k)], vwgt[static_cast<std::size_t>(kk)]));
      }
    }
    xadj.push_back(static_cast<idx_t>(adj.size()));
  }
  idx_t nvtxs = static_cast<idx_t>(n), ncon = 1, np = nparts, objval = 0;
  std::vector<idx_t> part(static_cast<std::size_t>(n), 0);
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 1;  // deterministic
  options[METIS_OPTION_CONTIG] = 0;
  options[METIS_OPTION_UFACTOR] = 10;  // 1% imbalance tolerance on weights
  const int status = METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adj.data(), vwgt.data(), nullptr,
                                         adjw.empty() ? nullptr : adjw.data(), &np, nullptr, nullptr, options,
                                         &objval, part.data());
  if (status != METIS_OK) {
    if (why) *why = "METIS_PartGraphKway returned " + std::to_string(status);
    return std::nullopt;
  }
  std::vector<int> map(part.begin(), part.end());
  std::vector<double> pc(static_cast<std::size_t>(nparts), 0.0);
  for (std::int64_t k = 0; k < n; ++k)
    pc[static_cast<std::size_t>(map[static_cast<std::size_t>(k)])] += cost[static_cast<std::size_t>(k)];
  for (int p = 0; p < nparts; ++p)
    if (!(pc[static_cast<std::size_t>(p)] > 0)) {
      if (why) *why = "METIS left part " + std::to_string(p) + " without particles";
      return std::nullopt;
    }
  return map;
}

std::vector<int> slab_partition(const BlockGrid& grid, const std::vector<double>& cost, int nparts) {
  const std::int64_t n = grid.count();
  const std::int64_t nx = grid.dims[0];
  const std::int64_t per = n / nx;  // blocks per slab column (axis 0 slowest)
  std::vector<double> col(static_cast<std::size_t>(nx), 0.0);
  for (std::int64_t k = 0; k < n; ++k)
    col[static_cast<std::size_t>(k / per)] += cost[static_cast<std::size_t>(k)];
  const double total = std::accumulate(col.begin(), col.end(), 0.0);
  std::vector<int> colpart(static_cast<std::size_t>(nx));
  double acc = 0;
  for (std::int64_t i = 0; i < nx; ++i) {
    const double mid = acc + 0.5 * col[static_cast<std::size_t>(i)];
    int p = total > 0 ? static_cast<int>(mid / total * nparts) : static_cast<int>(i * nparts / nx);
    colpart[static_cast<std::size_t>(i)] = std::clamp(p, 0, nparts - 1);
    acc += col[static_cast<std::size_t>(i)];
  }
  std::vector<int> map(static_cast<std::size_t>(n));
  for (std::int64_t k = 0; k < n; ++k)
    map[static_cast<std::size_t>(k)] = colpart[static_cast<std::size_t>(k / per)];
  return map;
}

std::vector<int> relabel_to_overlap(const std::vector<int>& old, const std::vector<int>& fresh,
                                    const std::vector<double>& cost, int nparts) {
  const auto P = static_cast<std::size_t>(nparts);
  std::vector<double> ov(P * P, 0.0);
  for (std::size_t k = 0; k < fresh.size(); ++k)
    ov[static_cast<std::size_t>(fresh[k]) * P + static_cast<std::size_t>(old[k])] += cost[k] + 1e-9;
  std::vector<std::tuple<double, int, int>> pairs;
  for (std::size_t a = 0; a < P; ++a)
    for (std::size_t b = 0; b < P; ++b)
      if (ov[a * P + b] > 0) pairs.emplace_back(-ov[a * P + b], static_cast<int>(a), static_cast<int>(b));
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> to(P, -1), used(P, 0);
  for (const auto& [w, a, b] : pairs) {
    if (to[static_cast<std::size_t>(a)] >= 0 || used[static_cast<std::size_t>(b)]) continue;
    to[static_cast<std::size_t>(a)] = b;
    used[static_cast<std::size_t>(b)] = 1;
  }
  int nextfree = 0;
  for (std::size_t a = 0; a < P; ++a) {
    if (to[a] >= 0) continue;
    while (used[static_cast<std::size_t>(nextfree)]) ++nextfree;
    to[a] = nextfree;
    used[static_cast<std::size_t>(nextfree)] = 1;
  }
  // The greedy matching is not optimal: keep the labels as METIS gave them
  // when that overlaps the old map more (measured on a slab map: 1393
  // particles moved unrelabelled against 1923 relabelled).
  double greedy = 0, identity = 0;
  for (std::size_t a = 0; a < P; ++a) {
    greedy += ov[a * P + static_cast<std::size_t>(to[a])];
    identity += ov[a * P + a];
  }
  if (identity > greedy) return fresh;
  std::vector<int> r(fresh.size());
  for (std::size_t k = 0; k < fresh.size(); ++k) r[k] = to[static_cast<std::size_t>(fresh[k])];
  return r;
}

std::vector<int> first_map(const BlockGrid& grid, const std::vector<double>& cost, int nparts, bool metis,
                           std::string* why) {
  auto m = metis ? partition_blocks(grid, cost, nparts, why) : std::nullopt;
  return m ? *m : slab_partition(grid, cost, nparts);
}

std::optional<std::vector<int>> rebalanced_map(const BlockGrid& grid, const std::vector<int>& old,
                                               const std::vector<double>& cost, int nparts, bool metis,
                                               std::string* why) {
  auto fresh = metis ? partition_blocks(grid, cost, nparts, why) : std::nullopt;
  if (!fresh) return std::nullopt;
  auto map = relabel_to_overlap(old, *fresh, cost, nparts);
  if (!(map_imbalance(map, cost, nparts) < map_imbalance(old, cost, nparts))) return std::nullopt;
  return map;
}

double map_imbalance(const std::vector<int>& map, const std::vector<double>& cost, int nparts) {
  std::vector<double> pc(static_cast<std::size_t>(nparts), 0.0);
  for (std::size_t k = 0; k < map.size(); ++k) pc[static_cast<std::size_t>(map[k])] += cost[k];
  const double total = std::accumulate(pc.begin(), pc.end(), 0.0);
  if (!(total > 0)) return 1.0;
  return *std::max_element(pc.begin(), pc.end()) / (total / nparts);
}

}  // namespace sph::mpi
