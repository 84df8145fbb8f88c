// Particle shifting (Sun et al. 2017, delta+-SPH; docs/method.md, "Particle
// shifting"): after the closing kick the positions move by
//   dr_i = -A (2 h_i)^2 sum_j (1 + R (W(r_ij, h_j) / W(d_j, h_j))^4) grad_i W(x_ij, h_j) V_j,
// d_j = h_j / (h/dx) the neighbour's spacing, R = particle_shifting.tensile, for particles with a
// full support (src/pair/support.hpp); near the free surface, with
// particle_shifting.free_surface = tangential, by the part of dr tangential to
// the surface (normal from the support pass), else not at all; |dr| <= 0.1 h_i.
// Each neighbour's own kernel: its concentration sum_j V_j W(x - x_j, h_j) is
// ~1 across a jump of h too (the kernels tile), where the mean-h sum is not and
// would shift forever. Next to a neighbour of another h (a refinement interface)
// dr is scaled by particle_shifting.interface. With correct_density (and the
// corrected pressure form) the half-step density follows the particle to first
// order: rho += dr . grad rho, grad rho = (L_i grad p) / c_i^2.
#pragma once

#include <cmath>
#include <memory>
#include <vector>

#include "src/kernel.hpp"
#include "src/pair/context.hpp"
#include "src/pair/support.hpp"

namespace sph {

/// particle_shifting.free_surface: the shift near the free surface.
enum class ShiftSurface { None, Tangential };

/// particle_shifting.*: on or off, the coefficient A, the surface form, the
/// interface factor, the density correction.
struct ShiftingParams {
  bool enabled = false;
  double coefficient = 0.0;
  ShiftSurface free_surface = ShiftSurface::None;
  double interface = 1.0;
  bool correct_density = false;
  double tensile = 0.0;  ///< R of the tensile term (Sun et al. 2017: 0.2)
};

namespace pair {

template <int Dim>
struct Shifting : Term<Dim> {
  using V = Vec<Dim>;
  using Kernel = CubicSpline<Dim>;
  /// |dr| <= kMax h_i.
  static constexpr double kMax = 0.1;
  struct Sum {
    double shepard = 0.0;
    V gradC = V::Zero();
    bool interface = false;  ///< a neighbour of another h in the sum
  };
  /// The shifting's own-h sums reach 2 h_j (beyond 2 h_ij where h_j > h_i).
  static constexpr bool kOwnSupport = true;

  explicit Shifting(const ShiftingParams& p) : p_(p), wd_(std::make_shared<std::vector<double>>()) {}
  static bool enabled(const ShiftingParams& p) { return p.enabled; }

  void prepare(const ParticleSet<Dim>& ps, const Entries<Dim>&, const Context<Dim>& ctx) {
    // The tensile term's W(d_j, h_j): once per entry.
    wd_->resize(ps.size());
    for (std::size_t k = 0; k < ps.size(); ++k) (*wd_)[k] = Kernel::W(ps.h[k] / ctx.h_over_dx, ps.h[k]);
    wd_at_ = wd_->data();
    support_ = ctx.support;
  }
  void candidate(const Self<Dim>& i, std::uint32_t j, const V& dx, double r2, const Entries<Dim>& e,
                 Sum& own) const {
    const double hj = e.h[j];
    if (r2 < 4.0 * hj * hj) {
      const double rj = std::sqrt(r2), Vj = e.m[j] / e.rho[j];
      const double w = Kernel::W(rj, hj);
      const double t = w / wd_at_[j];
      own.shepard += w * Vj;
      own.interface = own.interface || hj != i.h;
      own.gradC += ((1.0 + p_.tensile * t * t * t * t) * Kernel::F(rj, hj) * Vj) * dx;
    }
  }
  void finish(const Self<Dim>& i, const Entries<Dim>& e, Sums<Dim>& s, Sum& own, ParticleSet<Dim>& ps) const {
    // Full support only (Shepard sum incl. the particle itself): the free
    // surface and splashes are not shifted, unless the surface form is on.
    const double hi = i.h;
    own.shepard += Kernel::W(0.0, hi) * e.m[i.i] / i.rho;
    V dr = V::Zero();
    if (own.shepard >= kFullSupport) {
      dr = (-p_.coefficient * 4.0 * hi * hi) * own.gradC;
    } else if (p_.free_surface == ShiftSurface::Tangential && own.shepard >= kSurfaceMin) {
      // Near the free surface: the tangential part only, so that the surface
      // layers are regularised along it without being pushed out.
      const V nrm = support_->normal(i.i);
      dr = (-p_.coefficient * 4.0 * hi * hi) * (own.gradC - own.gradC.dot(nrm) * nrm);
    }
    const double len = dr.norm(), cap = kMax * hi;
    if (len > cap) dr *= cap / len;
    // At a refinement interface no arrangement makes the two lattices'
    // concentration uniform: a full shift there never vanishes and drifts
    // particles across the interface (docs/validation/tank_at_rest_long.md,
    // "Where and why it differs").
    if (own.interface) dr *= p_.interface;
    ps.shift[i.i] = dr;
    // Into the half-step density the closing kick starts from: the density
    // and the position (x += dr after that kick) move together.
    if (p_.correct_density && s.corrected) ps.rhoh[i.i] += dr.dot(s.grad_p) / (i.c * i.c);
  }

 private:
  ShiftingParams p_;
  /// The tensile term's W(d_j, h_j) per entry; the loop's copies of the
  /// term share it.
  std::shared_ptr<std::vector<double>> wd_;
  const double* wd_at_ = nullptr;
  const SupportPass<Dim>* support_ = nullptr;
};

}  // namespace pair
}  // namespace sph
