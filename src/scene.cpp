#include "src/scene.hpp"

#include <cmath>
#include <numbers>

#include "src/kernel.hpp"

namespace sph {

namespace {
/// A lattice point at distance r from a circle's (sphere's) centre is one of its particles.
bool in_lattice_disc(double r, const BlockSpec& b) { return r <= b.radius - 0.5 * b.dx + 1e-12 * b.dx; }
}  // namespace

TaitEos make_eos(const CaseConfig& c) {
  TaitEos e{c.rho0, c.c0, c.gamma};
  if (c.negative_pressure == NegativePressure::Clamp) e.p_min = 0.0;
  return e;
}

bool block_has_particles(const BlockSpec& b) {
  // A lattice disc holds its centre point, or no point: the others are dx or more away.
  return b.shape == BlockSpec::Shape::Rectangle || b.layout == BlockSpec::Layout::Rings ||
         in_lattice_disc(0.0, b);
}

double estimate_block_count(const CaseConfig& c) {
  const double edge = CubicSpline<2>::support * max_smoothing_length(c) * c.decomposition.block_cells;
  double blocks = 1;
  for (std::size_t d = 0; d < c.lower.size(); ++d)
    blocks *= std::max(1.0, std::ceil((c.upper[d] - c.lower[d]) / edge));
  return blocks;
}

double max_smoothing_length(const CaseConfig& c) {
  double h = 0;
  for (const auto& b : c.blocks) h = std::max(h, c.h_over_dx * b.dx / std::ldexp(1.0, b.split));
  return h;
}

double estimate_particle_count(const CaseConfig& c) {
  const std::size_t D = static_cast<std::size_t>(c.dimension);
  double n = 0;
  for (const auto& b : c.blocks) {
    double k = 1;
    if (b.shape == BlockSpec::Shape::Rectangle) {
      for (std::size_t d = 0; d < D; ++d) k *= std::max(1.0, std::round((b.upper[d] - b.lower[d]) / b.dx));
    } else {
      const double r = b.radius / b.dx;
      k = D == 2 ? std::numbers::pi * r * r : 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }
    n += k * std::ldexp(1.0, static_cast<int>(D) * b.split);
  }
  return n;
}

namespace {
/// Number of lattice points of spacing dx across a length L: the paper's
/// spacings are rounded (25/30 = 0.833334), so round rather than truncate.
std::int64_t lattice_count(double L, double dx) {
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(L / dx)));
}
}  // namespace

