// The support pass, per owned particle, before the pair loop (for the kernel
// correction of the pressure term and for the shift at the free surface;
// owned particles only, from owned, halo and ghost entries: no exchange):
//   S_i = sum_j V_j W(x_ij, h_j), each neighbour's own kernel and the particle
//         itself included (~1 across a jump of h, where the mean-h sum is not);
//   full support: S_i >= kFullSupport; near the free surface: S_i in
//         [kSurfaceMin, kFullSupport);
//   L_i = [sum_j V_j x_ji (x) grad_i W(x_ij, h_ij)]^-1 where it is used (det L_i^-1 >= 0.25);
//   n_i = -grad C_i / |grad C_i|, grad C_i = sum_j V_j grad_i W(x_ij, h_j), where
//         the support is not full (the unit surface normal; 0 elsewhere).
// Which pressure form a particle takes (src/pair/pressure.hpp): Full where its
// support is full and L_i invertible; Surface (with kernel_correction.surface)
// near the free surface where L_i is invertible and n_i defined; else Symmetric.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <vector>

#include "src/cell_list.hpp"
#include "src/kernel.hpp"
#include "src/pair/neighbours.hpp"
#include "src/particles.hpp"

namespace sph::pair {

/// Shepard sum at and above which a particle's support is full (the shift and
/// the corrected pressure form apply).
inline constexpr double kFullSupport = 0.95;
/// Shepard sum from which a particle counts as near the free surface (below:
/// a splash, a thin jet: neither the surface shift nor the surface form).
inline constexpr double kSurfaceMin = 0.5;

enum class PressureForm : std::uint8_t { Symmetric = 0, Full = 1, Surface = 2 };

template <int Dim>
class SupportPass {
 public:
  using V = Vec<Dim>;
  using M = Eigen::Matrix<double, Dim, Dim>;

  /// correction: compute L_i and the pressure form; surface_form: the
  /// Surface form where it applies; normals: n_i (the surface form and the
  /// shift's tangential surface form need them).
  void run(const ParticleSet<Dim>& ps, const CellList<Dim>& cells, bool correction, bool surface_form,
           bool normals) {
    using Kernel = CubicSpline<Dim>;
    const double *h = ps.h.data(), *m = ps.m.data(), *rho = ps.rho.data();
    const std::size_t n_owned = ps.n_owned;
    const bool kgc = correction, kgc_surface = correction && surface_form;
    const bool surface = normals || kgc_surface;
    if (kgc) {
      L_.resize(n_owned);
      form_.resize(n_owned);
    }
    if (surface) normal_.resize(n_owned);
    for_each_owned(ps, cells, [&](std::uint32_t i, auto&& each) {
      const double hi = h[i];
      M A = M::Zero();
      V gradC = V::Zero();
      double shep = Kernel::W(0.0, hi) * m[i] / rho[i];
      each(2.0 * cells.h_bound(ps.x[i]), [&](std::uint32_t j, const V& dx, double r2) {
        const double hj = h[j], Vj = m[j] / rho[j];
        if (r2 < 4.0 * hj * hj) {
          const double r = std::sqrt(r2);
          shep += Kernel::W(r, hj) * Vj;
          gradC += (Kernel::F(r, hj) * Vj) * dx;
        }
        const double hij = 0.5 * (hi + hj);
        if (kgc && r2 < 4.0 * hij * hij)
          A.noalias() -= ((Kernel::F(std::sqrt(r2), hij) * Vj) * dx) * dx.transpose();
      });
      const bool full = shep >= kFullSupport;
      const double len = gradC.norm();
      if (surface) normal_[i] = !full && len > 0 ? V(-gradC / len) : V(V::Zero());
      if (kgc) {
        const bool invertible = A.determinant() >= 0.25;
        form_[i] = full && invertible ? PressureForm::Full
                   : kgc_surface && !full && invertible && shep >= kSurfaceMin && len > 0
                       ? PressureForm::Surface
                       : PressureForm::Symmetric;
        L_[i] = form_[i] != PressureForm::Symmetric ? M(A.inverse()) : M(M::Identity());
      }
    });
  }

  PressureForm form(std::size_t i) const { return i < form_.size() ? form_[i] : PressureForm::Symmetric; }
  /// The correction matrix (the identity where the symmetric form).
  const M& L(std::size_t i) const { return L_[i]; }
  /// The unit surface normal (zero with a full support or when not computed).
  V normal(std::size_t i) const { return i < normal_.size() ? normal_[i] : V(V::Zero()); }

 private:
  std::vector<M> L_;
  std::vector<PressureForm> form_;
  std::vector<V> normal_;
};

}  // namespace sph::pair
