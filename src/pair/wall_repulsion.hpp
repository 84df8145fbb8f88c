// Wall repulsion (Monaghan 1994's Lennard-Jones form with the soft exponents
// 4, 2; docs/method.md, "Boundaries"): along the inward normal of each wall
// plane,
//   dv_i/dt += D ((r0/y)^4 - (r0/y)^2) / y   for 0 < y < r0 = distance * d_i,
// d_i the particle's spacing: zero on any lattice whose first layer sits at
// d/2, an unbounded barrier as y -> 0. Per particle, after its neighbours; a
// case without wall planes or with D = 0 skips it per particle.
#pragma once

#include <array>
#include <stdexcept>
#include <vector>

#include "src/pair/context.hpp"

namespace sph {

/// One wall plane for the repulsion: x[axis] = position, fluid on the side of
/// `inward` (+1: x[axis] > position).
struct WallPlane {
  int axis = 0;
  double position = 0;
  double inward = 1;
};

/// wall_repulsion.*: on or off, r0 as a fraction of the spacing, D
/// [m^2/s^2]; and the planes that repel (the tank's walls: src/case_params.hpp).
struct WallRepulsionParams {
  bool enabled = false;
  double distance = 0.0;
  double strength = 0.0;
  std::vector<WallPlane> planes;
};

namespace pair {

template <int Dim>
struct WallRepulsion : Term<Dim> {
  using typename Term<Dim>::Sum;
  explicit WallRepulsion(const WallRepulsionParams& p) : distance_(p.distance), D_(p.strength) {
    if (p.planes.size() > planes_.size())
      throw std::invalid_argument("WallRepulsion: more than 2 planes per axis");
    if (p.enabled)
      for (const WallPlane& w : p.planes) planes_[n_++] = w;
    on_ = n_ > 0 && D_ > 0;
  }
  void prepare(const ParticleSet<Dim>&, const Entries<Dim>&, const Context<Dim>& ctx) {
    if (on_) r0_ = distance_ / ctx.h_over_dx;  // r0 / h_i
  }

  void finish(const Self<Dim>& i, const Entries<Dim>&, Sums<Dim>& s, Sum&, ParticleSet<Dim>&) const {
    if (!on_) return;
    const double r0 = r0_ * i.h;
    for (std::size_t k = 0; k < n_; ++k) {
      const WallPlane& w = planes_[k];
      const double y = w.inward * (i.x[w.axis] - w.position);
      if (y >= r0 || y <= 0) continue;
      const double q2 = (r0 / y) * (r0 / y);
      s.acc[w.axis] += w.inward * D_ * (q2 * q2 - q2) / y;
    }
  }

 private:
  // A copy per thread of the loop: no heap storage.
  std::array<WallPlane, 2 * Dim> planes_{};
  std::size_t n_ = 0;
  double distance_, D_, r0_ = 0.0;
  bool on_ = false;
};

}  // namespace pair
}  // namespace sph