template <int Dim>
void enumerate_scene(const CaseConfig& c, const TaitEos& eos,
                     const std::function<void(const SceneParticle<Dim>&)>& f) {
  using V = Vec<Dim>;
  V g;
  for (int d = 0; d < Dim; ++d) g[d] = c.gravity[static_cast<std::size_t>(d)];
  std::uint64_t next_id = 0;
  for (const auto& b : c.blocks) {
    // A particle of the lattice, statically split b.split times: four
    // quarters at +-d/4 per axis (the lattice of half the spacing), m/4, h/2.
    const std::function<void(const SceneParticle<Dim>&, double, int)> emit = [&](const SceneParticle<Dim>& p,
                                                                                 double d, int splits) {
      if (splits == 0) {
        SceneParticle<Dim> q = p;
        q.id = next_id++;
        q.level = b.level;
        f(q);
        return;
      }
      for (int k = 0; k < (1 << Dim); ++k) {
        SceneParticle<Dim> q = p;
        for (int a = 0; a < Dim; ++a) q.x[a] += ((k >> (Dim - 1 - a)) & 1 ? 0.25 : -0.25) * d;
        q.m = 0.25 * p.m;
        if constexpr (Dim == 3) q.m = 0.125 * p.m;
        q.h = 0.5 * p.h;
        emit(q, 0.5 * d, splits - 1);
      }
    };
    V vel;
    for (int d = 0; d < Dim; ++d) vel[d] = b.velocity[static_cast<std::size_t>(d)];
    const double h = c.h_over_dx * b.dx;
    double dV = 1;
    for (int d = 0; d < Dim; ++d) dV *= b.dx;
    if (b.shape == BlockSpec::Shape::Rectangle) {
      V lo, top;
      IVec<Dim> n;
      std::int64_t total = 1;
      for (int d = 0; d < Dim; ++d) {
        lo[d] = b.lower[static_cast<std::size_t>(d)];
        top[d] = b.upper[static_cast<std::size_t>(d)];
        n[d] = lattice_count(top[d] - lo[d], b.dx);
        total *= n[d];
      }
      for (std::int64_t k = 0; k < total; ++k) {
        std::int64_t r = k;
        V x;
        for (int d = Dim - 1; d >= 0; --d) {  // last axis fastest
          const std::int64_t i = r % n[d];
          r /= n[d];
          x[d] = lo[d] + (static_cast<double>(i) + 0.5) * b.dx;
        }
        // Hydrostatic start: dp = rho |g| d(depth) below the block's top, along g.
        double p = 0;
        if (c.initial_pressure == InitialPressure::Hydrostatic) {
          double w = 0;  // rho0 |g| depth
          for (int d = 0; d < Dim; ++d) {
            const double surf = g[d] < 0 ? top[d] : lo[d];
            w += c.rho0 * g[d] * (x[d] - surf);
          }
          p = eos.hydrostatic_pressure(w);
        }
        const double rho = eos.density(p);
        emit(SceneParticle<Dim>{0, x, vel, c.rho0 * dV, rho, h, 0}, b.dx, b.split);
      }
    } else {
      V ctr;
      for (int d = 0; d < Dim; ++d) ctr[d] = b.center[static_cast<std::size_t>(d)];
      std::vector<V> pts;
      if (b.layout == BlockSpec::Layout::Rings && Dim == 2) {
        // Rings at radius k dx with 6k particles (k = 0 .. K), K dx + dx/2 ~ R.
        const auto K = std::max<std::int64_t>(0, std::llround(b.radius / b.dx - 0.5));
        for (std::int64_t k = 0; k <= K; ++k) {
          const std::int64_t nk = k == 0 ? 1 : 6 * k;
          for (std::int64_t i = 0; i < nk; ++i) {
            const double th = 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(nk);
            V x = ctr;
            x[0] += static_cast<double>(k) * b.dx * std::cos(th);
            x[1] += static_cast<double>(k) * b.dx * std::sin(th);
            pts.push_back(x);
          }
        }
      } else {
        const auto K = static_cast<std::int64_t>(std::ceil(b.radius / b.dx));
        IVec<Dim> idx = IVec<Dim>::Constant(-K);
        while (true) {
          V x = ctr;
          for (int d = 0; d < Dim; ++d) x[d] += static_cast<double>(idx[d]) * b.dx;
          if (in_lattice_disc((x - ctr).norm(), b)) pts.push_back(x);
          int d = Dim - 1;
          while (d >= 0 && idx[d] == K) idx[d--] = -K;
          if (d < 0) break;
          ++idx[d];
        }
      }
      // Mass: the disc's area shared equally (rings) or the lattice cell.
      double area = std::numbers::pi * b.radius * b.radius;
      if constexpr (Dim == 3) area *= 4.0 / 3.0 * b.radius;
      const double m = b.layout == BlockSpec::Layout::Rings ? c.rho0 * area / static_cast<double>(pts.size())
                                                            : c.rho0 * dV;
      for (const V& x : pts) emit(SceneParticle<Dim>{0, x, vel, m, c.rho0, h, 0}, b.dx, b.split);
    }
  }
}

template <int Dim>
void build_scene(const CaseConfig& c, const TaitEos& eos, ParticleSet<Dim>& ps,
                 const std::function<bool(const Vec<Dim>&)>& keep) {
  ps.drop_copies();
  enumerate_scene<Dim>(c, eos, [&](const SceneParticle<Dim>& s) {
    if (!keep(s.x)) return;
    const std::size_t k = ps.size();
    ps.resize(k + 1);
    ps.id[k] = s.id;
    ps.x[k] = s.x;
    ps.v[k] = s.v;
    ps.vh[k] = s.v;
    ps.rho[k] = s.rho;
    ps.rhoh[k] = s.rho;
    ps.p[k] = eos.pressure(s.rho);
    ps.m[k] = s.m;
    ps.h[k] = s.h;
    ps.level[k] = static_cast<std::uint8_t>(s.level);
    ps.kind[k] = static_cast<std::uint8_t>(Kind::Fluid);
    ps.a[k] = Vec<Dim>::Zero();
    ps.drho[k] = 0;
  });
  ps.n_owned = ps.size();
  ps.n_halo = 0;
}

template void enumerate_scene<2>(const CaseConfig&, const TaitEos&,
                                 const std::function<void(const SceneParticle<2>&)>&);
template void build_scene<2>(const CaseConfig&, const TaitEos&, ParticleSet<2>&,
                             const std::function<bool(const Vec<2>&)>&);
template void enumerate_scene<3>(const CaseConfig&, const TaitEos&,
                                 const std::function<void(const SceneParticle<3>&)>&);
template void build_scene<3>(const CaseConfig&, const TaitEos&, ParticleSet<3>&,
                             const std::function<bool(const Vec<3>&)>&);

}  // namespace sph
