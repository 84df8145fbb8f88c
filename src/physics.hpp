// The pair loop: one gather-style driver that applies the case's pair terms
// (src/pair/, one file each) over the cell list. docs/method.md states every
// term's equation; docs/developer.md says how to add one.
//
// For every owned particle i, summed over neighbours j (fluid, halo, ghost)
// in the cell list's fixed (cell, id) order, with W_ij = W(x_i - x_j, h_ij),
// h_ij = (h_i + h_j)/2, grad_i W_ij = x_ij F(r_ij, h_ij): continuity, density
// diffusion, artificial viscosity, the pressure term (symmetric or corrected),
// laminar viscosity, gravity, wall repulsion and particle shifting, each a
// term with its pair contribution and its per-particle finish.
//
// The terms a case selects are composed once per run (Slots below: one slot
// per physical choice, a std::variant of its alternatives); one evaluation
// visits the variants once, so the loop is compiled for each combination and
// no option is tested per pair.
//
// One evaluation has three phases, in this order (app/runner.cpp
// Runner::evaluate):
//   prepare(ps, cells, eos, g)   per-entry values (p/rho^2, c), the support pass
//   density_gradient(ps)         Antuono's diffusion only: the first pass; the
//                                caller then shares ps.grad_rho with the halo
//                                copies and the wall ghosts
//   forces(ps)                   the pair terms: a, drho (and the shift), the
//                                particle's cost, the time-step limits
#pragma once

#include <omp.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>
#include <variant>
#include <vector>

#include "src/cell_list.hpp"
#include "src/eos.hpp"
#include "src/kernel.hpp"
#include "src/pair/artificial_viscosity.hpp"
#include "src/pair/body_force.hpp"
#include "src/pair/context.hpp"
#include "src/pair/continuity.hpp"
#include "src/pair/density_diffusion.hpp"
#include "src/pair/laminar_viscosity.hpp"
#include "src/pair/params.hpp"
#include "src/pair/pressure.hpp"
#include "src/pair/shifting.hpp"
#include "src/pair/support.hpp"
#include "src/pair/wall_repulsion.hpp"
#include "src/particles.hpp"

namespace sph {

namespace pair {

/// A slot of the term list: the alternatives a case chooses between, built
/// from the member `Member` of PhysicsParams (nullptr: a term without
/// parameters, always on).
template <auto Member, class... Alternatives>
struct Slot {
  using Variant = std::variant<Alternatives...>;
  static Variant make(const PhysicsParams& p) {
    if constexpr (sizeof...(Alternatives) == 1) {
      if constexpr (std::is_same_v<decltype(Member), std::nullptr_t>)
        return Variant(std::in_place_index<0>);
      else
        return Variant(std::in_place_index<0>, p.*Member);
    } else {
      return pick<0>(p.*Member);
    }
  }

 private:
  /// The one alternative after the first (the "none" one) that the case
  /// enables, or the first.
  template <std::size_t I, class P>
  static Variant pick(const P& params) {
    if constexpr (I + 1 < sizeof...(Alternatives)) {
      using A = std::variant_alternative_t<I + 1, Variant>;
      if (A::enabled(params)) return Variant(std::in_place_index<I + 1>, params);
      return pick<I + 1>(params);
    } else {
      return Variant(std::in_place_index<0>, params);
    }
  }
};

}  // namespace pair

template <int Dim>
class PairLoop {
 public:
  using V = Vec<Dim>;
  using Kernel = CubicSpline<Dim>;

