// Particle fields derived from the id, for the I/O tests (AMReX style): every
// field of a particle gets bits that depend on (id, field, component) only,
// including signed zeros, subnormals and extremes, so that a round trip
// through a file can be checked bit for bit on any number of ranks.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "src/particles.hpp"

namespace sph::testing {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Id of the particle at global index k: plain, daughter and ghost-coded ids,
/// so that high bits (bit 63 included) go through the uint64 dataset.
inline std::uint64_t make_id(std::uint64_t k) {
  switch (k % 3) {
    case 0:
      return k;
    case 1:
      return sph::ids::daughter(sph::ids::daughter(k, k % 4), 3);
    default:
      return sph::ids::ghost(k, 31);
  }
}

/// A double whose bits depend on (id, field, component): signed zeros,
/// subnormals, extremes, and values over a wide exponent range.
inline double value(std::uint64_t id, int field, int component) {
  const std::uint64_t h =
      splitmix64(id * 131 + static_cast<std::uint64_t>(field) * 17 + static_cast<std::uint64_t>(component));
  switch (h % 16) {
    case 0:
      return -0.0;
    case 1:
      return std::numeric_limits<double>::denorm_min() * static_cast<double>(h >> 44);
    case 2:
      return (h & 16) ? std::numeric_limits<double>::max() : -std::numeric_limits<double>::min();
    default: {
      const double mantissa = static_cast<double>(h >> 11) * 0x1p-53;
      return std::ldexp((h & 32) ? -mantissa : mantissa, static_cast<int>((h >> 6) % 400) - 200);
    }
  }
}

/// The value field number `field` (its place in the field list) holds for `id`.
template <class T>
T expected(std::uint64_t id, int field) {
  if constexpr (std::same_as<T, double>) {
    return value(id, field, 0);
  } else if constexpr (std::same_as<T, float>) {
    // A finite float of every sign and a wide range of exponents.
    const std::uint64_t h = splitmix64(id * 131 + static_cast<std::uint64_t>(field) * 17);
    const float mantissa = static_cast<float>(h >> 40) * 0x1p-24f;
    return std::ldexp((h & 32) ? -mantissa : mantissa, static_cast<int>((h >> 6) % 200) - 100);
  } else if constexpr (std::same_as<T, std::uint8_t>) {
    return static_cast<std::uint8_t>((id * 7 + static_cast<std::uint64_t>(field)) & 0xFF);
  } else if constexpr (std::same_as<T, std::uint64_t>) {
    return splitmix64(id + static_cast<std::uint64_t>(field));
  } else {
    T v;
    for (int c = 0; c < v.size(); ++c) v[c] = value(id, field, c);
    return v;
  }
}

template <class T>
T zero() {
  if constexpr (std::is_arithmetic_v<T>)
    return T{0};
  else
    return T::Zero();
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace sph::testing
