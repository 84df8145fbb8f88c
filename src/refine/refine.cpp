// Candidate selection and the split of a parent into four daughters; see the
// header for the pattern, the fields, the wall rule and the preconditions.
#include "src/refine/refine.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "src/kernel.hpp"

namespace sph::refine {

double Params::d_ref(int level) const { return std::ldexp(d_ref0, -level); }

int Params::dynamic_level(double h) const {
  for (std::size_t i = 0; i < h_levels.size(); ++i)
    if (h_level_k[i] >= 1 && h_levels[i] == h) return h_level_k[i];
  return 0;
}

double halo_margin(const Params& p, int dim) {
  const double a = 0.5 * p.epsilon * p.d_ref0;
  if (p.pattern == Pattern::Aligned) return a;
  return (dim == 3 ? std::sqrt(3.0) : std::numbers::sqrt2) * a;
}

namespace {
std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace

double counter_uniform(std::uint64_t key, std::uint64_t counter) {
  const std::uint64_t z = splitmix64(splitmix64(key) ^ counter);
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

double rotation_angle(const Params& p, std::uint64_t id) {
  if (p.pattern == Pattern::Aligned) return 0.0;
  return 0.5 * std::numbers::pi * counter_uniform(p.seed, id);
}

std::array<double, 9> rotation_3d(const Params& p, std::uint64_t id) {
  if (p.pattern == Pattern::Aligned) return {1, 0, 0, 0, 1, 0, 0, 0, 1};
  // A uniform random unit quaternion from three uniforms (Shoemake 1992),
  // keyed by (seed, id) on counters 1..3 (counter 0 is the 2D angle's).
  const double u1 = counter_uniform(p.seed, 3 * id + 1), u2 = counter_uniform(p.seed, 3 * id + 2),
               u3 = counter_uniform(p.seed, 3 * id + 3);
  const double s1 = std::sqrt(1 - u1), s2 = std::sqrt(u1), t2 = 2 * std::numbers::pi * u2,
               t3 = 2 * std::numbers::pi * u3;
  const double x = s1 * std::sin(t2), y = s1 * std::cos(t2), z = s2 * std::sin(t3), w = s2 * std::cos(t3);
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

template <int Dim>
std::array<Vec<Dim>, (1 << Dim)> daughter_offsets(const Params& p, std::uint64_t id, int level) {
  using V = Vec<Dim>;
  constexpr int kD = 1 << Dim;
  const double a = 0.5 * p.epsilon * p.d_ref(level);
  std::array<V, kD> off;
  if constexpr (Dim == 2) {
    const double t = rotation_angle(p, id);
    const double c = p.pattern == Pattern::Aligned ? 1.0 : std::cos(t);
    const double s = p.pattern == Pattern::Aligned ? 0.0 : std::sin(t);
    const V u(a * c, a * s), w(-a * s, a * c);
    const V o0 = u + w, o1 = w - u;
    off = {o0, o1, V(-o0), V(-o1)};
  } else {
    // Corner k of the cube: +a on axis d where bit d of k is set, else -a;
    // corner 7 - k is corner k mirrored: computed as its exact negation, so
    // the offsets sum to 0 in floating point too.
    const auto R = rotation_3d(p, id);
    for (int k = 0; k < kD / 2; ++k) {
      V c;
      for (int d = 0; d < Dim; ++d) c[d] = (k >> d) & 1 ? a : -a;
      V o;
      for (int r = 0; r < Dim; ++r) o[r] = R[3 * r] * c[0] + R[3 * r + 1] * c[1] + R[3 * r + 2] * c[2];
      off[static_cast<std::size_t>(k)] = o;
      off[static_cast<std::size_t>(kD - 1 - k)] = -o;
    }
  }
  return off;
}

template <int Dim>
bool meets_criterion(const Params& p, const Vec<Dim>& x, const Vec<Dim>& v) {
  if (p.criterion == Criterion::Velocity)
    return v.squaredNorm() > p.velocity_threshold * p.velocity_threshold;
  for (const auto& z : p.zones) {
    bool in = true;
    for (int d = 0; d < Dim && in; ++d) {
      const auto k = static_cast<std::size_t>(d);
      in = x[d] >= z.lower[k] && x[d] <= z.upper[k];
    }
    if (in) return true;
  }
  return false;
}

template <int Dim>
std::vector<std::uint32_t> select_candidates(const ParticleSet<Dim>& ps, const Params& p) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (static_cast<int>(ps.level[i]) >= p.max_level) continue;
    if (ps.kind[i] != static_cast<std::uint8_t>(Kind::Fluid)) continue;
    if (meets_criterion<Dim>(p, ps.x[i], ps.v[i])) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

namespace {

/// split()'s preconditions on its arguments.
template <int Dim>
void check_split_arguments(const ParticleSet<Dim>& ps, const CellList<Dim>& cells,
                           const std::vector<std::uint32_t>& parents, const Params& p) {
  if (cells.size() != ps.size())
    throw std::logic_error("refine::split: the cell list has " + std::to_string(cells.size()) +
                           " entries, the particle set " + std::to_string(ps.size()));
  for (std::size_t k = 0; k < parents.size(); ++k) {
    const std::uint32_t n = parents[k];
    if (n >= ps.n_owned)
      throw std::invalid_argument("refine::split: parent index " + std::to_string(n) +
                                  " is not owned (n_owned " + std::to_string(ps.n_owned) + ")");
    if (k > 0 && n <= parents[k - 1])
      throw std::invalid_argument("refine::split: parent indices must be strictly ascending (" +
                                  std::to_string(parents[k - 1]) + ", " + std::to_string(n) + ")");
    if (static_cast<int>(ps.level[n]) >= std::min(p.max_level, ids::kMaxLevel))
      throw std::invalid_argument("refine::split: particle id " + std::to_string(ps.id[n]) + " is at level " +
                                  std::to_string(ps.level[n]) + ", max_level " + std::to_string(p.max_level));
  }
}

/// The wall rule: a daughter closer than wall_clearance d_ref(level + 1) to
/// a wall keeps the parent whole.
template <int Dim, std::size_t N>
bool too_close_to_wall(const std::array<Vec<Dim>, N>& xd, const Params& p, const Walls<Dim>& walls, int lev) {
  const double clearance = p.wall_clearance * p.d_ref(lev + 1);
  bool too_close = false;
  for (const Vec<Dim>& x : xd)
    for (int d = 0; d < Dim; ++d)
      for (int sd = 0; sd < 2; ++sd)
        if (walls.is_wall(d, sd) && walls.distance(x, d, sd) < clearance) too_close = true;
  return too_close;
}

/// The CSPM density of a daughter at x (of the parent with id `parent_id`)
/// from the pre-split configuration: the sum over the entries j with
/// |x - x_j| < 2 h_j, h_j <= cells.h_bound(x) (one ball query, wherever x
/// lies), in cell-list order; with p.linear_density, corrected to first
/// order by the weighted moments about the centroid.
template <int Dim>
double daughter_density(const ParticleSet<Dim>& ps, const CellList<Dim>& cells, const Vec<Dim>& x,
                        const Params& p, std::uint64_t parent_id) {
  using V = Vec<Dim>;
  using Kernel = CubicSpline<Dim>;
  const auto& ord = cells.order();
  // term(j, W(x - x_j, h_j)) for every entry j with |x - x_j| < 2 h_j, in
  // cell-list order.
  auto own_kernel_sum = [&](auto&& term) {
    cells.for_each_range(x, 2.0 * cells.h_bound(x), [&](std::uint32_t b, std::uint32_t e) {
      for (std::uint32_t q = b; q < e; ++q) {
        const std::uint32_t j = ord[q];
        const double hj = ps.h[j];
        const double r2 = (x - ps.x[j]).squaredNorm();
        if (r2 >= 4.0 * hj * hj) continue;
        term(j, Kernel::W(std::sqrt(r2), hj));
      }
    });
  };
  double num = 0.0, den = 0.0;
  V xw = V::Zero();  // sum_j w_j (x_j - x), w_j = V_j W_dj (linear_density)
  own_kernel_sum([&](std::uint32_t j, double W) {
    num += ps.m[j] * W;
    den += ps.m[j] / ps.rho[j] * W;
    if (p.linear_density) xw += (ps.m[j] / ps.rho[j] * W) * (ps.x[j] - x);
  });
  if (!(den > 0))
    throw std::logic_error("refine::split: no neighbour at a daughter of particle id " +
                           std::to_string(parent_id));
  double rho_d = num / den;
  if (p.linear_density) {
    // Second pass over the same entries: the weighted moments about the
    // centroid xbar = x + xw/den, then rho_d = rhobar + (x - xbar) . G.
    const V xbar = x + xw / den;
    const double rhobar = rho_d;
    Eigen::Matrix<double, Dim, Dim> M = Eigen::Matrix<double, Dim, Dim>::Zero();
    V bvec = V::Zero();
    own_kernel_sum([&](std::uint32_t j, double W) {
      const double w = ps.m[j] / ps.rho[j] * W;
      const V y = ps.x[j] - xbar;
      M.noalias() += (w * y) * y.transpose();
      bvec += (w * (ps.rho[j] - rhobar)) * y;
    });
    const double tr = M.trace() / Dim;
    if (tr > 0 && M.determinant() > 1e-3 * std::pow(tr, Dim))
      rho_d = rhobar + (x - xbar).dot(M.inverse() * bvec);
  }
  return rho_d;
}

template <int Dim>
struct Daughter {
  Vec<Dim> x;
  double rho;
};

/// Appends the daughters of the accepted parents (dau: kDaughters per
/// parent, in order), then removes the parents. Precondition: no copies.
template <int Dim>
void replace_parents(ParticleSet<Dim>& ps, const std::vector<std::uint32_t>& accepted,
                     const std::vector<Daughter<Dim>>& dau, const Params& p, const Walls<Dim>& walls,
                     const TaitEos& eos) {
  constexpr int kDaughters = 1 << Dim;
  ps.reserve(ps.n_owned + kDaughters * accepted.size());
  for (std::size_t k = 0; k < accepted.size(); ++k) {
    const std::uint32_t n = accepted[k];
    for (unsigned d = 0; d < kDaughters; ++d) {
      const Daughter<Dim>& D = dau[kDaughters * k + d];
      const std::size_t i = ps.append_copy(n);  // every field as the parent's, then:
      ps.id[i] = ids::daughter<Dim>(ps.id[n], d);
      ps.x[i] = D.x;
      wrap_periodic(ps.x[i], walls);   // after the density was interpolated unwrapped
      ps.m[i] = ps.m[n] / kDaughters;  // exact: a power of two
      ps.h[i] = p.alpha * ps.h[n];
      ps.level[i] = static_cast<std::uint8_t>(ps.level[n] + 1);
      ps.rho[i] = D.rho;
      ps.p[i] = eos.pressure(D.rho);
      ps.vh[i] = ps.v[n];
      ps.rhoh[i] = D.rho;
      if (ps.calm_on) ps.calm[i] = 0;  // a daughter starts its calm count afresh
      // v, a, drho, kind: the parent's (copied).
    }
  }
  std::vector<char> remove(ps.size(), 0);
  for (const std::uint32_t n : accepted) remove[n] = 1;
  ps.n_owned = ps.size();
  ps.remove_owned(remove);
}

}  // namespace

template <int Dim>
SplitStats split(ParticleSet<Dim>& ps, const CellList<Dim>& cells, const std::vector<std::uint32_t>& parents,
                 const Params& p, const Walls<Dim>& walls, const TaitEos& eos) {
  using V = Vec<Dim>;
  constexpr int kDaughters = 1 << Dim;  // the square's (2D) or the cube's (3D) corners
  check_split_arguments(ps, cells, parents, p);
  SplitStats stats;
  if (parents.empty()) {
    ps.drop_copies();
    return stats;
  }
  // --- 1. everything from the pre-split configuration ----------------------
  std::vector<Daughter<Dim>> dau;
  std::vector<std::uint32_t> accepted;
  dau.reserve(kDaughters * parents.size());
  accepted.reserve(parents.size());
  for (const std::uint32_t n : parents) {
    const int lev = ps.level[n];
    const std::array<V, kDaughters> off = daughter_offsets<Dim>(p, ps.id[n], lev);
    std::array<V, kDaughters> xd;
    for (int k = 0; k < kDaughters; ++k)
      xd[static_cast<std::size_t>(k)] = ps.x[n] + off[static_cast<std::size_t>(k)];
    if (too_close_to_wall<Dim>(xd, p, walls, lev)) {
      ++stats.refused_wall;
      continue;
    }
    for (const V& x : xd) dau.push_back({x, daughter_density<Dim>(ps, cells, x, p, ps.id[n])});
    accepted.push_back(n);
  }
  // --- 2. modify: append daughters, remove parents, drop copies ------------
  ps.drop_copies();
  replace_parents<Dim>(ps, accepted, dau, p, walls, eos);
  stats.split = accepted.size();
  return stats;
}

template std::array<Vec<2>, 4> daughter_offsets<2>(const Params&, std::uint64_t, int);
template std::array<Vec<3>, 8> daughter_offsets<3>(const Params&, std::uint64_t, int);
template bool meets_criterion<2>(const Params&, const Vec<2>&, const Vec<2>&);
template bool meets_criterion<3>(const Params&, const Vec<3>&, const Vec<3>&);
template std::vector<std::uint32_t> select_candidates<3>(const ParticleSet<3>&, const Params&);
template SplitStats split<3>(ParticleSet<3>&, const CellList<3>&, const std::vector<std::uint32_t>&,
                             const Params&, const Walls<3>&, const TaitEos&);
template std::vector<std::uint32_t> select_candidates<2>(const ParticleSet<2>&, const Params&);
template SplitStats split<2>(ParticleSet<2>&, const CellList<2>&, const std::vector<std::uint32_t>&,
                             const Params&, const Walls<2>&, const TaitEos&);

}  // namespace sph::refine
