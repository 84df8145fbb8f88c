#include "app/measurements.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

namespace sph::app {

template <int Dim>
const std::vector<double>& Diagnostics<Dim>::row(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp,
                                                 const Vec<Dim>& g, const Vec<Dim>& lower,
                                                 const RunState& st) {
  using V = Vec<Dim>;
  // mass, ke, pe, wall crossings, particles left, mass left, momentum (Dim),
  // angular momentum (1 in 2D, 3 in 3D), then the particle count of each
  // level (the `level` field: static and dynamic).
  constexpr int kL = Dim == 3 ? 3 : 1;
  constexpr int kSums = 6 + Dim + kL;
  sums_.assign(static_cast<std::size_t>(kSums + level_columns_), 0.0);
  double* s = sums_.data();
  double vmax = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    s[kSums + std::min<int>(ps.level[i], level_columns_ - 1)] += 1;
    const double m = ps.m[i];
    const V& x = ps.x[i];
    const V& v = ps.v[i];
    s[0] += m;
    s[1] += 0.5 * m * v.squaredNorm();
    s[2] -= m * g.dot(x - lower);
    for (int d = 0; d < Dim; ++d) s[6 + d] += m * v[d];
    if constexpr (Dim == 3) {
      const V L = m * x.cross(v);
      for (int d = 0; d < 3; ++d) s[6 + Dim + d] += L[d];
    } else {
      s[6 + Dim] += m * (x[0] * v[1] - x[1] * v[0]);
    }
    vmax = std::max(vmax, v.norm());
  }
  s[3] = static_cast<double>(st.wall_crossings);
  s[4] = static_cast<double>(st.particles_left);
  s[5] = st.mass_left;
  decomp.sum(std::span<double>(sums_));
  vmax = decomp.max(vmax);
  row_.assign({static_cast<double>(st.steps), st.simulated_time, st.dt, static_cast<double>(st.particles),
               s[0], s[1], s[2]});
  for (int k = 0; k < Dim + kL; ++k) row_.push_back(s[6 + k]);
  row_.insert(row_.end(),
              {vmax, st.imbalance, s[3], static_cast<double>(st.particles_split),
               static_cast<double>(st.rebalances), static_cast<double>(st.particles_moved_by_rebalance), s[4],
               s[5], static_cast<double>(st.particles_merged), st.merge_energy_change});
  for (int k = 0; k < level_columns_; ++k) row_.push_back(s[kSums + k]);
  return row_;
}

template <int Dim>
double surge_front(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp, const CaseConfig& cfg) {
  // Z = max_i (x_i + d_i/2) - origin over fluid particles, d_i = h_i/(h/dx):
  // the leading edge of the front particle's volume, so that Z = Z0 at t = 0.
  double z = -1e300;
  for (std::size_t i = 0; i < ps.n_owned; ++i) z = std::max(z, ps.x[i][0] + 0.5 * ps.h[i] / cfg.h_over_dx);
  return decomp.max(z) - cfg.output.surge_origin;
}

