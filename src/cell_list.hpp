// Cell-linked list on a global grid for the gather-style pair loops.
//
// Cells are boxes of side `cell_size` on a grid anchored at a global origin,
// so a particle's cell does not depend on the decomposition. Entries are
// sorted by (cell, id); a query visits the cells that meet a ball, axis by
// axis, and reads each row of cells along the last axis as one contiguous
// range of entries, rows in lexicographic order. Every particle therefore
// sees its neighbours in (cell, id) order on any number of ranks and threads,
// and its sums are bitwise equal, whatever the query radius.
//
// The cell size is free (it sets only how tight the candidate set is: small
// cells, more rows per query). Exactness with mixed smoothing lengths comes
// from the query radius: a neighbour j of i has r_ij < h_i + h_j, and h_j is
// bounded by h_bound(x_i), the largest h in a box of "coarse" cells around
// x_i that holds every entry within 2 h_max of x_i (src: build_h_bound). A
// daughter among daughters then searches 2 h_d, not h_d + h_max.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "src/vec.hpp"

namespace sph {

template <int Dim>
class CellList {
 public:
  using V = Vec<Dim>;
  /// Largest |cell coordinate| accepted (2^40 cells per axis).
  static constexpr double kMaxCoord = 0x1p40;

  /// The cell size the runner uses: f max(h_min, h_max / 4), f = 1 for one
  /// smoothing length (a query of 2 h then spans 5 x 5 cells: 2.0 candidates
  /// per neighbour, measured in tests/test_cell_list.cpp), 3/4 where h_max
  /// <= 2 h_min (one level of daughters beside their parents), 1/2 for
  /// larger jumps (a level-0 particle beside level-3 daughters tests 2.3
  /// candidates per neighbour; 2.9 with f = 1, 2.6 with 3/4). The floor
  /// h_max / 4 bounds the number of cells when a few small particles sit in
  /// a large coarse domain. A hair (1e-6) above, so that R / s = 2 h / s is
  /// not an integer: the rounding slack of a stencil would add a row. The
  /// paper's dynamic dam break (h/dx 1, alpha 0.5) ran in 9.3 s with f = 3/4,
  /// 9.4 s with 1 and 10.5 s with 1/2; the unrefined 230,400-particle dam
  /// break at the same speed within 3 % for f = 1, 2/3 and 1/2.
  /// In 3D every factor is halved: a 5^3 stencil of cells of h tests 3.1
  /// candidates per neighbour, cells of h/2 2.0 (test_cell_list; the 3D
  /// mixed-level sizes are not tuned yet: the runner is 2D).
  static double default_cell_size(double h_min, double h_max) {
    const double f = (Dim == 3 ? 0.5 : 1.0) * (h_min == h_max ? 1.0 : (h_max <= 2 * h_min ? 0.75 : 0.5));
    return f * std::max(h_min, 0.25 * h_max) * (1 + 1e-6);
  }

  /// Sorts the entries [0, n) of x (with their ids and smoothing lengths h)
  /// into cells of side cell_size.
  void build(const std::vector<V>& x, const std::vector<std::uint64_t>& id, const std::vector<double>& h,
             std::size_t n, const V& origin, double cell_size) {
    if (!(cell_size > 0) || !std::isfinite(cell_size))
      throw std::invalid_argument("CellList::build: cell_size must be > 0 and finite");
    size_ = cell_size;
    inv_ = 1.0 / cell_size;
    origin_ = origin;
    h_max_ = 0;
    const double hmin = scan(x, id, h, n, origin);
    std::uint64_t ncells = 1;
    for (int d = 0; d < Dim; ++d) {
      if (n == 0) {
        lo_[d] = 0;
        hi_[d] = 0;
      }
      ext_[d] = hi_[d] - lo_[d] + 1;
      if (static_cast<double>(ncells) * static_cast<double>(ext_[d]) > 0x1p62)
        throw std::domain_error("CellList::build: the entries span more than 2^62 cells");
      ncells *= static_cast<std::uint64_t>(ext_[d]);
    }
    order_.resize(n);
    // Dense (a start per cell: 4 B per cell, 32-bit cell keys) unless the
    // grid has more than 32 cells per entry (or 2^32 cells): then sorted
    // 64-bit keys and bisection per row (slower: the paper's dynamic dam
    // break at h/dx 1 took 2.1x as long with the bound at 4 cells per entry).
    dense_ = ncells <= 32 * n + 4096 && ncells < (std::uint64_t{1} << 32);
    if (dense_)
      sort_dense(x, id, n, ncells);
    else
      sort_sparse(x, id, n);
    build_h_bound(x, n > 0 ? hmin : 0.0, h, n);
  }

