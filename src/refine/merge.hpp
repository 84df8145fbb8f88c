// Coarsening: four siblings merged back into their parent where the flow no
// longer needs them (refinement.merge; docs/method.md, "Coarsening").
//
// Calm counter. At every refinement wave each owned fluid particle of dynamic
// level >= 1 (ids::level_of(id) >= 1) is "calm" when it fails the refinement
// criterion with a margin: |v| < merge_velocity_threshold (velocity
// criterion; the default threshold is half the split threshold), outside
// every zone (zone criterion). calm += `every` while it is, 0 when it is not.
//
// Group. The four daughters d = 0..3 of one split (eight in 3D; everything
// below holds for 2^Dim) share ids::parent(id). A group merges in a wave when
//   - all four exist (none has been split further or merged elsewhere) and
//     are in the particle set (owned or halo),
//   - each has calm >= merge_min_steps,
//   - each lies within h_P of the group's centre of mass, h_P the parent's
//     smoothing length (siblings that drifted apart do not merge), and
//   - the merged particle would not meet the refinement criterion itself
//     (its mean velocity, its position: no merge that the next wave undoes).
// Rank independence: the test reads only the four siblings' fields, which
// halo copies hold to the bit. If a sibling is owned here, the others lie
// within 2 h_P <= 2 h_max of it when the group passes the distance test, so
// a halo of range >= 2 h_max shows them all: every rank that owns one of the
// siblings takes the same decision. The rank that owns sibling 0 creates
// the merged particle; every owner removes its siblings.
//
// Merged particle (sums over d = 0..3 in that order):
//   id P = ids::parent(id), level - 1 (field and id), mass M = sum m_d
//   (exact: four equal powers-of-two fractions), position the centre of
//   mass, velocity sum m_d v_d / M (linear momentum to round-off), density
//   M / sum (m_d / rho_d) (the volume of the four kept: no pressure jump in
//   water at rest, and nothing but the siblings is needed), pressure from
//   the equation of state, h the entry of Params::h_levels whose alpha
//   multiple is the daughters' h (the parent's h to the bit; h_d / alpha if
//   none matches), a and drho mass-weighted means (the next half-kick's
//   rates, as a split copies its parent's), calm 0 (a merged particle must
//   be calm again for min_steps before it merges one level further).
//   Kinetic energy lost: sum_d m_d |v_d - v|^2 / 2 >= 0; angular momentum
//   changes by -sum_d m_d (x_d - x) x (v_d - v) (reported, not zero).
// Periodic axes: positions relative to sibling 0 by the minimum image (a
// group is much smaller than the period), the centre wrapped back.
//
// No MPI, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "src/boundary.hpp"
#include "src/eos.hpp"
#include "src/particles.hpp"
#include "src/refine/refine.hpp"

namespace sph::refine {

/// Updates calm of the owned particles (a wave every `every` steps); returns
/// how many owned particles have calm >= merge_min_steps.
template <int Dim>
std::uint64_t update_calm(ParticleSet<Dim>& ps, const Params& p, int every);

struct MergeStats {
  std::uint64_t merged = 0;   ///< groups merged (parents created) on this rank
  std::uint64_t removed = 0;  ///< daughters removed on this rank
  std::uint64_t across = 0;   ///< of the merged groups, those with a sibling owned by another rank
  double kinetic_change = 0;  ///< sum over the created parents of -sum_d m_d |v_d - v|^2 / 2 [J]
  /// Sum of the angular-momentum changes [kg m^2/s]: (x, y, z); in 2D only z.
  std::array<double, 3> angular_change{};
  /// Per created parent, in creation order: its id and its changes, for a
  /// sum in id order over all ranks (the same on any decomposition).
  struct Change {
    std::uint64_t id;
    double kinetic;
    std::array<double, 3> angular;
  };
  std::vector<Change> changes;
  /// Ids of the owned orphans (calm >= 2 merge_min_steps; a sibling absent
  /// or the group failing the distance test; or an adopted parent): the
  /// candidates of adopt().
  std::vector<std::uint64_t> orphans;
};

/// The parent's smoothing length of daughters with smoothing length h_d (see
/// the file comment).
double parent_h(const Params& p, double h_d);

/// Merges the groups that pass the test (file comment).
/// Preconditions: ps holds the owned particles and halo copies of every
/// particle within (per axis) 2 h_max of this rank's blocks, with the
/// kMerge fields; calm was updated by update_calm. Wall ghosts are ignored.
/// On return: copies dropped, merged parents appended as owned particles
/// (in the order of their sibling 0), siblings removed (the order of the
/// other owned particles kept).
template <int Dim>
MergeStats merge(ParticleSet<Dim>& ps, const Params& p, const Walls<Dim>& walls, const TaitEos& eos);

/// Adoption, the fallback for orphans (a daughter whose siblings drifted
/// apart or are gone: without it the particle count would never come back
/// down). An orphan (MergeStats::orphans, found by merge()) has been calm for
/// 2 merge_min_steps and its group cannot merge: a sibling is absent (split
/// further, or beyond the halo, hence far) or the group fails the distance
/// test; a present sibling that is not calm yet makes it wait instead.
/// pack_orphans() gives this rank's orphans as a flat list of doubles, for an
/// all-gather; adopt() takes the list of every rank (any order, the same
/// content everywhere) and, in id order, groups each orphan not yet taken
/// with its three nearest untaken orphans of the same h, mass and level
/// within 2 h_P (ties by id), subject to the merge's tests (each within h_P
/// of the centre of mass, the merged particle not meeting the criterion).
/// Every rank forms the same groups; the owner of a group's lowest id
/// creates the merged particle (fields as merge()'s), each owner removes
/// its members. The merged particle's id is a fresh original one,
/// next_origin++ (origin bits, level 0: its own daughters get ids below it,
/// and it can never collide with an existing id), so next_origin must be the
/// same on every rank and kept across restarts.
/// Precondition: no halo or ghost entries in ps.
template <int Dim>
std::vector<double> pack_orphans(const ParticleSet<Dim>& ps, const std::vector<std::uint64_t>& orphans);
template <int Dim>
MergeStats adopt(ParticleSet<Dim>& ps, const Params& p, const Walls<Dim>& walls, const TaitEos& eos,
                 const std::vector<double>& all_orphans, std::uint64_t& next_origin);

}  // namespace sph::refine
