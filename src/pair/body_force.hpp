// The body force: dv_i/dt += g. Every case has it (g may be zero).
#pragma once

#include "src/pair/context.hpp"

namespace sph::pair {

template <int Dim>
struct BodyForce : Term<Dim> {
  using typename Term<Dim>::Sum;
  BodyForce() = default;
  void prepare(const ParticleSet<Dim>&, const Entries<Dim>&, const Context<Dim>& ctx) { g_ = ctx.g; }
  void finish(const Self<Dim>&, const Entries<Dim>&, Sums<Dim>& s, Sum&, ParticleSet<Dim>&) const {
    s.acc += g_;
  }

 private:
  Vec<Dim> g_ = Vec<Dim>::Zero();
};

}  // namespace sph::pair
