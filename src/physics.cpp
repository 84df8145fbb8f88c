// The pair loop's driver, compiled once for both dimensions (src/physics.hpp
// declares it; every other file sees it through `extern template`): the loop
// over the owned particles and their neighbours, composed of the case's terms.
#include "src/physics.hpp"

namespace sph {

template <int Dim>
StepLimits PairLoop<Dim>::forces(ParticleSet<Dim>& ps) {
  entries_ = entries(ps);  // ps.grad_rho filled by phase 2 and its exchange
  return std::apply(
      [&](auto&... slot) { return std::visit([&](auto&... t) { return run(ps, t...); }, slot...); }, terms_);
}

template <int Dim>
template <class... T>
StepLimits PairLoop<Dim>::run(ParticleSet<Dim>& ps, T&... terms) {
  constexpr bool own_support = (T::kOwnSupport || ...);
  using Idx = std::index_sequence_for<T...>;
  if (scratch_.size() < static_cast<std::size_t>(omp_get_max_threads()))
    scratch_.resize(static_cast<std::size_t>(omp_get_max_threads()));
  const auto& ord = cells_->order();
  const auto n = static_cast<std::int64_t>(ord.size());
  // Entry fields, read through the cell order o: position k of the order
  // is entry o[k].
  const std::uint32_t* o = ord.data();
  const V* xo = xo_.data();
  const auto n_owned = entries_.n_owned;
  double dt_cv = 1e300, dt_force = 1e300;
#pragma omp parallel reduction(min : dt_cv, dt_force)
  {
    // Each thread's own copies of the entries' pointers and of the terms
    // (small: constants and pointers), so that the compiler keeps them in
    // registers or on the thread's stack instead of reloading them through
    // shared pointers at every pair (3 % of the loop's instructions).
    const pair::Entries<Dim> e = entries_;
    const std::tuple<T...> tl(terms...);
    // The candidate ranges of a cell once for all its particles (entries come
    // in cell order), then one flat loop per particle: the sums stay in
    // registers. A per-point query cost 19 % of the loop.
    // The stencil of a radius is cached (a few radii: one per pair of levels).
    // Per-thread scratch kept across evaluations (no allocation per step);
    // a cached stencil is valid for its R and the cell size it was made for.
    using Stencil = typename CellList<Dim>::Stencil;
    Scratch& sc = scratch_[static_cast<std::size_t>(omp_get_thread_num())];
    const double cell = cells_->cell_size();
    const Stencil* st = nullptr;
    IVec<Dim> last_c = IVec<Dim>::Constant(std::numeric_limits<std::int64_t>::min());
    double last_R = -1;
    int nr = 0;
#pragma omp for schedule(static)
    for (std::int64_t k = 0; k < n; ++k) {
      const std::uint32_t i = o[k];
      if (i >= n_owned) continue;
      const pair::Self<Dim> si{i, e.x[i], e.v[i], e.h[i], 1.0 / e.h[i], e.rho[i], e.pr[i], e.c[i]};
      pair::Sums<Dim> sums;
      std::tuple<typename T::Sum...> own;
      each_term(
          Idx{}, [&](auto& t, auto& s) { t.begin(si, e, s); }, tl, own);
      std::uint32_t candidates = 0;
      // Neighbours have r < h_i + h_j <= h_i + H; a term of the
      // neighbour's own support (the shift) reaches 2 h_j <= 2 H.
      const double H = cells_->h_bound(si.x);
      const double R = own_support ? 2.0 * H : si.h + H;
      const double R2 = R * R;
      const IVec<Dim> ci_cell = cells_->cell_of(si.x);
      if (R != last_R || ci_cell != last_c) {
        if (R != last_R) st = &stencil(sc, R, cell);
        last_R = R;
        last_c = ci_cell;
        nr = cells_->ranges_of(ci_cell, *st, sc.buf.data());
      }
      for (int q = 0; q < nr; ++q) {
        const std::uint32_t b = sc.buf[q].b, end = sc.buf[q].e;
        candidates += end - b;
        for (std::uint32_t jk = b; jk < end; ++jk) {
          if (jk == static_cast<std::uint32_t>(k)) continue;
          // R = h_i + H >= h_i + h_j = 2 h_ij (2 H >= 2 h_j with a term of
          // the own support), rounded alike: exactly the pairs both tests
          // below reject, rejected before h_j (in 3D: any field of j) is read.
          const V dx = si.x - (kOrderedX ? xo[jk] : e.x[o[jk]]);
          const double r2 = dx.squaredNorm();
          if (r2 >= R2) continue;
          const std::uint32_t j = o[jk];
          if constexpr (own_support)
            each_term(
                Idx{}, [&](auto& t, auto& s) { t.candidate(si, j, dx, r2, e, s); }, tl, own);
          const double hj = e.h[j];
          const double hij = 0.5 * (si.h + hj);
          if (r2 >= 4.0 * hij * hij) continue;
          pair::Neighbour<Dim> nb;
          nb.j = j;
          nb.dx = dx;
          nb.r2 = r2;
          nb.r = std::sqrt(r2);
          nb.hij = hij;
          // Equal h (most pairs): h_ij = h_i exactly, 1/h_i bitwise 1/h_ij.
          nb.F = Kernel::F_inv(nb.r, hj == si.h ? si.ih : 1.0 / hij);
          nb.vij = si.v - e.v[j];
          nb.vdotx = nb.vij.dot(dx);
          nb.mj = e.m[j];
          each_term(
              Idx{}, [&](auto& t, auto& s) { t.interact(si, nb, e, sums, s); }, tl, own);
        }
      }
      each_term(
          Idx{}, [&](auto& t, auto& s) { t.finish(si, e, sums, s, ps); }, tl, own);
      ps.a[i] = sums.acc;
      ps.drho[i] = sums.drho;
      // Work model for load balancing: the neighbour candidates tested, what
      // the loop's time follows (measured against pairs evaluated and mixes
      // of both on a refined dam break: the closest per-rank balance).
      ps.cost[i] = static_cast<float>(1 + candidates);
      dt_cv = std::min(dt_cv, si.h / (si.c + sums.mu_max));
      const double an = sums.acc.norm();
      if (an > 0) dt_force = std::min(dt_force, std::sqrt(si.h / an));
    }
  }
  StepLimits lim;
  lim.dt_cv = dt_cv;
  lim.dt_force = dt_force;
  (terms.limits(ps, lim), ...);
  return lim;
}

template <int Dim>
const typename CellList<Dim>::Stencil& PairLoop<Dim>::stencil(Scratch& sc, double R, double cell) const {
  for (const auto& c : sc.stencils)
    if (c.R == R && c.cell == cell) return c;
  auto& c = sc.stencils[static_cast<std::size_t>(sc.next)];
  sc.next = (sc.next + 1) % static_cast<int>(sc.stencils.size());
  cells_->make_stencil(R, c);
  if (sc.buf.size() < c.row.size()) sc.buf.resize(c.row.size());
  return c;
}

template class PairLoop<2>;
template class PairLoop<3>;

}  // namespace sph
