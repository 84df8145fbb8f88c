// Coarsening: the calm counters and the merge of sibling groups; see the
// header for the test, the merged particle's fields and the rank argument.
#include "src/refine/merge.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace sph::refine {

namespace {
using Angular = std::array<double, 3>;
/// L -= m (dx x dv): the z component in 2D, the vector in 3D.
template <int Dim>
void subtract_moment(Angular& L, double m, const Vec<Dim>& dx, const Vec<Dim>& dv) {
  if constexpr (Dim == 2) {
    L[2] -= m * (dx[0] * dv[1] - dx[1] * dv[0]);
  } else {
    L[0] -= m * (dx[1] * dv[2] - dx[2] * dv[1]);
    L[1] -= m * (dx[2] * dv[0] - dx[0] * dv[2]);
    L[2] -= m * (dx[0] * dv[1] - dx[1] * dv[0]);
  }
}

/// o with the minimum image on the periodic axes of w (a group is much
/// smaller than the period).
template <int Dim>
Vec<Dim> min_image(Vec<Dim> o, const Walls<Dim>& w) {
  for (int d = 0; d < Dim; ++d)
    if (w.periodic(d)) {
      const double L = w.upper[d] - w.lower[d];
      if (o[d] > 0.5 * L) o[d] -= L;
      if (o[d] < -0.5 * L) o[d] += L;
    }
  return o;
}

/// One member of a group to merge (a sibling, or an orphan's record).
template <int Dim>
struct Member {
  Vec<Dim> x, v, a;
  double m, rho, drho, cost;
};

/// The merged particle of a group, the test that every member lies within
/// hP of the centre of mass, and what the merge changes (file comment of
/// merge.hpp). Sums over the members in their order; positions relative to
/// member 0 (minimum image), the centre wrapped back.
template <int Dim>
struct Merged {
  Vec<Dim> x, v, a;
  double m, rho, drho, cost;
  bool near;
  double dke;  ///< -sum m |v_d - v|^2 / 2
  Angular dL;  ///< -sum m (x_d - x) x (v_d - v)
};

template <int Dim, std::size_t N>
Merged<Dim> combine(const std::array<Member<Dim>, N>& g, double hP, const Walls<Dim>& walls) {
  using V = Vec<Dim>;
  std::array<V, N> off;
  double M = 0, vol = 0, drho = 0, cost = 0;
  V mx = V::Zero(), mv = V::Zero(), ma = V::Zero();
  for (std::size_t d = 0; d < N; ++d) {
    const Member<Dim>& q = g[d];
    off[d] = min_image<Dim>(q.x - g[0].x, walls);
    M += q.m;
    vol += q.m / q.rho;
    mx += q.m * off[d];
    mv += q.m * q.v;
    ma += q.m * q.a;
    drho += q.m * q.drho;
    cost += q.cost;
  }
  const V c = mx / M;  // centre of mass, relative to member 0
  Merged<Dim> r{};
  r.near = true;
  for (std::size_t d = 0; d < N && r.near; ++d) r.near = (off[d] - c).norm() <= hP;
  r.x = g[0].x + c;
  wrap_periodic(r.x, walls);
  r.v = mv / M;
  r.a = ma / M;
  r.m = M;
  r.rho = M / vol;
  r.drho = drho / M;
  r.cost = cost / static_cast<double>(N);
  r.dke = 0;
  for (std::size_t d = 0; d < N; ++d) {
    const V dx = off[d] - c, dv = g[d].v - r.v;
    r.dke -= 0.5 * g[d].m * dv.squaredNorm();
    subtract_moment<Dim>(r.dL, g[d].m, dx, dv);
  }
  return r;
}

/// A merged particle to append: every field as the owned member `first`'s,
/// then the merged ones.
template <int Dim>
struct Made {
  std::size_t first;
  std::uint64_t id;
  double h;
  Merged<Dim> q;
};

/// Appends the merged particles (level - 1, calm 0), removes the members
/// flagged in `remove` (owned indices), and fills the counts of `stats`.
/// Precondition: no halo or ghost entries in ps.
template <int Dim>
void apply(ParticleSet<Dim>& ps, const std::vector<Made<Dim>>& made, std::vector<char>& remove,
           const TaitEos& eos, MergeStats& stats) {
  for (const Made<Dim>& mk : made) {
    const Merged<Dim>& q = mk.q;
    const std::size_t i = ps.append_copy(mk.first);
    ps.id[i] = mk.id;
    ps.x[i] = q.x;
    ps.v[i] = q.v;
    ps.a[i] = q.a;
    ps.m[i] = q.m;
    ps.rho[i] = q.rho;
    ps.p[i] = eos.pressure(q.rho);
    ps.drho[i] = q.drho;
    ps.h[i] = mk.h;
    ps.level[i] = static_cast<std::uint8_t>(ps.level[i] - 1);
    ps.vh[i] = q.v;
    ps.rhoh[i] = q.rho;
    ps.cost[i] = static_cast<float>(q.cost);
    ps.calm[i] = 0;
    stats.kinetic_change += q.dke;
    for (std::size_t e = 0; e < 3; ++e) stats.angular_change[e] += q.dL[e];
    stats.changes.push_back({mk.id, q.dke, q.dL});
  }
  remove.resize(ps.size(), 0);
  stats.merged = made.size();
  stats.removed = static_cast<std::uint64_t>(std::count(remove.begin(), remove.end(), 1));
  ps.n_owned = ps.size();
  ps.remove_owned(remove);
}
}  // namespace

