// The pressure term of the momentum equation (docs/method.md):
//   symmetric   dv_i/dt -= sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij
//               (Pi_ij from the viscosity term, in the same bracket)
//   corrected   (kernel_correction) for the particles with a full support
//               (src/pair/support.hpp: Shepard sum sum_j V_j W(x_i - x_j, h_j) >= 0.95)
//               dv_i/dt -= (1/rho_i) sum_j V_j (p_j - p_i) L_i grad_i W_ij,
//               L_i = [sum_j V_j x_ji (x) grad_i W_ij]^-1 (Bonet & Lok 1999): exact for
//               a linear pressure field on any arrangement and across a jump of h;
//               momentum is then conserved only to the order of the correction.
//               The free surface keeps the symmetric form (its p_i term is the surface
//               condition), or with kernel_correction.surface = tangential (Shepard sum
//               in [0.5, 0.95), det L_i^-1 >= 0.25) the symmetric form's part along the
//               surface normal n_i and the corrected form's part along the surface:
//                 a_p = n (n . a_sym) + (I - n n^T) (-(1/rho_i) sum_j V_j (p_j - p_i) L_i grad_i W_ij)
//               The viscous bracket -sum_j m_j Pi_ij grad_i W_ij is kept as it is.
#pragma once

#include "src/pair/context.hpp"
#include "src/pair/support.hpp"

namespace sph {

/// kernel_correction.surface: the pressure term near the free surface.
enum class CorrectionSurface { Symmetric, Tangential };

/// kernel_correction.*: the corrected form on (enabled) and its surface form.
struct KernelCorrectionParams {
  bool enabled = false;
  CorrectionSurface surface = CorrectionSurface::Symmetric;
};

namespace pair {

template <int Dim>
struct SymmetricPressure : Term<Dim> {
  using typename Term<Dim>::Sum;
  explicit SymmetricPressure(const KernelCorrectionParams&) {}
  static bool enabled(const KernelCorrectionParams& p) { return !p.enabled; }

  void interact(const Self<Dim>& i, const Neighbour<Dim>& n, const Entries<Dim>& e, Sums<Dim>& s,
                Sum&) const {
    s.acc -= (n.mj * (i.pr + e.pr[n.j] + n.Pi) * n.F) * n.dx;
  }
};

template <int Dim>
struct CorrectedPressure : Term<Dim> {
  using V = Vec<Dim>;
  struct Sum {
    double p_i = 0.0;
    V acc_p = V::Zero();   ///< the symmetric form's pressure part
    V grad_p = V::Zero();  ///< sum_j V_j (p_j - p_i) grad_i W_ij
  };
  explicit CorrectedPressure(const KernelCorrectionParams&) {}
  static bool enabled(const KernelCorrectionParams& p) { return p.enabled; }

  void prepare(const ParticleSet<Dim>&, const Entries<Dim>&, const Context<Dim>& ctx) {
    support_ = ctx.support;
  }
  void begin(const Self<Dim>& i, const Entries<Dim>& e, Sum& own) const { own.p_i = e.p[i.i]; }
  void interact(const Self<Dim>& i, const Neighbour<Dim>& n, const Entries<Dim>& e, Sums<Dim>& s,
                Sum& own) const {
    own.acc_p -= (n.mj * (i.pr + e.pr[n.j]) * n.F) * n.dx;
    s.acc -= (n.mj * n.Pi * n.F) * n.dx;
    own.grad_p += (n.mj / e.rho[n.j] * (e.p[n.j] - own.p_i) * n.F) * n.dx;
  }
  void finish(const Self<Dim>& i, const Entries<Dim>&, Sums<Dim>& s, Sum& own, ParticleSet<Dim>&) const {
    const auto form = support_->form(i.i);
    if (form == PressureForm::Full) {
      s.grad_p = support_->L(i.i) * own.grad_p;
      s.corrected = true;
      s.acc -= s.grad_p / i.rho;
    } else if (form == PressureForm::Surface) {
      // The normal part of the symmetric form (the surface condition), the
      // tangential part of the corrected one.
      const V nrm = support_->normal(i.i);
      const V a_corr = -(support_->L(i.i) * own.grad_p) / i.rho;
      s.acc += nrm.dot(own.acc_p) * nrm + (a_corr - nrm.dot(a_corr) * nrm);
    } else {
      s.acc += own.acc_p;
    }
  }

 private:
  const SupportPass<Dim>* support_ = nullptr;
};

}  // namespace pair
}  // namespace sph
