// Particle storage: structure of arrays, one contiguous std::vector per field.
//
// Memory layout of every field array (index ranges):
//   [0, n_owned)                       particles this rank owns and advances
//   [n_owned, n_owned + n_halo)        halo copies of other ranks' particles and
//                                      periodic images (filled by the
//                                      decomposition, refreshed every evaluation)
//   [n_owned + n_halo, size())         wall ghosts (mirror particles, made in
//                                      src/boundary.hpp from owned + halo)
// Halo and ghost entries are rebuilt every step; only owned entries persist.
//
// Every field carries the uses it takes part in (FieldUse). Packing for MPI,
// HDF5 snapshots and checkpoints, and the tests all iterate over the one list
// in ParticleSet::visit, so adding a field is one line there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

#include "src/vec.hpp"

namespace sph {

enum FieldUse : unsigned {
  kEval = 1u << 0,        ///< needed by the pair loops: copied into halos
  kMigrate = 1u << 1,     ///< moves with a particle that changes owner
  kCheckpoint = 1u << 2,  ///< written to checkpoints (full integrator state)
  kSnapshot = 1u << 3,    ///< written to snapshots
  kRefine = 1u << 4,      ///< needed by the CSPM interpolation of a split
  kGradient = 1u << 5,    ///< density gradient of Antuono's diffusion: refreshed in halos
  kMerge = 1u << 6,       ///< needed by a merge wave (src/refine/merge.hpp): copied into halos
  kOptional = 1u << 7,    ///< an optional field: a file without its dataset reads as zeros
};

struct FieldInfo {
  std::string_view name;  ///< HDF5 dataset name (docs/user-guide.md, "Output files")
  unsigned uses;          ///< FieldUse bit set
  int components;         ///< 1 or Dim
};

/// The load-balancing weight of particle i: its measured cost, or 1 before
/// its first evaluation (a scene, a restart).
template <class PS>
double particle_cost(const PS& ps, std::size_t i) {
  return ps.cost[i] > 0 ? ps.cost[i] : 1.0;
}

/// Particle kinds (the `kind` field).
enum class Kind : std::uint8_t { Fluid = 0, WallGhost = 1 };

template <int Dim>
struct ParticleSet {
  using V = Vec<Dim>;

  // --- persistent state (owned particles) ---
  std::vector<std::uint64_t> id;  ///< global id, unique, deterministic
  std::vector<V> x;               ///< position [m]
  std::vector<V> v;               ///< velocity [m/s] (predicted during a step)
  std::vector<double> rho;        ///< density [kg/m^Dim]
  std::vector<double> m;          ///< mass [kg]
  std::vector<double> h;          ///< smoothing length [m], fixed per particle
  /// Refinement level k: the particle has been split k times, statically
  /// (blocks.N.split, recorded as blocks.N.level) or dynamically (src/refine),
  /// each split quartering the mass and halving the nominal spacing,
  /// d_ref(k) = resolution.dx / 2^k. It says nothing about h: a static split
  /// halves h, a dynamic one multiplies it by alpha; the dynamic splits alone
  /// are counted in the id (ids::level_of).
  std::vector<std::uint8_t> level;
  std::vector<std::uint8_t> kind;  ///< Kind
  std::vector<V> a;                ///< dv/dt at the last evaluation [m/s^2]
  std::vector<double> drho;        ///< drho/dt at the last evaluation
  // --- derived or scratch ---
  std::vector<double> p;     ///< pressure [Pa], from the equation of state
  std::vector<V> vh;         ///< half-step velocity inside a step
  std::vector<double> rhoh;  ///< half-step density inside a step
  /// Measured work: 1 + neighbour candidates at the last evaluation (an
  /// integer, or a merged group's mean: a quarter or an eighth of one,
  /// exact in a float; 4 B per entry).
  std::vector<float> cost;
  std::vector<V> grad_rho;  ///< renormalised density gradient (Antuono's diffusion only)
  std::vector<V> shift;     ///< particle-shifting displacement of the last evaluation (shifting only)
  /// Steps this particle has failed the refinement criterion with the merge
  /// margin, counted at the refinement waves (refinement.merge only).
  std::vector<std::uint64_t> calm;
  /// Wall ghosts only: the velocity their viscous terms see (src/boundary.hpp),
  /// vvisc[g] for entry n_local() + g. Not in the field list: written by
  /// add_wall_ghosts, cleared with the other copies (16 B per ghost, none
  /// per particle: a fluid entry's viscous velocity is its v).
  std::vector<V> vvisc;