  /// Entries in (cell, id) order: order()[k] is an index into the input arrays.
  const std::vector<std::uint32_t>& order() const { return order_; }

  /// Hands the order's storage to f(order) as the list of the entries below
  /// n, in (cell, id) order (the caller's scratch: f may change it), then
  /// empties the list: it must be built again before the next query. One
  /// buffer serves both (Runner::sort_owned).
  template <class F>
  void consume_order(std::size_t n, F&& f) {
    std::size_t w = 0;
    for (const std::uint32_t i : order_)
      if (i < n) order_[w++] = i;
    order_.resize(w);
    f(order_);
    order_.clear();
    lo_ = IVec<Dim>::Zero();
    hi_ = IVec<Dim>::Constant(-1);  // no cell: every query finds nothing
  }

  /// Largest smoothing length of the entries.
  double h_max() const { return h_max_; }
  double cell_size() const { return size_; }

  /// An upper bound of h_j over every entry j closer than 2 h_max to x.
  [[gnu::always_inline]] double h_bound(const V& x) const {
    if (hbound_.size() == 1) return hbound_[0];  // one h everywhere, or far-flung entries
    std::uint64_t q = 0;
    for (int d = 0; d < Dim; ++d) {
      const double f = std::floor((x[d] - origin_[d]) * inv_);
      const double rel = std::clamp(f - static_cast<double>(lo_[d]), 0.0, static_cast<double>(ext_[d] - 1));
      const auto c = static_cast<std::int64_t>(rel) / coarse_;
      q = q * static_cast<std::uint64_t>(cext_[d]) + static_cast<std::uint64_t>(c);
    }
    return hbound_[q];
  }

  /// Calls f(begin, end) for ranges of order() that hold every entry closer
  /// than R to x (and some farther), in ascending order, each entry once.
  template <class F>
  void for_each_range(const V& x, double R, F&& f) const {
    if (order_.empty() || !(R > 0)) return;
    // Inflated by a relative 1e-12 (and by a cell's rounding): the caller's
    // test r^2 < R^2 decides, a range a hair too wide costs nothing.
    const double r2 = R * R * (1.0 + 1e-12);
    IVec<Dim> c;
    rows<0>(x, r2, c, f);
  }

  /// A range [b, e) of order() positions.
  struct Range {
    std::uint32_t b, e;
  };
  /// The ranges of for_each_range, into out (cleared first).
  void ranges(const V& x, double R, std::vector<Range>& out) const {
    out.clear();
    for_each_range(x, R, [&](std::uint32_t b, std::uint32_t e) { out.push_back({b, e}); });
  }

