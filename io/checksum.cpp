#include "io/checksum.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cstring>
#include <type_traits>
#include <variant>

namespace sph::io::checksum {

namespace {

/// A value's 64-bit word: a float as its IEEE bits, an integer zero-extended.
template <class T>
std::uint64_t word(T v) {
  if constexpr (std::is_same_v<T, double>)
    return std::bit_cast<std::uint64_t>(v);
  else if constexpr (std::is_same_v<T, float>)
    return std::bit_cast<std::uint32_t>(v);
  else
    return static_cast<std::uint64_t>(v);
}

/// The row hash of one entry: h = mix(h ^ w) for each component's word.
template <class T>
std::uint64_t row_hash(std::uint64_t h, const T& row) {
  if constexpr (std::is_arithmetic_v<T>) {
    return mix(h ^ word(row));
  } else {
    for (int c = 0; c < static_cast<int>(row.size()); ++c) h = mix(h ^ word(row[c]));
    return h;
  }
}

}  // namespace

template <int Dim>
std::vector<NamedChecksum> particle_checksums(const ParticleSet<Dim>& ps, unsigned uses_mask) {
  std::vector<NamedChecksum> out;
  std::vector<std::uint64_t> seeds;
  ParticleSet<Dim>::visit(ps, [&]<class T>(const FieldInfo& info, const std::vector<T>&) {
    if ((info.uses & uses_mask) == 0) return;
    out.push_back({std::string(info.name), 0});
    seeds.push_back(name_seed(info.name));
  });
  const std::size_t n = std::min(ps.n_owned, ps.id.size()), nf = out.size();
  // Blocks of rows: the ids' keys once per block, then every field over it.
  constexpr std::size_t kBlock = 2048;
  const auto blocks = static_cast<std::int64_t>((n + kBlock - 1) / kBlock);
#pragma omp parallel
  {
    std::vector<std::uint64_t> sums(nf, 0);
    std::array<std::uint64_t, kBlock> key{};
#pragma omp for schedule(static)
    for (std::int64_t b = 0; b < blocks; ++b) {
      const std::size_t i0 = static_cast<std::size_t>(b) * kBlock, i1 = std::min(n, i0 + kBlock);
      for (std::size_t i = i0; i < i1; ++i) key[i - i0] = mix(ps.id[i] ^ kIdSalt);
      std::size_t f = 0;
      ParticleSet<Dim>::visit(ps, [&]<class T>(const FieldInfo& info, const std::vector<T>& field) {
        if ((info.uses & uses_mask) == 0) return;
        const std::uint64_t seed = seeds[f];
        std::uint64_t s = 0;
        for (std::size_t i = i0; i < std::min(i1, field.size()); ++i)
          s += row_hash(seed ^ key[i - i0], field[i]);
        sums[f++] += s;
      });
    }
    // Integer sums modulo 2^64: the same in any order, on any thread count.
#pragma omp critical
    for (std::size_t f = 0; f < nf; ++f) out[f].value += sums[f];
  }
  return out;
}

void sum_over_ranks(const mpi::Comm& comm, std::span<std::uint64_t> x) {
  std::vector<std::uint64_t> halves(2 * x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    halves[2 * i] = x[i] & 0xffffffffULL;
    halves[2 * i + 1] = x[i] >> 32;
  }
  comm.sum(std::span<std::uint64_t>(halves));  // each below 2^32 * ranks: no overflow
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = halves[2 * i] + (halves[2 * i + 1] << 32);
}

std::uint64_t attribute_hash(std::string_view name, const AttributeValue& value) {
  const std::uint64_t seed = name_seed(name);
  return std::visit(
      [&]<class T>(const T& v) -> std::uint64_t {
        if constexpr (std::is_same_v<T, std::string>) {
          std::uint64_t h = mix(mix(seed ^ 4) ^ v.size());
          for (std::size_t at = 0; at < v.size(); at += 8) {
            unsigned char piece[8] = {};
            std::memcpy(piece, v.data() + at, std::min<std::size_t>(8, v.size() - at));
            std::uint64_t w = 0;
            for (int b = 7; b >= 0; --b) w = (w << 8) | piece[b];  // little-endian on any host
            h = mix(h ^ w);
          }
          return h;
        } else {
          const std::uint64_t tag = std::is_same_v<T, std::int64_t>    ? 1
                                    : std::is_same_v<T, std::uint64_t> ? 2
                                                                       : 3;
          return mix(mix(seed ^ tag) ^ word(v));
        }
      },
      value);
}

std::string hex(std::uint64_t x) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(x));
  return buf;
}

template std::vector<NamedChecksum> particle_checksums<2>(const ParticleSet<2>&, unsigned);
template std::vector<NamedChecksum> particle_checksums<3>(const ParticleSet<3>&, unsigned);

}  // namespace sph::io::checksum