template <int Dim>
std::uint64_t update_calm(ParticleSet<Dim>& ps, const Params& p, int every) {
  const double thr2 = p.merge_velocity_threshold * p.merge_velocity_threshold;
  const auto step = static_cast<std::uint64_t>(std::max(every, 1));
  std::uint64_t ready = 0;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    bool calm = ps.kind[i] == static_cast<std::uint8_t>(Kind::Fluid) && p.dynamic_level(ps.h[i]) >= 1;
    if (calm) {
      if (p.criterion == Criterion::Velocity)
        calm = ps.v[i].squaredNorm() < thr2;
      else
        calm = !meets_criterion<Dim>(p, ps.x[i], ps.v[i]);
    }
    ps.calm[i] = calm ? std::min<std::uint64_t>(ps.calm[i] + step, std::uint64_t{1} << 62) : 0;
    if (ps.calm[i] >= p.merge_min_steps) ++ready;
  }
  return ready;
}

double parent_h(const Params& p, double h_d) {
  for (std::size_t i = 0; i < p.h_levels.size(); ++i)
    if (p.h_level_k[i] < p.max_level && p.alpha * p.h_levels[i] == h_d) return p.h_levels[i];
  return h_d / p.alpha;
}

template <int Dim>
MergeStats merge(ParticleSet<Dim>& ps, const Params& p, const Walls<Dim>& walls, const TaitEos& eos) {
  constexpr int kSiblings = 1 << Dim;
  constexpr std::int64_t kNone = -1;
  MergeStats stats;
  const std::size_t n_local = ps.n_local();

  // The calm candidates of level >= 1 among owned + halo, by parent id. A
  // slot taken twice (a periodic image beside the particle itself) keeps the
  // entry inside the tank on the periodic axes: the particle, not its image.
  auto inside = [&](std::size_t k) {
    for (int d = 0; d < Dim; ++d)
      if (walls.periodic(d) && (ps.x[k][d] < walls.lower[d] || ps.x[k][d] >= walls.upper[d])) return false;
    return true;
  };
  // Every entry of dynamic level >= 1 (calm or not) by parent id: a group
  // waits while a sibling is present but not calm yet, and its calm members
  // are orphans when a sibling is absent or the group fails the distance test.
  std::unordered_map<std::uint64_t, std::array<std::int64_t, kSiblings>> groups;
  for (std::size_t k = 0; k < n_local; ++k) {
    if (ids::level_of(ps.id[k]) < 1 || ps.kind[k] != static_cast<std::uint8_t>(Kind::Fluid)) continue;
    auto [it, fresh] = groups.try_emplace(ids::parent<Dim>(ps.id[k]));
    if (fresh) it->second.fill(kNone);
    std::int64_t& slot = it->second[ids::sibling_index<Dim>(ps.id[k])];
    if (slot == kNone || (!inside(static_cast<std::size_t>(slot)) && inside(k)))
      slot = static_cast<std::int64_t>(k);
  }

  enum class Verdict { Merge, Wait, Orphan };
  std::vector<Made<Dim>> made;
  std::vector<char> remove(ps.n_owned, 0);
  std::unordered_map<std::uint64_t, Verdict> decided;
  const std::uint64_t orphan_steps = 2 * p.merge_min_steps;
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (ps.calm[i] < p.merge_min_steps) continue;
    if (ids::level_of(ps.id[i]) < 1) {  // an adopted parent: no siblings
      if (ps.calm[i] >= orphan_steps) stats.orphans.push_back(ps.id[i]);
      continue;
    }
    const std::uint64_t P = ids::parent<Dim>(ps.id[i]);
    auto known = decided.find(P);
    if (known == decided.end()) {
      Verdict verdict = Verdict::Orphan;  // a sibling absent: split further, or beyond the halo
      const auto& s = groups.at(P);
      if (std::none_of(s.begin(), s.end(), [](auto q) { return q == kNone; })) {
        const auto k0 = static_cast<std::size_t>(s[0]);
        std::array<Member<Dim>, kSiblings> g;
        bool same = true, calm = true;
        for (std::size_t d = 0; d < kSiblings; ++d) {
          const auto k = static_cast<std::size_t>(s[d]);
          g[d] = {ps.x[k], ps.v[k], ps.a[k], ps.m[k], ps.rho[k], ps.drho[k], ps.cost[k]};
          same = same && ps.h[k] == ps.h[k0] && ps.level[k] == ps.level[k0];
          calm = calm && ps.calm[k] >= p.merge_min_steps;
        }
        const double hP = parent_h(p, ps.h[k0]);
        const Merged<Dim> q = combine<Dim>(g, hP, walls);
        if (!(same && q.near))
          verdict = Verdict::Orphan;
        else if (!calm || meets_criterion<Dim>(p, q.x, q.v))
          verdict = Verdict::Wait;
        else
          verdict = Verdict::Merge;
        if (verdict == Verdict::Merge && k0 < ps.n_owned) {
          if (std::any_of(s.begin(), s.end(),
                          [&](auto k) { return static_cast<std::size_t>(k) >= ps.n_owned; }))
            ++stats.across;
          made.push_back({k0, P, hP, q});
        }
      }
      known = decided.emplace(P, verdict).first;
    }
    if (known->second == Verdict::Merge) remove[i] = 1;
    if (known->second == Verdict::Orphan && ps.calm[i] >= orphan_steps) stats.orphans.push_back(ps.id[i]);
  }

  ps.drop_copies();
  apply<Dim>(ps, made, remove, eos, stats);
  return stats;
}