  /// The rows of the cells within distance R of the box of a cell (the gap
  /// to a cell at offset o along an axis is (|o| - 1) s): the offsets of the
  /// rows (axes 0 .. Dim-2) and the half-width of each along the last axis.
  /// Independent of the cell: computed once per distinct R (few, one per
  /// pair of levels), applied to a cell by ranges_of. The pair loop's way:
  /// one stencil, one ranges_of per cell for all its particles.
  struct Stencil {
    double R = -1;
    double cell = 0;                 ///< the cell size it was made for
    std::vector<IVec<Dim>> row;      ///< offset of the row (last component 0)
    std::vector<std::int64_t> half;  ///< cells on each side along the last axis
  };
  void make_stencil(double R, Stencil& st) const {
    st.R = R;
    st.cell = size_;
    st.row.clear();
    st.half.clear();
    if (!(R > 0)) return;
    IVec<Dim> off = IVec<Dim>::Zero();
    stencil_rows<0>(R * R * (1.0 + 1e-12), off, st);
  }
  /// The ranges of order() holding every entry closer than st.R to any
  /// point of cell c, rows in ascending order, into out (capacity >=
  /// st.row.size()). Returns their number.
  [[gnu::always_inline]] int ranges_of(const IVec<Dim>& c, const Stencil& st, Range* out) const {
    int n = 0;
    const std::size_t rows = st.row.size();
    for (std::size_t r = 0; r < rows; ++r) {
      IVec<Dim> cc = c + st.row[r];
      bool inside = true;
      for (int d = 0; d + 1 < Dim; ++d) inside = inside && cc[d] >= lo_[d] && cc[d] <= hi_[d];
      if (!inside) continue;
      const std::int64_t a = std::max(lo_[Dim - 1], c[Dim - 1] - st.half[r]);
      const std::int64_t b = std::min(hi_[Dim - 1], c[Dim - 1] + st.half[r]);
      if (a > b) continue;
      cc[Dim - 1] = a;
      const Range rg = row_range(cc, b - a);
      if (rg.e > rg.b) out[n++] = rg;
    }
    return n;
  }

  /// Calls f(j) for every candidate neighbour entry j of entry i (all j with
  /// |x_i - x_j| < h_i + h_j, and some more), in (cell, id) order: the
  /// candidates the pair loop tests (its cell stencil of R = h_i + h_bound).
  template <class F>
  void for_each_candidate(const std::vector<V>& x, const std::vector<double>& h, std::size_t i, F&& f) const {
    Stencil st;
    make_stencil(h[i] + h_bound(x[i]), st);
    std::vector<Range> r(st.row.size());
    const int n = ranges_of(cell_of(x[i]), st, r.data());
    for (int q = 0; q < n; ++q)
      for (std::uint32_t k = r[static_cast<std::size_t>(q)].b; k < r[static_cast<std::size_t>(q)].e; ++k)
        f(order_[k]);
  }

  /// The cell of a position (the one build() gives an entry there).
  IVec<Dim> cell_of(const V& x) const {
    IVec<Dim> c;
    for (int d = 0; d < Dim; ++d) c[d] = static_cast<std::int64_t>(std::floor((x[d] - origin_[d]) * inv_));
    return c;
  }
  std::size_t size() const { return order_.size(); }
  bool dense() const { return dense_; }

 private:
  /// build(), first pass: the cell coordinates' bounding box (lo_, hi_)
  /// and h_max_, threaded; the first bad entry (non-positive h, a
  /// coordinate off the grid) is reported after. Returns the smallest h.
  double scan(const std::vector<V>& x, const std::vector<std::uint64_t>& id, const std::vector<double>& h,
              std::size_t n, const V& origin) {
    for (int d = 0; d < Dim; ++d) {
      lo_[d] = std::numeric_limits<std::int64_t>::max();
      hi_[d] = std::numeric_limits<std::int64_t>::min();
    }
    const auto nn = static_cast<std::int64_t>(n);
    std::int64_t bad = nn;
    double hmax = 0, hmin = std::numeric_limits<double>::infinity();
#pragma omp parallel reduction(min : bad, hmin) reduction(max : hmax)
    {
      IVec<Dim> lo = IVec<Dim>::Constant(std::numeric_limits<std::int64_t>::max());
      IVec<Dim> hi = IVec<Dim>::Constant(std::numeric_limits<std::int64_t>::min());
#pragma omp for schedule(static) nowait
      for (std::int64_t i = 0; i < nn; ++i) {
        const auto u = static_cast<std::size_t>(i);
        bool ok = h[u] > 0 && std::isfinite(h[u]);
        hmax = std::max(hmax, ok ? h[u] : 0.0);
        hmin = std::min(hmin, ok ? h[u] : hmin);
        for (int d = 0; d < Dim; ++d) {
          // A float-to-integer cast of a non-finite or huge value is
          // undefined: refuse it (the runner's blow-up check stops a NaN
          // state before).
          const double f = std::floor((x[u][d] - origin[d]) * inv_);
          const bool on_grid = std::abs(f) < kMaxCoord;
          ok = ok && on_grid;
          const auto c = on_grid ? static_cast<std::int64_t>(f) : 0;
          lo[d] = std::min(lo[d], c);
          hi[d] = std::max(hi[d], c);
        }
        if (!ok) bad = std::min(bad, i);
      }
#pragma omp critical(cell_list_box)
      {
        lo_ = lo_.cwiseMin(lo);
        hi_ = hi_.cwiseMax(hi);
      }
    }
    h_max_ = hmax;
    if (bad < nn) {
      const auto i = static_cast<std::size_t>(bad);
      if (!(h[i] > 0) || !std::isfinite(h[i]))
        throw std::domain_error("CellList::build: entry " + std::to_string(i) + " (id " +
                                std::to_string(id[i]) + ") has smoothing length " + std::to_string(h[i]));
      int d = 0;
      while (d + 1 < Dim && std::abs(std::floor((x[i][d] - origin[d]) * inv_)) < kMaxCoord) ++d;
      throw std::domain_error("CellList::build: entry " + std::to_string(i) + " (id " +
                              std::to_string(id[i]) + ") has coordinate " + std::to_string(x[i][d]) +
                              " on axis " + std::to_string(d) + ", outside the cell grid");
    }
    return hmin;
  }