  /// The term list, in the order their sums are taken (the order is part of
  /// every result, to the last bit: the viscosity sets Pi_ij before the
  /// pressure term reads it; the pressure form's finish, then gravity, then
  /// the wall repulsion add to dv/dt). A new term is one line here, in a slot
  /// of its own (doubling the loop's instantiations) or as an alternative of
  /// an existing one.
  using Slots = std::tuple<
      pair::Slot<nullptr, pair::Continuity<Dim>>,
      pair::Slot<
          &PhysicsParams::diffusion, pair::NoTerm<Dim>, pair::DensityDiffusion<Dim, Diffusion::Molteni>,
          pair::DensityDiffusion<Dim, Diffusion::Fourtakas>, pair::DensityDiffusion<Dim, Diffusion::Antuono>>,
      pair::Slot<&PhysicsParams::viscosity, pair::NoTerm<Dim>, pair::ArtificialViscosity<Dim>>,
      pair::Slot<&PhysicsParams::correction, pair::SymmetricPressure<Dim>, pair::CorrectedPressure<Dim>>,
      pair::Slot<&PhysicsParams::laminar, pair::NoTerm<Dim>, pair::LaminarViscosity<Dim>>,
      pair::Slot<nullptr, pair::BodyForce<Dim>>,
      pair::Slot<&PhysicsParams::repulsion, pair::WallRepulsion<Dim>>,
      pair::Slot<&PhysicsParams::shifting, pair::NoTerm<Dim>, pair::Shifting<Dim>>>;

  explicit PairLoop(const PhysicsParams& phys = {})
      : phys_(phys), terms_(make_terms(std::make_index_sequence<std::tuple_size_v<Slots>>{})) {}

  /// Selects the case's terms (once per run; again when the parameters change).
  void configure(const PhysicsParams& phys) {
    phys_ = phys;
    terms_ = make_terms(std::make_index_sequence<std::tuple_size_v<Slots>>{});
  }
  const PhysicsParams& params() const { return phys_; }

  /// Phase 1. The per-entry values the terms derive from the density (p/rho^2,
  /// the sound speed), the support pass where a term needs it, every term's
  /// own preparation. ps holds the owned, halo and ghost entries with x, v,
  /// rho, p, m, h set; `cells` was built on them.
  void prepare(const ParticleSet<Dim>& ps, const CellList<Dim>& cells, const TaitEos& eos, const V& g) {
    const std::size_t n = ps.size();
    pr_.resize(n);
    c_.resize(n);
    const auto& ord = cells.order();
    if constexpr (kOrderedX) xo_.resize(n);
#pragma omp parallel for schedule(static)
    for (std::int64_t kk = 0; kk < static_cast<std::int64_t>(n); ++kk) {
      const auto i = static_cast<std::size_t>(kk);
      pr_[i] = ps.p[i] / (ps.rho[i] * ps.rho[i]);
      c_[i] = eos.sound_speed(ps.rho[i]);
      if constexpr (kOrderedX) xo_[i] = ps.x[ord[i]];
    }
    cells_ = &cells;
    const bool normals = phys_.shifting.enabled && phys_.shifting.free_surface == ShiftSurface::Tangential;
    if (phys_.correction.enabled || normals)
      support_.run(ps, cells, phys_.correction.enabled,
                   phys_.correction.surface == CorrectionSurface::Tangential, normals);
    entries_ = entries(ps);
    const pair::Context<Dim> ctx{&eos, g, &support_, phys_.h_over_dx};
    std::apply(
        [&](auto&... slot) { (std::visit([&](auto& t) { t.prepare(ps, entries_, ctx); }, slot), ...); },
        terms_);
  }

  /// Whether phase 2 is needed (Antuono's diffusion).
  bool needs_density_gradient() const { return phys_.diffusion.model == Diffusion::Antuono; }
  /// Phase 2: Antuono's renormalised density gradient of the owned particles
  /// into ps.grad_rho (src/pair/density_diffusion.hpp). The caller then fills
  /// it for the halo and ghost entries, without changing their number or order.
  void density_gradient(ParticleSet<Dim>& ps) const { pair::density_gradient(ps, *cells_); }

  /// Phase 3: a and drho of the owned particles (and the shift, and the
  /// cost), from all entries. Returns the local time-step limits.
  StepLimits forces(ParticleSet<Dim>& ps);  // src/physics.cpp

