// A neighbour walk for the passes that run before the pair loop (the support
// pass, Antuono's density gradient): simple, threaded, in the cell order.
#pragma once

#include <cstdint>

#include "src/cell_list.hpp"
#include "src/particles.hpp"

namespace sph::pair {

/// f(i, each) for every owned particle i, threaded, in the cell order;
/// each(R, g) calls g(j, dx, r2) for every other entry j of the cells
/// within R of x_i, dx = x_i - x_j, r2 = |dx|^2, in (cell, id) order.
template <int Dim, class F>
void for_each_owned(const ParticleSet<Dim>& ps, const CellList<Dim>& cells, F&& f) {
  using V = Vec<Dim>;
  const auto& ord = cells.order();
  const auto n = static_cast<std::int64_t>(ord.size());
  const std::uint32_t* o = ord.data();
  const V* x = ps.x.data();
  const std::size_t n_owned = ps.n_owned;
#pragma omp parallel for schedule(static)
  for (std::int64_t k = 0; k < n; ++k) {
    const std::uint32_t i = o[k];
    if (i >= n_owned) continue;
    const V xi = x[i];
    auto each = [&](double R, auto&& g) {
      cells.for_each_range(xi, R, [&](std::uint32_t b, std::uint32_t e) {
        for (std::uint32_t jk = b; jk < e; ++jk) {
          if (jk == static_cast<std::uint32_t>(k)) continue;
          const std::uint32_t j = o[jk];
          const V dx = xi - x[j];
          g(j, dx, dx.squaredNorm());
        }
      });
    };
    f(i, each);
  }
}

}  // namespace sph::pair