  std::size_t n_owned = 0;
  std::size_t n_halo = 0;
  /// Optional fields: allocated (and visited) only when a run uses them,
  /// 16 B per entry each in 2D. The runner turns off what its case lacks.
  bool gradient_on = true;  ///< grad_rho: Antuono's diffusion
  bool shift_on = true;     ///< shift: particle shifting
  bool calm_on = true;      ///< calm: merging (8 B per entry)

  /// Whether a field is allocated and visited in this set.
  template <class T>
  bool active(std::vector<T> ParticleSet::*member) const {
    if constexpr (std::is_same_v<T, V>) {
      if (member == &ParticleSet::grad_rho) return gradient_on;
      if (member == &ParticleSet::shift) return shift_on;
    }
    if constexpr (std::is_same_v<T, std::uint64_t>) {
      if (member == &ParticleSet::calm) return calm_on;
    }
    return true;
  }
  /// Turns the optional fields on or off (off frees them).
  void set_optional(bool gradient, bool shift_field, bool calm_field) {
    gradient_on = gradient;
    shift_on = shift_field;
    calm_on = calm_field;
    if (!gradient_on) std::vector<V>().swap(grad_rho);
    if (!shift_on) std::vector<V>().swap(shift);
    if (!calm_on) std::vector<std::uint64_t>().swap(calm);
    if (gradient_on) grad_rho.resize(size());
    if (shift_on) shift.resize(size());
    if (calm_on) calm.resize(size());
  }

  /// The field list: one entry per field, a name, its uses, its components.
  template <class T>
  struct Field {
    FieldInfo info;
    std::vector<T> ParticleSet::*member;
  };
  static constexpr auto fields() {
    constexpr unsigned all = kEval | kMigrate | kCheckpoint | kSnapshot | kRefine | kMerge;
    return std::tuple{
        Field<std::uint64_t>{{"id", all, 1}, &ParticleSet::id},
        Field<V>{{"position", all, Dim}, &ParticleSet::x},
        Field<V>{{"velocity", kEval | kMigrate | kCheckpoint | kSnapshot | kMerge, Dim}, &ParticleSet::v},
        Field<double>{{"density", all, 1}, &ParticleSet::rho},
        Field<double>{{"mass", all, 1}, &ParticleSet::m},
        Field<double>{{"smoothing_length", all, 1}, &ParticleSet::h},
        Field<std::uint8_t>{{"level", all, 1}, &ParticleSet::level},
        Field<std::uint8_t>{{"kind", kMigrate | kCheckpoint | kSnapshot | kMerge, 1}, &ParticleSet::kind},
        Field<V>{{"acceleration", kMigrate | kCheckpoint | kMerge, Dim}, &ParticleSet::a},
        Field<double>{{"density_rate", kMigrate | kCheckpoint | kMerge, 1}, &ParticleSet::drho},
        Field<double>{{"pressure", kMigrate | kSnapshot, 1}, &ParticleSet::p},
        Field<V>{{"half_step_velocity", kMigrate, Dim}, &ParticleSet::vh},
        Field<double>{{"half_step_density", kMigrate, 1}, &ParticleSet::rhoh},
        Field<float>{{"cost", kMigrate | kMerge, 1}, &ParticleSet::cost},
        Field<V>{{"density_gradient", kGradient, Dim}, &ParticleSet::grad_rho},
        Field<V>{{"shift", 0, Dim}, &ParticleSet::shift},
        Field<std::uint64_t>{{"calm_steps", kMigrate | kCheckpoint | kMerge | kOptional, 1},
                             &ParticleSet::calm},
    };
  }