  /// Kernel correction: whether owned particle i took the corrected pressure
  /// form at the last evaluation (a full support).
  bool corrected(std::size_t i) const {
    return phys_.correction.enabled && support_.form(i) == pair::PressureForm::Full;
  }
  /// Whether owned particle i took the surface form (kernel_correction.surface).
  bool surface_corrected(std::size_t i) const {
    return phys_.correction.enabled && support_.form(i) == pair::PressureForm::Surface;
  }
  /// The unit surface normal of owned particle i at the last evaluation
  /// (zero with a full support or without a surface option).
  V surface_normal(std::size_t i) const { return support_.normal(i); }

 private:
  template <class>
  struct VariantsOf;
  template <class... S>
  struct VariantsOf<std::tuple<S...>> {
    using type = std::tuple<typename S::Variant...>;
  };
  /// One variant per slot: the case's chosen alternative of each.
  using Terms = typename VariantsOf<Slots>::type;

  template <std::size_t... I>
  Terms make_terms(std::index_sequence<I...>) const {
    return Terms(std::tuple_element_t<I, Slots>::make(phys_)...);
  }

  /// 3D: a copy of the positions in (cell, id) order for the candidate
  /// test, so that the fields of a candidate are read only once it is a
  /// neighbour. In 3D the loop ran 6 % slower without it (0.81 M against
  /// 0.87 M particle-steps/s, bench_throughput --dimension 3); in 2D the
  /// copy (16 B per entry) would take the 230,400-particle dam break above
  /// 300 B per particle for a 4 % gain (docs/performance.md).
  static constexpr bool kOrderedX = Dim == 3;

  pair::Entries<Dim> entries(const ParticleSet<Dim>& ps) const {
    pair::Entries<Dim> e;
    e.x = ps.x.data();
    e.v = ps.v.data();
    e.vvisc = ps.vvisc.data();
    e.grad_rho = ps.grad_rho.data();
    e.m = ps.m.data();
    e.h = ps.h.data();
    e.rho = ps.rho.data();
    e.p = ps.p.data();
    e.pr = pr_.data();
    e.c = c_.data();
    e.n_owned = static_cast<std::uint32_t>(ps.n_owned);
    e.n_local = static_cast<std::uint32_t>(ps.n_local());
    return e;
  }

  /// The loop, composed of the terms T... (in the order of Slots);
  /// src/physics.cpp.
  template <class... T>
  StepLimits run(ParticleSet<Dim>& ps, T&... terms);

  /// f(term, its sum) for every term, in the order of the list.
  template <std::size_t... I, class F, class TL, class Own>
  static void each_term(std::index_sequence<I...>, F&& f, const TL& tl, Own& own) {
    (f(std::get<I>(tl), std::get<I>(own)), ...);
  }

  /// One thread's stencil cache (a few radii: one per pair of levels) and
  /// range buffer.
  struct Scratch {
    std::array<typename CellList<Dim>::Stencil, 8> stencils;
    int next = 0;
    std::vector<typename CellList<Dim>::Range> buf;
  };
  /// The cached stencil of radius R for this cell size, made if missing
  /// (the oldest of the cache replaced); buf grown to its size.
  const typename CellList<Dim>::Stencil& stencil(Scratch& sc, double R, double cell) const;

  PhysicsParams phys_;
  Terms terms_;
  pair::SupportPass<Dim> support_;
  pair::Entries<Dim> entries_{};
  std::vector<Scratch> scratch_;
  const CellList<Dim>* cells_ = nullptr;
  std::vector<double> pr_, c_;  ///< per entry: p/rho^2, sound speed
  std::vector<V> xo_;           ///< 3D: positions in (cell, id) order (kOrderedX)
};

// The loop is compiled once, for both dimensions, in src/physics.cpp.
extern template class PairLoop<2>;
extern template class PairLoop<3>;

}  // namespace sph
