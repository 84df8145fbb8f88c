#include "mpi/sfc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

namespace sph::mpi {

HilbertCurve::HilbertCurve(const BlockGrid& grid) : dims_(grid.dims) {
  if (dims_.size() != 2 && dims_.size() != 3)
    throw std::invalid_argument("HilbertCurve: 2 or 3 axes, " + std::to_string(dims_.size()) + " given");
  const std::int64_t top = *std::max_element(dims_.begin(), dims_.end());
  while ((std::int64_t{1} << bits_) < top) ++bits_;
  if (static_cast<unsigned>(dims_.size()) * bits_ > 63)
    throw std::invalid_argument("HilbertCurve: " + std::to_string(top) +
                                " blocks along an axis need more than " + "63-bit keys");
}

std::uint64_t HilbertCurve::key(const std::int64_t* coords) const {
  const auto n = dims_.size();
  std::array<std::uint64_t, 3> X{};
  for (std::size_t i = 0; i < n; ++i) X[i] = static_cast<std::uint64_t>(coords[i]);
  // Skilling's AxestoTranspose: inverse undo, then Gray encode.
  const std::uint64_t M = std::uint64_t{1} << (bits_ - 1);
  for (std::uint64_t Q = M; Q > 1; Q >>= 1) {
    const std::uint64_t P = Q - 1;
    for (std::size_t i = 0; i < n; ++i) {
      if (X[i] & Q) {
        X[0] ^= P;
      } else {
        const std::uint64_t t = (X[0] ^ X[i]) & P;
        X[0] ^= t;
        X[i] ^= t;
      }
    }
  }
  for (std::size_t i = 1; i < n; ++i) X[i] ^= X[i - 1];
  std::uint64_t t = 0;
  for (std::uint64_t Q = M; Q > 1; Q >>= 1)
    if (X[n - 1] & Q) t ^= Q - 1;
  for (std::size_t i = 0; i < n; ++i) X[i] ^= t;
  // The transpose's bits interleaved, most significant first.
  std::uint64_t k = 0;
  for (int b = static_cast<int>(bits_) - 1; b >= 0; --b)
    for (std::size_t i = 0; i < n; ++i) k = (k << 1) | ((X[i] >> b) & 1);
  return k;
}

std::uint64_t HilbertCurve::key_of_block(std::int64_t k) const {
  std::array<std::int64_t, 3> c{};
  for (std::size_t d = dims_.size(); d-- > 0;) {
    c[d] = k % dims_[d];
    k /= dims_[d];
  }
  return key(c.data());
}

CurveLoad curve_load(const HilbertCurve& curve, const std::vector<double>& cost) {
  std::vector<std::pair<std::uint64_t, double>> kc;
  for (std::size_t k = 0; k < cost.size(); ++k)
    if (cost[k] > 0) kc.emplace_back(curve.key_of_block(static_cast<std::int64_t>(k)), cost[k]);
  return curve_load(std::move(kc), curve.end());
}

CurveLoad curve_load(std::vector<std::pair<std::uint64_t, double>> kc, std::uint64_t end) {
  // By key, a key's pairs in their given order (stable): the same sum on any machine.
  std::stable_sort(kc.begin(), kc.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  CurveLoad l;
  l.end = end;
  l.key.reserve(kc.size());
  l.prefix.reserve(kc.size() + 1);
  for (std::size_t i = 0; i < kc.size();) {
    double c = 0;
    std::size_t j = i;
    for (; j < kc.size() && kc[j].first == kc[i].first; ++j) c += kc[j].second;
    if (c > 0) {
      l.key.push_back(kc[i].first);
      l.prefix.push_back(l.prefix.back() + c);
      l.max_block = std::max(l.max_block, c);
    }
    i = j;
  }
  return l;
}

namespace {
/// Boundary index i (the blocks before it: [0, i)) as a cut key.
std::uint64_t key_at(const CurveLoad& l, std::size_t i) { return i < l.key.size() ? l.key[i] : l.end; }

/// The boundary index of a cut key: the blocks with smaller keys.
std::size_t index_of(const CurveLoad& l, std::uint64_t cut) {
  return static_cast<std::size_t>(std::lower_bound(l.key.begin(), l.key.end(), cut) - l.key.begin());
}

CutKeys keys_of(const CurveLoad& l, const std::vector<std::size_t>& at) {
  CutKeys c(at.size());
  for (std::size_t p = 0; p < at.size(); ++p) c[p] = key_at(l, at[p]);
  c.front() = 0;
  c.back() = l.end;
  return c;
}
}  // namespace

CutKeys equal_cost_cuts(const CurveLoad& l, int nparts) {
  const auto P = static_cast<std::size_t>(nparts);
  const std::size_t n = l.key.size();
  std::vector<std::size_t> at(P + 1, 0);
  at[P] = n;
  for (std::size_t p = 1; p < P; ++p) {
    const double target = l.total() * static_cast<double>(p) / static_cast<double>(nparts);
    std::size_t i = static_cast<std::size_t>(std::lower_bound(l.prefix.begin(), l.prefix.end(), target) -
                                             l.prefix.begin());
    i = std::min(i, n);
    if (i > 0 && target - l.prefix[i - 1] <= l.prefix[i] - target) --i;  // the closer boundary
    at[p] = std::max(i, at[p - 1]);
  }
  return keys_of(l, at);
}

namespace {
/// A convex piecewise-linear function of one variable by its breakpoints
/// ("slope trick"): each breakpoint left of the minimum lowers the slope by
/// its count, each right of it raises it; `shift` adds to every breakpoint
/// of its side.
struct Side {
  std::vector<std::pair<double, double>> heap;  ///< (position - shift, count)
  double shift = 0;
  bool max_heap = true;
  bool before(const std::pair<double, double>& a, const std::pair<double, double>& b) const {
    return max_heap ? a.first < b.first : a.first > b.first;
  }
  void push(double x, double count) {
    heap.emplace_back(x - shift, count);
    std::push_heap(heap.begin(), heap.end(), [this](const auto& a, const auto& b) { return before(a, b); });
  }
  double top() const { return heap.front().first + shift; }
  /// Takes one unit of slope off the top breakpoint; returns its position.
  double pop_unit() {
    const double x = top();
    if (--heap.front().second <= 0) {
      std::pop_heap(heap.begin(), heap.end(), [this](const auto& a, const auto& b) { return before(a, b); });
      heap.pop_back();
    }
    return x;
  }
};
}  // namespace

CutKeys shifted_cuts(const CurveLoad& l, const CutKeys& old, double tolerance, int nparts) {
  const auto P = static_cast<std::size_t>(nparts);
  const double T = l.total();
  // The bound less half the largest block, so that few ranges pass the
  // bound once the cuts are rounded to the nearest block boundary.
  const double mean = T / static_cast<double>(nparts);
  const double U = std::max(mean, (1 + tolerance) * mean - 0.5 * l.max_block);
  // The old cuts as costs before them (in the new costs): F[p].
  std::vector<double> F(P + 1);
  for (std::size_t p = 0; p <= P; ++p) F[p] = l.prefix[index_of(l, old[p])];
  // The new cuts' costs G minimise sum_p |G[p] - F[p]| (the cost that changes
  // rank, while cuts move less than a range) with 0 <= G[p + 1] - G[p] <= U,
  // G[0] = 0, G[P] = T: d_p(x), the least sum up to cut p with G[p] = x, is
  // convex; d_{p+1}(y) = min over x in [y - U, y] of d_p(x) + |y - F[p+1]|
  // shifts d_p's right side by U and adds the kink at F[p+1]. The cuts are
  // recovered backwards from G[P] = T, each the minimiser of d_p clamped to
  // the window the next cut allows. The excess of a range goes both ways
  // along the curve, to the nearest ranges with room.
  Side left{{}, 0, true}, right{{}, 0, false};
  const double wall = static_cast<double>(P) + 2;  // steeper than any sum of |.|: G[0] = 0
  left.push(0, wall);
  right.push(0, wall);
  std::vector<double> argmin(P + 1, 0.0);
  for (std::size_t p = 1; p < P; ++p) {
    right.shift += U;
    const double c = F[p];
    left.push(c, 1);  // (x - c)^+
    right.push(left.pop_unit(), 1);
    right.push(c, 1);  // (c - x)^+
    left.push(right.pop_unit(), 1);
    argmin[p] = std::clamp(c, left.top(), right.top());
  }
  std::vector<double> G(P + 1, T);
  G[0] = 0;
  for (std::size_t p = P - 1; p >= 1; --p) G[p] = std::clamp(argmin[p], G[p + 1] - U, G[p + 1]);
  // Each cut at the block boundary nearest its cost.
  std::vector<std::size_t> at(P + 1, 0);
  at[P] = l.key.size();
  for (std::size_t p = 1; p < P; ++p) {
    auto i =
        static_cast<std::size_t>(std::lower_bound(l.prefix.begin(), l.prefix.end(), G[p]) - l.prefix.begin());
    i = std::min(i, l.key.size());
    if (i > 0 && G[p] - l.prefix[i - 1] <= l.prefix[i] - G[p]) --i;
    at[p] = std::max(i, at[p - 1]);
  }
  // The rounding repaired: from the first range on, each ending where its
  // cost would pass the bound (or before); then from the last range on,
  // each starting where the cost to its end would (or after).
  const double bound = (1 + tolerance) * mean;
  for (std::size_t p = 1; p < P; ++p) {
    const double limit = l.prefix[at[p - 1]] + bound;
    const auto j = static_cast<std::size_t>(std::upper_bound(l.prefix.begin(), l.prefix.end(), limit) -
                                            l.prefix.begin()) -
                   1;
    at[p] = std::max(at[p - 1], std::min(at[p], j));
  }
  for (std::size_t p = P - 1; p >= 1; --p) {
    const double limit = l.prefix[at[p + 1]] - bound;
    const auto j = static_cast<std::size_t>(std::lower_bound(l.prefix.begin(), l.prefix.end(), limit) -
                                            l.prefix.begin());
    at[p] = std::min(at[p + 1], std::max(at[p], j));
  }
  return keys_of(l, at);
}

double cuts_imbalance(const CurveLoad& l, const CutKeys& cuts) {
  if (!(l.total() > 0)) return 1.0;
  const std::size_t P = cuts.size() - 1;
  double top = 0;
  for (std::size_t p = 0; p < P; ++p)
    top = std::max(top, l.prefix[index_of(l, cuts[p + 1])] - l.prefix[index_of(l, cuts[p])]);
  return top / (l.total() / static_cast<double>(P));
}

std::vector<int> map_of_cuts(const HilbertCurve& curve, const BlockGrid& grid, const CutKeys& cuts) {
  std::vector<int> map(static_cast<std::size_t>(grid.count()));
  fill_map_of_cuts(curve, cuts, map);
  return map;
}

void fill_map_of_cuts(const HilbertCurve& curve, const CutKeys& cuts, std::vector<int>& map) {
  const auto n = static_cast<std::int64_t>(map.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < n; ++k)
    map[static_cast<std::size_t>(k)] = owner_of_key(cuts, curve.key_of_block(k));
}

CutKeys first_cuts(const BlockGrid& grid, const std::vector<double>& cost, int nparts) {
  return equal_cost_cuts(curve_load(HilbertCurve(grid), cost), nparts);
}

std::optional<CutKeys> rebalanced_cuts(const BlockGrid& grid, const CutKeys& old,
                                       const std::vector<double>& cost, int nparts, double trigger) {
  return rebalanced_cuts(curve_load(HilbertCurve(grid), cost), old, nparts, trigger);
}

std::optional<CutKeys> rebalanced_cuts(const CurveLoad& l, const CutKeys& old, int nparts, double trigger) {
  const double tolerance = std::max(0.0, 0.8 * (trigger - 1));
  CutKeys best = shifted_cuts(l, old, tolerance, nparts);
  double imb = cuts_imbalance(l, best);
  const double mean = l.total() / static_cast<double>(nparts);
  if (mean > 0 && imb > 1 + tolerance + l.max_block / mean) {
    CutKeys eq = equal_cost_cuts(l, nparts);
    if (const double e = cuts_imbalance(l, eq); e < imb) best = std::move(eq), imb = e;
  }
  if (!(imb < cuts_imbalance(l, old))) return std::nullopt;
  return best;
}

CutKeys all_on_rank0(const BlockGrid& grid, int nparts) {
  CutKeys c(static_cast<std::size_t>(nparts) + 1, HilbertCurve(grid).end());
  c[0] = 0;
  return c;
}

namespace {
/// Per part, the lowest and highest block coordinate per axis of the blocks
/// `part_of` gives it (lo > hi: none), padded and clipped into boxes.
template <class PartOf>
std::vector<BlockBox> padded_boxes(const BlockGrid& grid, int nparts, int pad, PartOf&& part_of) {
  const std::size_t D = grid.dims.size();
  std::vector<std::int64_t> lo(static_cast<std::size_t>(nparts) * D, INT64_MAX), hi(lo.size(), -1);
  std::vector<std::int64_t> c(D, 0);
  const std::int64_t count = grid.count();
  for (std::int64_t k = 0; k < count; ++k) {
    const int p = part_of(k, c.data());
    if (p >= 0) {
      for (std::size_t d = 0; d < D; ++d) {
        auto& l = lo[static_cast<std::size_t>(p) * D + d];
        auto& h = hi[static_cast<std::size_t>(p) * D + d];
        l = std::min(l, c[d]);
        h = std::max(h, c[d]);
      }
    }
    for (std::size_t d = D; d-- > 0;) {  // the next block's coordinates (row-major)
      if (++c[d] < grid.dims[d]) break;
      c[d] = 0;
    }
  }
  std::vector<BlockBox> boxes(static_cast<std::size_t>(nparts));
  for (std::size_t p = 0; p < boxes.size(); ++p) {
    if (hi[p * D] < 0) continue;  // no block
    for (std::size_t d = 0; d < D; ++d) {
      const std::int64_t a = std::max<std::int64_t>(0, lo[p * D + d] - pad);
      const std::int64_t b = std::min<std::int64_t>(grid.dims[d] - 1, hi[p * D + d] + pad);
      boxes[p].lo.push_back(a);
      boxes[p].n.push_back(b - a + 1);
    }
  }
  return boxes;
}
}  // namespace

BlockBox own_box(const HilbertCurve& curve, const BlockGrid& grid, const CutKeys& cuts, int part, int pad) {
  const auto a = cuts[static_cast<std::size_t>(part)], b = cuts[static_cast<std::size_t>(part) + 1];
  return padded_boxes(grid, 1, pad, [&](std::int64_t, const std::int64_t* c) {
    const auto key = curve.key(c);
    return key >= a && key < b ? 0 : -1;
  })[0];
}

std::vector<std::int64_t> own_box_cells(const BlockGrid& grid, const std::vector<int>& map, int nparts,
                                        int pad) {
  const auto boxes = padded_boxes(grid, nparts, pad, [&](std::int64_t k, const std::int64_t*) {
    return map[static_cast<std::size_t>(k)];
  });
  std::vector<std::int64_t> cells;
  for (const auto& b : boxes) cells.push_back(b.cells());
  return cells;
}

}  // namespace sph::mpi