  /// build(), dense grid: counting sort by cell (a start per cell), then by
  /// id inside each cell.
  void sort_dense(const std::vector<V>& x, const std::vector<std::uint64_t>& id, std::size_t n,
                  std::uint64_t ncells) {
    const auto nn = static_cast<std::int64_t>(n);
    key_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < nn; ++i)
      key_[static_cast<std::size_t>(i)] =
          static_cast<std::uint32_t>(linear(cell_of(x[static_cast<std::size_t>(i)])));
    // Counting sort by cell (stable), then by id inside each cell.
    // start_[c + 1] counts, then ends; filling backwards (stable: entries
    // of a cell in input order) leaves start_[c] at the cell's beginning.
    start_.assign(ncells + 1, 0);
    for (std::size_t i = 0; i < n; ++i) ++start_[key_[i] + 1];
    for (std::uint64_t c = 0; c < ncells; ++c) start_[c + 1] += start_[c];
    for (std::size_t i = n; i-- > 0;) order_[--start_[key_[i] + 1]] = static_cast<std::uint32_t>(i);
    // Now start_[c + 1] is cell c's beginning: shift back by one.
    for (std::uint64_t c = 0; c < ncells; ++c) start_[c] = start_[c + 1];
    start_[ncells] = static_cast<std::uint32_t>(n);
    const auto nc = static_cast<std::int64_t>(ncells);
#pragma omp parallel for schedule(dynamic, 4096)
    for (std::int64_t c = 0; c < nc; ++c) {
      const auto cu = static_cast<std::size_t>(c);
      std::uint32_t* b = order_.data() + start_[cu];
      std::uint32_t* e = order_.data() + start_[cu + 1];
      if (e - b <= 1) continue;
      if (e - b > 32) {
        std::sort(b, e, [&](std::uint32_t a, std::uint32_t bb) { return id[a] < id[bb]; });
        continue;
      }
      // Insertion sort by id: a cell holds a few entries.
      for (std::uint32_t* p = b + 1; p < e; ++p) {
        const std::uint32_t v = *p;
        std::uint32_t* q = p;
        while (q > b && id[*(q - 1)] > id[v]) {
          *q = *(q - 1);
          --q;
        }
        *q = v;
      }
    }
  }

