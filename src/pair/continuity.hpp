// Continuity: drho_i/dt = sum_j m_j v_ij . grad_i W_ij  (docs/method.md, "Weakly
// compressible SPH"). Every case has it.
#pragma once

#include "src/pair/context.hpp"

namespace sph::pair {

template <int Dim>
struct Continuity : Term<Dim> {
  using typename Term<Dim>::Sum;
  Continuity() = default;
  void interact(const Self<Dim>&, const Neighbour<Dim>& n, const Entries<Dim>&, Sums<Dim>& s, Sum&) const {
    s.drho += n.mj * n.vdotx * n.F;
  }
};

}  // namespace sph::pair