// --- adoption: orphans whose siblings are gone or far away -----------------

namespace {
/// Doubles per orphan record: id bits, x, v, a (Dim each), m, rho, drho, h, cost, level.
template <int Dim>
constexpr int kOrphanDoubles = 1 + 3 * Dim + 6;
}  // namespace

template <int Dim>
std::vector<double> pack_orphans(const ParticleSet<Dim>& ps, const std::vector<std::uint64_t>& orphans) {
  std::vector<double> out;
  std::vector<std::uint64_t> sorted(orphans);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < ps.n_owned; ++i) {
    if (!std::binary_search(sorted.begin(), sorted.end(), ps.id[i])) continue;
    double id;
    std::memcpy(&id, &ps.id[i], sizeof id);
    out.push_back(id);
    for (const Vec<Dim>* f : {&ps.x[i], &ps.v[i], &ps.a[i]})
      for (int d = 0; d < Dim; ++d) out.push_back((*f)[d]);
    out.insert(out.end(),
               {ps.m[i], ps.rho[i], ps.drho[i], ps.h[i], ps.cost[i], static_cast<double>(ps.level[i])});
  }
  return out;
}

template <int Dim>
MergeStats adopt(ParticleSet<Dim>& ps, const Params& p, const Walls<Dim>& walls, const TaitEos& eos,
                 const std::vector<double>& all, std::uint64_t& next_origin) {
  using V = Vec<Dim>;
  constexpr int kGroup = 1 << Dim;
  constexpr int kRec = kOrphanDoubles<Dim>;
  struct Rec {
    std::uint64_t id;
    V x, v, a;
    double m, rho, drho, h, cost;
    int level;
  };
  std::vector<Rec> r(all.size() / kRec);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double* q = &all[kRec * k];
    std::memcpy(&r[k].id, q, sizeof r[k].id);
    for (int d = 0; d < Dim; ++d) {
      r[k].x[d] = q[1 + d];
      r[k].v[d] = q[1 + Dim + d];
      r[k].a[d] = q[1 + 2 * Dim + d];
    }
    const double* t = q + 1 + 3 * Dim;
    r[k].m = t[0];
    r[k].rho = t[1];
    r[k].drho = t[2];
    r[k].h = t[3];
    r[k].cost = t[4];
    r[k].level = static_cast<int>(t[5]);
  }
  // Every rank holds the same list: sorted by id, grouped greedily in that
  // order, the same groups everywhere.
  std::sort(r.begin(), r.end(), [](const Rec& a, const Rec& b) { return a.id < b.id; });
  // Buckets of side 2 h_max (the largest h among the records): a partner
  // lies within 2 h_P <= 2 h_max of the first member.
  double hb = 0;
  for (const Rec& q : r) hb = std::max(hb, parent_h(p, q.h));
  const double side = 2.0 * std::max(hb, 1e-300);
  using Key = std::array<std::int64_t, Dim>;
  auto key = [&](const V& x) {
    Key c;
    for (int d = 0; d < Dim; ++d)
      c[static_cast<std::size_t>(d)] = static_cast<std::int64_t>(std::floor((x[d] - walls.lower[d]) / side));
    return c;
  };
  std::map<Key, std::vector<std::size_t>> grid;
  for (std::size_t k = 0; k < r.size(); ++k) grid[key(r[k].x)].push_back(k);
  Key nbk;  // buckets per axis (the periodic wrap of a bucket index)
  for (int d = 0; d < Dim; ++d)
    nbk[static_cast<std::size_t>(d)] =
        static_cast<std::int64_t>(std::ceil((walls.upper[d] - walls.lower[d]) / side));

  std::unordered_map<std::uint64_t, std::size_t> mine;  // owned index by id
  for (std::size_t i = 0; i < ps.n_owned; ++i) mine.emplace(ps.id[i], i);

  MergeStats stats;
  std::vector<char> used(r.size(), 0), remove(ps.n_owned, 0);
  std::vector<Made<Dim>> made;
  std::vector<std::pair<double, std::size_t>> cand;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (used[k]) continue;
    const Rec& f = r[k];
    const double hP = parent_h(p, f.h);
    cand.clear();
    const Key c0 = key(f.x);
    int stencil = 1;
    for (int d = 0; d < Dim; ++d) stencil *= 3;
    for (int t = 0; t < stencil; ++t) {
      Key cb = c0;
      for (int d = 0, u = t; d < Dim; ++d, u /= 3) {
        const auto a = static_cast<std::size_t>(d);
        cb[a] += u % 3 - 1;
        if (walls.periodic(d)) cb[a] = (cb[a] % nbk[a] + nbk[a]) % nbk[a];
      }
      const auto it = grid.find(cb);
      if (it == grid.end()) continue;
      for (const std::size_t q : it->second) {
        if (q == k || used[q] || r[q].h != f.h || r[q].m != f.m || r[q].level != f.level) continue;
        const double d = min_image<Dim>(r[q].x - f.x, walls).norm();
        if (d <= 2.0 * hP) cand.emplace_back(d, q);
      }
    }
    if (cand.size() < kGroup - 1) continue;
    // The 2^Dim - 1 nearest (ties by id order: q is the index in the sorted list).
    std::sort(cand.begin(), cand.end());
    std::array<std::size_t, kGroup> g;
    g[0] = k;
    for (int q = 1; q < kGroup; ++q)
      g[static_cast<std::size_t>(q)] = cand[static_cast<std::size_t>(q - 1)].second;
    std::sort(g.begin(), g.end());
    const Rec& r0 = r[g[0]];
    std::array<Member<Dim>, kGroup> mem;
    for (std::size_t d = 0; d < kGroup; ++d) {
      const Rec& q = r[g[d]];
      mem[d] = {q.x, q.v, q.a, q.m, q.rho, q.drho, q.cost};
    }
    const Merged<Dim> merged = combine<Dim>(mem, hP, walls);
    if (!merged.near || meets_criterion<Dim>(p, merged.x, merged.v)) continue;
    for (const std::size_t q : g) used[q] = 1;
    if (next_origin > ids::kOriginMask<Dim>)
      throw std::runtime_error("refine::adopt: no fresh original id left (2^40 used)");
    const std::uint64_t id = next_origin++;  // the same on every rank: the same list, the same order
    for (const std::size_t q : g) {
      const auto it = mine.find(r[q].id);
      if (it != mine.end()) remove[it->second] = 1;
    }
    const auto own0 = mine.find(r0.id);
    if (own0 == mine.end()) continue;  // another rank creates it
    made.push_back({own0->second, id, hP, merged});
  }
  apply<Dim>(ps, made, remove, eos, stats);
  return stats;
}

template std::vector<double> pack_orphans<2>(const ParticleSet<2>&, const std::vector<std::uint64_t>&);
template MergeStats adopt<2>(ParticleSet<2>&, const Params&, const Walls<2>&, const TaitEos&,
                             const std::vector<double>&, std::uint64_t&);
template std::vector<double> pack_orphans<3>(const ParticleSet<3>&, const std::vector<std::uint64_t>&);
template MergeStats adopt<3>(ParticleSet<3>&, const Params&, const Walls<3>&, const TaitEos&,
                             const std::vector<double>&, std::uint64_t&);
template std::uint64_t update_calm<2>(ParticleSet<2>&, const Params&, int);
template MergeStats merge<2>(ParticleSet<2>&, const Params&, const Walls<2>&, const TaitEos&);
template std::uint64_t update_calm<3>(ParticleSet<3>&, const Params&, int);
template MergeStats merge<3>(ParticleSet<3>&, const Params&, const Walls<3>&, const TaitEos&);

}  // namespace sph::refine
