// What every pair term sees: the entries' fields, the owned particle i being
// summed, one neighbour j, and the sums the terms share. The loop that
// composes the terms is src/physics.hpp (PairLoop); each term is one file of
// src/pair/ (docs/developer.md, "Adding a pair term").
//
// A term is a class derived from Term<Dim> that hides the hooks it uses:
//   Sum                        its own per-particle accumulators (default: none)
//   kOwnSupport                true: it also sees the pairs within the neighbour's
//                              own support 2 h_j before the h_ij test (candidate)
//   prepare(ps, e, ctx)        once per evaluation, before the loop (scratch per entry,
//                              what it needs of the context: g, c0, the support pass)
//   begin(i, e, own)           once per owned particle, before its neighbours
//   candidate(i, j, dx, r2, e, own)   every entry j with r2 < (2 H)^2 (kOwnSupport only)
//   interact(i, n, e, sums, own)      every neighbour with r_ij < 2 h_ij, in (cell, id) order
//   finish(i, e, sums, own, ps)       once per owned particle, after its neighbours
//   limits(ps, lim)            after the loop: its own time-step limit
// a constructor from its own parameter struct (once per run; see the term's
// file), and, where a case chooses between alternatives, a static
// `enabled(const Params&)` saying whether the case selects it.
// The hooks of the terms run in the order of the term list (PairLoop::Slots):
// the order fixes the order of every floating-point sum, so a reordering changes
// results in the last bits.
#pragma once

#include <cstddef>
#include <cstdint>

#include "src/eos.hpp"
#include "src/particles.hpp"
#include "src/vec.hpp"

namespace sph {

/// Time-step limits gathered by the pair loop (local to a rank).
struct StepLimits {
  double dt_cv = 1e300;     ///< min_i h_i / (c_i + max_j |mu_ij|)   (Monaghan 1992)
  double dt_force = 1e300;  ///< min_i sqrt(h_i / |a_i|)
  double dt_visc = 1e300;   ///< min_i h_i^2 / nu   (laminar viscosity only)
};

namespace pair {

/// The fields of every entry (owned, halo copy, wall ghost) that the terms
/// read, as raw pointers into the ParticleSet and the loop's per-entry values:
/// entry j's value is f[j]. Wall ghosts are the entries [n_local, size()).
template <int Dim>
struct Entries {
  using V = Vec<Dim>;
  const V *x, *v;
  const V* vvisc;     ///< the wall ghosts' viscous velocity, index j - n_local
  const V* grad_rho;  ///< Antuono's renormalised density gradient (when it is on)
  const double *m, *h, *rho, *p;
  const double* pr;  ///< p / rho^2, once per entry
  const double* c;   ///< sound speed, once per entry
  std::uint32_t n_owned, n_local;

  /// The velocity that enters the viscous terms: v, or a wall ghost's
  /// viscous velocity (no-slip walls, src/boundary.hpp).
  const V& viscous_velocity(std::uint32_t j) const { return j >= n_local ? vvisc[j - n_local] : v[j]; }
};

/// Owned particle i as the loop reads it once, before its neighbours.
template <int Dim>
struct Self {
  std::uint32_t i;
  Vec<Dim> x, v;
  double h, ih;  ///< h_i and 1/h_i
  double rho, pr, c;
};

/// One neighbour j of i within 2 h_ij, with what every term shares; grad_i
/// W_ij = dx F (src/kernel.hpp).
template <int Dim>
struct Neighbour {
  std::uint32_t j;
  Vec<Dim> dx;  ///< x_i - x_j
  double r2, r;
  double hij;  ///< (h_i + h_j) / 2
  double F;
  Vec<Dim> vij;  ///< v_i - v_j
  double vdotx;  ///< v_ij . x_ij
  double mj;
  /// Pi_ij of the momentum equation's bracket, -sum_j m_j (p_i/rho_i^2 +
  /// p_j/rho_j^2 + Pi_ij) grad_i W_ij: set by a viscosity term, read by the
  /// pressure term (one bracket, as in Monaghan 1992: the order of the sum
  /// is part of the result); 0 without artificial viscosity.
  double Pi = 0.0;
};

/// The sums of owned particle i that several terms add to; the loop writes
/// them to ps.a and ps.drho after every term's finish.
template <int Dim>
struct Sums {
  Vec<Dim> acc = Vec<Dim>::Zero();  ///< dv_i/dt
  double drho = 0.0;                ///< drho_i/dt
  double mu_max = 0.0;              ///< max_j |mu_ij| of the artificial viscosity (the CFL limit)
  /// The corrected pressure gradient L_i sum_j V_j (p_j - p_i) grad_i W_ij
  /// where the pressure term took its corrected form (`corrected`), for
  /// the shift's density correction; zero elsewhere.
  Vec<Dim> grad_p = Vec<Dim>::Zero();
  bool corrected = false;
};

template <int Dim>
class SupportPass;

/// What a term may need of the evaluation besides the entries.
template <int Dim>
struct Context {
  const TaitEos* eos;
  Vec<Dim> g;                       ///< gravity [m/s^2]
  const SupportPass<Dim>* support;  ///< the support pass (src/pair/support.hpp), when it ran
  double h_over_dx;                 ///< a particle's spacing is h / h_over_dx
};

/// The base of every term: hooks that do nothing, hidden by the term's own.
template <int Dim>
struct Term {
  using V = Vec<Dim>;
  struct Sum {};
  static constexpr bool kOwnSupport = false;
  void prepare(const ParticleSet<Dim>&, const Entries<Dim>&, const Context<Dim>&) {}
  template <class S>
  void begin(const Self<Dim>&, const Entries<Dim>&, S&) const {}
  template <class S>
  void candidate(const Self<Dim>&, std::uint32_t, const V&, double, const Entries<Dim>&, S&) const {}
  template <class S>
  void interact(const Self<Dim>&, const Neighbour<Dim>&, const Entries<Dim>&, Sums<Dim>&, S&) const {}
  template <class S>
  void finish(const Self<Dim>&, const Entries<Dim>&, Sums<Dim>&, S&, ParticleSet<Dim>&) const {}
  void limits(const ParticleSet<Dim>&, StepLimits&) const {}
};

/// A slot's "none of these": selected when no other alternative is.
template <int Dim>
struct NoTerm : Term<Dim> {
  template <class P>
  explicit NoTerm(const P&) {}
  template <class P>
  static bool enabled(const P&) {
    return true;
  }
};

}  // namespace pair
}  // namespace sph
