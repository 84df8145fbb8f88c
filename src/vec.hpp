// Small fixed-size vectors: the dimension is a template parameter everywhere.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace sph {

template <int Dim>
using Vec = Eigen::Matrix<double, Dim, 1>;

template <int Dim>
using IVec = Eigen::Matrix<std::int64_t, Dim, 1>;

}  // namespace sph