  /// Calls f(FieldInfo, field_vector) for every active field, in the list's order.
  template <class Self, class F>
  static void visit(Self& s, F&& f) {
    std::apply(
        [&](const auto&... fl) { ((s.active(fl.member) ? (void)f(fl.info, s.*(fl.member)) : (void)0), ...); },
        fields());
  }
  /// Calls f(FieldInfo, dst_field, src_field) for every field active in dst.
  template <class F>
  static void visit2(ParticleSet& dst, const ParticleSet& src, F&& f) {
    std::apply(
        [&](const auto&... fl) {
          ((dst.active(fl.member) ? (void)f(fl.info, dst.*(fl.member), src.*(fl.member)) : (void)0), ...);
        },
        fields());
  }
  template <class F>
  void for_each_field(F&& f) {
    visit(*this, std::forward<F>(f));
  }
  template <class F>
  void for_each_field(F&& f) const {
    visit(*this, std::forward<F>(f));
  }

  std::size_t size() const { return id.size(); }
  std::size_t n_local() const { return n_owned + n_halo; }  ///< owned + halo
  std::size_t n_ghost() const { return size() - n_local(); }

  void resize(std::size_t n) {
    for_each_field([n](const FieldInfo&, auto& f) { f.resize(n); });
  }
  void reserve(std::size_t n) {
    for_each_field([n](const FieldInfo&, auto& f) { f.reserve(n); });
  }
  /// Drops halo and ghost entries, keeping the owned particles.
  void drop_copies() {
    resize(n_owned);
    n_halo = 0;
    vvisc.clear();
  }
  /// Copies every field of entry `from` into entry `to`.
  void copy_entry(std::size_t from, std::size_t to) {
    for_each_field([from, to](const FieldInfo&, auto& f) { f[to] = f[from]; });
  }
  /// Appends a copy of entry i (all fields); returns the new entry's index.
  std::size_t append_copy(std::size_t i) {
    const std::size_t k = size();
    for_each_field([i](const FieldInfo&, auto& f) { f.push_back(f[i]); });
    return k;
  }
  /// Appends a copy of entry i of `other` (all fields).
  void push_back_from(const ParticleSet& other, std::size_t i) {
    visit2(*this, other, [i](const FieldInfo&, auto& dst, const auto& src) { dst.push_back(src[i]); });
  }
  /// Reorders the owned particles: new entry q is old entry perm[q] (perm a
  /// permutation of [0, n_owned), n_owned < 2^31). In place, field by field,
  /// cycle by cycle: no field is copied whole; the visited entries are
  /// marked in perm's top bit, cleared again after each field.
  /// Precondition: no halo or ghost entries.
  void permute_owned(std::vector<std::uint32_t>& perm) {
    constexpr std::uint32_t kSeen = std::uint32_t{1} << 31;
    for_each_field([&](const FieldInfo&, auto& f) {
      for (std::size_t s = 0; s < n_owned; ++s) {
        if ((perm[s] & kSeen) || perm[s] == s) continue;
        auto t = f[s];
        std::size_t q = s;
        for (;;) {
          const std::size_t src = perm[q];
          perm[q] |= kSeen;
          if (src == s) {
            f[q] = t;
            break;
          }
          f[q] = f[src];
          q = src;
        }
      }
      for (std::size_t s = 0; s < n_owned; ++s) perm[s] &= ~kSeen;
    });
  }
  /// Removes the owned particles with remove[i] != 0, keeping the order of the
  /// rest. Precondition: no halo or ghost entries.
  void remove_owned(const std::vector<char>& remove) {
    std::size_t w = 0;
    for (std::size_t r = 0; r < n_owned; ++r) {
      if (remove[r]) continue;
      if (w != r) copy_entry(r, w);
      ++w;
    }
    n_owned = w;
    resize(w);
  }
};

/// Global ids. In 2D: bits 0..39 the index of the original particle, bits
/// 40..55 the path of daughter indices (2 bits per level, 8 levels); in 3D:
/// bits 0..34 the original index, bits 35..55 the path (3 bits per level, 7
/// levels). Both: bits 56..58 the level (dynamic splits), bits 59..63 the
/// wall-ghost code (0 for real particles). Ghost ids are only sort keys.
/// The functions take the dimension (default 2): a split makes 2^Dim daughters.
namespace ids {
inline constexpr int kLevelShift = 56;
inline constexpr int kGhostShift = 59;
inline constexpr int kMaxLevel = 7;
inline constexpr std::uint64_t kRealMask = (std::uint64_t{1} << kGhostShift) - 1;
/// Bits per level of the daughter path, and where the path starts.
template <int Dim = 2>
inline constexpr int kPathBits = Dim;
template <int Dim = 2>
inline constexpr int kPathShift = kLevelShift - (Dim == 2 ? 16 : 21);
/// The original particle's index bits.
template <int Dim = 2>
inline constexpr std::uint64_t kOriginMask = (std::uint64_t{1} << kPathShift<Dim>)-1;

inline std::uint64_t level_of(std::uint64_t id) { return (id >> kLevelShift) & 7u; }
/// Index (0 .. 2^Dim - 1) of a daughter among its siblings; precondition level_of(id) >= 1.
template <int Dim = 2>
inline unsigned sibling_index(std::uint64_t id) {
  constexpr int B = kPathBits<Dim>;
  const std::uint64_t lev = level_of(id);
  return static_cast<unsigned>((id >> (kPathShift<Dim> + B * (lev - 1))) & ((1u << B) - 1));
}
/// Id of the parent of a daughter (the inverse of daughter()); precondition level_of(id) >= 1.
template <int Dim = 2>
inline std::uint64_t parent(std::uint64_t id) {
  constexpr int B = kPathBits<Dim>;
  constexpr std::uint64_t path_mask = (std::uint64_t{1} << (kLevelShift - kPathShift<Dim>)) - 1;
  const std::uint64_t lev = level_of(id);
  const std::uint64_t path = (id >> kPathShift<Dim>)&path_mask;
  const std::uint64_t up = path & ~(((std::uint64_t{1} << B) - 1) << (B * (lev - 1)));
  return (id & kOriginMask<Dim>) | (up << kPathShift<Dim>) | ((lev - 1) << kLevelShift);
}
/// Id of daughter k (0 .. 2^Dim - 1) of the particle `parent`.
template <int Dim = 2>
inline std::uint64_t daughter(std::uint64_t parent, unsigned k) {
  constexpr int B = kPathBits<Dim>;
  constexpr std::uint64_t path_mask = (std::uint64_t{1} << (kLevelShift - kPathShift<Dim>)) - 1;
  const std::uint64_t lev = level_of(parent);
  const std::uint64_t path = (parent >> kPathShift<Dim>)&path_mask;
  const std::uint64_t new_path = path | (std::uint64_t{k} << (B * lev));
  return (parent & kOriginMask<Dim>) | (new_path << kPathShift<Dim>) | ((lev + 1) << kLevelShift);
}
inline std::uint64_t ghost(std::uint64_t id, unsigned code) {
  return (id & kRealMask) | (std::uint64_t{code} << kGhostShift);
}
/// The wall-ghost code of a mirror image: `mask` bit d set for each mirrored
/// axis, side[d] (0 lower, 1 upper) its wall. 2D: bit 2 d + side[d] (4 bits,
/// the codes every 2D run has used). 3D: sum over the mirrored axes of
/// (side[d] + 1) 3^d, at most 26, so the six walls of a box and all their
/// edge and corner images fit the 5 bits above kGhostShift (a bit per wall
/// would need 6).
template <int Dim, class Sides>
inline unsigned ghost_code(unsigned mask, const Sides& side) {
  unsigned code = 0;
  if constexpr (Dim == 2) {
    for (int d = 0; d < Dim; ++d)
      if (mask & (1u << d)) code |= 1u << (2 * d + side[static_cast<std::size_t>(d)]);
  } else {
    unsigned place = 1;
    for (int d = 0; d < Dim; ++d, place *= 3)
      if (mask & (1u << d)) code += static_cast<unsigned>(side[static_cast<std::size_t>(d)] + 1) * place;
  }
  return code;
}
}  // namespace ids

}  // namespace sph