  /// build(), sparse grid: sort by (cell, id) and find rows by bisection.
  void sort_sparse(const std::vector<V>& x, const std::vector<std::uint64_t>& id, std::size_t n) {
    const auto nn = static_cast<std::int64_t>(n);
    std::vector<std::uint64_t>& key = sparse_key_;
    key.resize(n);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < nn; ++i)
      key[static_cast<std::size_t>(i)] = linear(cell_of(x[static_cast<std::size_t>(i)]));
    for (std::size_t i = 0; i < n; ++i) order_[i] = static_cast<std::uint32_t>(i);
    std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
      return key[a] != key[b] ? key[a] < key[b] : id[a] < id[b];
    });
    sorted_keys_.resize(n);
    for (std::size_t k = 0; k < n; ++k) sorted_keys_[k] = key[order_[k]];
  }

  /// The entries of the row of cells from `first` to `extra` cells further
  /// along the last axis (consecutive keys): one range of order(), found in
  /// start_ (dense) or by bisection of the sorted keys (sparse).
  Range row_range(const IVec<Dim>& first, std::int64_t extra) const {
    const std::uint64_t k0 = linear(first);
    const std::uint64_t k1 = k0 + static_cast<std::uint64_t>(extra);
    if (dense_) return {start_[k0], start_[k1 + 1]};
    const auto b = std::lower_bound(sorted_keys_.begin(), sorted_keys_.end(), k0);
    const auto e = std::upper_bound(b, sorted_keys_.end(), k1);
    return {static_cast<std::uint32_t>(b - sorted_keys_.begin()),
            static_cast<std::uint32_t>(e - sorted_keys_.begin())};
  }

  std::uint64_t linear(const IVec<Dim>& c) const {
    std::uint64_t k = 0;
    for (int d = 0; d < Dim; ++d)
      k = k * static_cast<std::uint64_t>(ext_[d]) + static_cast<std::uint64_t>(c[d] - lo_[d]);
    return k;
  }

  /// Cells of axis D that meet the ball (remaining squared radius r2 after
  /// the distances along axes < D), clipped to the grid.
  template <int D, class F>
  void rows(const V& x, double r2, IVec<Dim>& c, F& f) const {
    const double r = std::sqrt(r2);
    const double u = (x[D] - origin_[D]) * inv_;
    // 1e-9 of a cell of slack against the rounding of u (the entries' cells
    // were computed as floor((x_j - origin) / size), not from this sum).
    const double lo_f = std::floor(u - r * inv_ - 1e-9), hi_f = std::floor(u + r * inv_ + 1e-9);
    if (hi_f < static_cast<double>(lo_[D]) || lo_f > static_cast<double>(hi_[D])) return;
    const std::int64_t a = std::max(lo_[D], static_cast<std::int64_t>(std::max(lo_f, -kMaxCoord)));
    const std::int64_t b = std::min(hi_[D], static_cast<std::int64_t>(std::min(hi_f, kMaxCoord)));
    if constexpr (D == Dim - 1) {
      c[D] = a;
      const Range rg = row_range(c, b - a);
      if (rg.e > rg.b) f(rg.b, rg.e);
    } else {
      for (std::int64_t cd = a; cd <= b; ++cd) {
        // Distance from x to the slab of cell cd along this axis.
        const double s0 = origin_[D] + static_cast<double>(cd) * size_;
        const double dd = std::max({0.0, s0 - x[D], x[D] - (s0 + size_)}) * (1.0 - 1e-9);
        const double rem = r2 - dd * dd;
        if (rem < 0) continue;
        c[D] = cd;
        rows<D + 1>(x, rem, c, f);
      }
    }
  }

  template <int D>
  void stencil_rows(double r2, IVec<Dim>& off, Stencil& st) const {
    const double reach = std::sqrt(r2) * inv_ * (1.0 + 1e-9);
    const auto K = static_cast<std::int64_t>(std::min(std::ceil(reach), kMaxCoord));
    if constexpr (D == Dim - 1) {
      off[D] = 0;
      st.row.push_back(off);
      st.half.push_back(K);
    } else {
      for (std::int64_t o = -K; o <= K; ++o) {
        const double gap =
            static_cast<double>(std::max<std::int64_t>(0, std::abs(o) - 1)) * size_ * (1.0 - 1e-9);
        const double rem = r2 - gap * gap;
        if (rem <= 0) continue;
        off[D] = o;
        stencil_rows<D + 1>(rem, off, st);
      }
    }
  }

  /// Coarse cells of coarse_^Dim cells (side >= h_max): the largest h in
  /// each, dilated by reach_ coarse cells per axis (reach_ * side >= 2 h_max),
  /// so a bound covers at most 3 h_max beyond its own cell.
  void build_h_bound(const std::vector<V>& x, double h_min, const std::vector<double>& h, std::size_t n) {
    const double side = std::max(size_, h_max_);
    coarse_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(side * inv_ * (1 - 1e-12))));
    reach_ = std::max<std::int64_t>(
        1, static_cast<std::int64_t>(
               std::ceil(2.0 * h_max_ * inv_ / static_cast<double>(coarse_) * (1 + 1e-12))));
    std::uint64_t nc = 1;
    for (int d = 0; d < Dim; ++d) {
      cext_[d] = (ext_[d] - 1) / coarse_ + 1;
      nc *= static_cast<std::uint64_t>(cext_[d]);
    }
    if (h_min == h_max_ || (!dense_ && nc > 4 * n + 4096)) {
      // One smoothing length, or far-flung entries: the global h_max.
      for (int d = 0; d < Dim; ++d) cext_[d] = 1;
      coarse_ = std::numeric_limits<std::int64_t>::max();
      hbound_.assign(1, h_max_);
      return;
    }
    // Coarse cell of each entry (threaded), then the largest h per cell.
    const auto nn = static_cast<std::int64_t>(n);
    cq_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < nn; ++i) {
      const IVec<Dim> c = cell_of(x[static_cast<std::size_t>(i)]);
      std::uint64_t q = 0;
      for (int d = 0; d < Dim; ++d)
        q = q * static_cast<std::uint64_t>(cext_[d]) + static_cast<std::uint64_t>((c[d] - lo_[d]) / coarse_);
      cq_[static_cast<std::size_t>(i)] = q;
    }
    hbound_.assign(nc, 0.0);
    for (std::size_t i = 0; i < n; ++i) hbound_[cq_[i]] = std::max(hbound_[cq_[i]], h[i]);
    // Dilate axis by axis (max over -reach_..reach_): a box of coarse cells.
    // Axis d has stride s (product of the later axes' extents): lines of e
    // cells, each independent (threaded).
    std::uint64_t stride = 1;
    for (int d = Dim - 1; d >= 0; --d) {
      tmp_ = hbound_;
      const auto e = static_cast<std::int64_t>(cext_[d]);
      const auto lines = static_cast<std::int64_t>(nc / static_cast<std::uint64_t>(e));
#pragma omp parallel for schedule(static)
      for (std::int64_t l = 0; l < lines; ++l) {
        const auto o = static_cast<std::uint64_t>(l) / stride, in = static_cast<std::uint64_t>(l) % stride;
        const std::uint64_t base = o * stride * static_cast<std::uint64_t>(e) + in;
        for (std::int64_t c = 0; c < e; ++c) {
          double m = 0;
          const std::int64_t a = std::max<std::int64_t>(0, c - reach_), b = std::min(e - 1, c + reach_);
          for (std::int64_t t = a; t <= b; ++t)
            m = std::max(m, tmp_[base + static_cast<std::uint64_t>(t) * stride]);
          hbound_[base + static_cast<std::uint64_t>(c) * stride] = m;
        }
      }
      stride *= static_cast<std::uint64_t>(e);
    }
  }

  double size_ = 1, inv_ = 1, h_max_ = 0;
  V origin_ = V::Zero();
  IVec<Dim> lo_, hi_, ext_, cext_;
  std::int64_t coarse_ = 1, reach_ = 1;
  std::vector<std::uint32_t> key_;         ///< dense grid: cell key of each entry
  std::vector<std::uint64_t> sparse_key_;  ///< sparse grid: cell key of each entry
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> start_;
  std::vector<std::uint64_t> sorted_keys_;
  std::vector<double> hbound_, tmp_;
  std::vector<std::uint64_t> cq_;  ///< build_h_bound: coarse cell of each entry
  bool dense_ = true;
};

}  // namespace sph