template <int Dim>
double water_height(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp, const Walls<Dim>& walls,
                    const CaseConfig& cfg, double xp, double yp) {
  // Height of the water column at x = xp: particles within one spacing of xp,
  // walked upward from the floor while the centre-to-centre gap to the next
  // one is at most 1.5 spacings (a detached drop or splash above is not the
  // water surface; the lattice itself has gaps of one spacing).
  std::vector<double> ys;
  const int up = Dim - 1;
  // The spacing of the lattice a particle was placed on at t = 0, h/(h/dx)
  // of its ancestor: a dynamic daughter's h is alpha^k times its ancestor's,
  // k = ids::level_of(id) the dynamic splits only (not `level`, which also
  // counts a block's static splits, whose lattice is filled in at h/(h/dx));
  // its neighbours are as far apart as the ancestor's lattice wherever the
  // refinement has not filled it in.
  const double alpha = cfg.refinement.alpha;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    const double d = ps.h[i] / cfg.h_over_dx / std::pow(alpha, static_cast<int>(ids::level_of(ps.id[i])));
    if (std::abs(ps.x[i][0] - xp) < d && (Dim == 2 || std::abs(ps.x[i][1] - yp) < d)) {
      ys.push_back(ps.x[i][up]);
      ys.push_back(d);
    }
  }
  const auto all = decomp.allgatherv(ys);
  std::vector<std::pair<double, double>> col;
  for (std::size_t k = 0; k + 1 < all.size(); k += 2) col.emplace_back(all[k], all[k + 1]);
  std::sort(col.begin(), col.end());
  double top = walls.lower[up], prev = walls.lower[up] - 0.5 * (col.empty() ? 0.0 : col.front().second);
  for (const auto& [y, d] : col) {
    if (y - prev > 1.5 * d) break;
    prev = std::max(prev, y);
    top = std::max(top, y + 0.5 * d);
  }
  return top - walls.lower[up];
}

template <int Dim>
std::vector<ProbeValue<Dim>> point_probes(const ParticleSet<Dim>& ps, const Decomposition<Dim>& decomp,
                                          const Walls<Dim>& walls, const CaseConfig& cfg) {
  // Each rank's terms (owned fluid particles only), packed as
  // [probe, id bits, w, w p, w v]; every rank gathers all of them and sums
  // each probe's terms in id order (probe_value): bitwise the same result on
  // any number of ranks. Supports are small, so the terms are few.
  const auto& P = cfg.output.points;
  constexpr std::size_t stride = 4 + Dim;
  std::vector<Vec<Dim>> points(P.size());
  for (std::size_t k = 0; k < P.size(); ++k)
    for (int d = 0; d < Dim; ++d) points[k][d] = P[k].position[static_cast<std::size_t>(d)];
  std::vector<std::vector<ProbeTerm<Dim>>> terms;
  probe_terms<Dim>(ps, ps.n_owned, points, walls, terms);
  std::vector<double> mine;
  for (std::size_t k = 0; k < P.size(); ++k)
    for (const auto& tm : terms[k]) {
      mine.push_back(static_cast<double>(k));
      mine.push_back(std::bit_cast<double>(tm.id));
      mine.push_back(tm.w);
      mine.push_back(tm.wp);
      for (int d = 0; d < Dim; ++d) mine.push_back(tm.wv[d]);
    }
  const std::vector<double> all = decomp.allgatherv(mine);
  std::vector<std::vector<ProbeTerm<Dim>>> per(P.size());
  for (std::size_t o = 0; o + stride <= all.size(); o += stride) {
    ProbeTerm<Dim> tm;
    tm.id = std::bit_cast<std::uint64_t>(all[o + 1]);
    tm.w = all[o + 2];
    tm.wp = all[o + 3];
    for (int d = 0; d < Dim; ++d) tm.wv[d] = all[o + 4 + static_cast<std::size_t>(d)];
    per[static_cast<std::size_t>(all[o])].push_back(tm);
  }
  std::vector<ProbeValue<Dim>> out;
  for (auto& ts : per) out.push_back(probe_value<Dim>(ts));
  return out;
}

#define SPH_APP_INSTANTIATE(D)                                                                        \
  template class Diagnostics<D>;                                                                      \
  template double surge_front<D>(const ParticleSet<D>&, const Decomposition<D>&, const CaseConfig&);  \
  template double water_height<D>(const ParticleSet<D>&, const Decomposition<D>&, const Walls<D>&,    \
                                  const CaseConfig&, double, double);                                 \
  template std::vector<ProbeValue<D>> point_probes<D>(const ParticleSet<D>&, const Decomposition<D>&, \
                                                      const Walls<D>&, const CaseConfig&);
SPH_APP_INSTANTIATE(2)
SPH_APP_INSTANTIATE(3)
#undef SPH_APP_INSTANTIATE

}  // namespace sph::app
