// Checksums of a checkpoint's contents that do not depend on how the
// particles were spread over the ranks, neither when the file was written nor
// when it is read (docs/hpc.md, "Checkpoints and restart").
//
// A particle dataset's checksum is the sum, modulo 2^64, over the particles
// of a hash of (the dataset's name, the particle's id, the particle's row):
//
//   seed = fnv1a64(name)            key = mix(id ^ kIdSalt)
//   h = seed ^ key;  for each 64-bit word w of the row:  h = mix(h ^ w)
//   checksum = sum of the rows' h (mod 2^64)
//
// where a row's words are its components in order, a float64 as its IEEE
// bits, an integer zero-extended, and mix is MurmurHash3's 64-bit finaliser
// (fmix64), a bijection of 64-bit words. A sum does not depend on the order
// of its terms, so the checksum of a particle state is the same whichever
// ranks wrote which rows, and a reader sums its even slab's rows with the
// other ranks' (exactly: sum_over_ranks).
//
// What it detects: any change confined to one particle's row (a bit, a byte,
// a whole value) changes that row's hash, since every step of the hash is a
// bijection of the word it takes in, and so it changes the sum: detected
// with certainty. A change to the id changes the row hash of every dataset.
// Changes in several rows escape only if their 64-bit changes cancel in the
// sum, with a probability of about 2^-64 for damage unrelated to the hash.
// Rows swapped consistently in every dataset (the same particles in another
// order) are not a change of the state and are not detected.
//
// An attribute's hash: h = mix(fnv1a64(name) ^ tag) with tag 1 for a signed
// integer (as int64), 2 unsigned (uint64), 3 float64, 4 string; a number then
// h = mix(h ^ its 64 bits); a string h = mix(h ^ length), then h = mix(h ^ w)
// for each 8-byte little-endian piece of its bytes (the last zero-padded).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "io/hdf5_file.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"

namespace sph::io::checksum {

/// MurmurHash3's 64-bit finaliser: a bijection with full avalanche.
constexpr std::uint64_t mix(std::uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdULL;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ULL;
  x ^= x >> 33;
  return x;
}

/// FNV-1a (64 bit) of a name: the seed of a dataset's or an attribute's hash.
constexpr std::uint64_t name_seed(std::string_view name) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : name) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// Mixed into an id before it keys a row (id 0 keys like any other).
inline constexpr std::uint64_t kIdSalt = 0x9e3779b97f4a7c15ULL;

/// A dataset's name and its checksum (or this rank's part of it).
struct NamedChecksum {
  std::string name;
  std::uint64_t value = 0;
};

/// This rank's part of the checksum of every field of `ps` with a use in
/// `uses_mask` (those write_particle_fields writes), in the field list's
/// order, over the owned entries. Threaded (OpenMP); exact, so the same on
/// any thread count.
template <int Dim>
std::vector<NamedChecksum> particle_checksums(const ParticleSet<Dim>& ps, unsigned uses_mask);

/// Collective. Replaces each x[i] by its sum over the ranks modulo 2^64,
/// exactly for fewer than 2^32 ranks (the 32-bit halves are summed apart, so
/// no MPI sum overflows).
void sum_over_ranks(const mpi::Comm& comm, std::span<std::uint64_t> x);

/// The hash of an attribute (name and value), as above.
std::uint64_t attribute_hash(std::string_view name, const AttributeValue& value);

/// "0x" and 16 hex digits.
std::string hex(std::uint64_t x);

}  // namespace sph::io::checksum
