// Dynamic particle refinement: selection of candidates and the split of a
// parent into four daughters (Reyes López & Roose; docs/method.md, "Refinement");
// in 3D eight, at the corners of a cube of side eps d_ref(k) (aligned, or
// rotated by a uniform random rotation keyed by (seed, parent id): see
// daughter_offsets), m/8, the same fields otherwise.
//
// Split of parent n (level k, d_ref(k) = d_ref0 / 2^k, d_ref0 = resolution.dx):
//   positions  x_d = x_n + o_d, d = 0..3, the corners of a square of side
//              eps d_ref(k) centred on x_n: with a = eps d_ref(k)/2,
//              u = a (cos t, sin t), w = a (-sin t, cos t):
//              o_0 = u + w, o_1 = w - u, o_2 = -o_0, o_3 = -o_1
//              (counter-clockwise; opposite corners are exact negations, so
//              sum_d o_d = 0 in floating point too). t = 0 (pattern aligned)
//              or t = (pi/2) U(seed, id_n), U in [0, 1) from a counter-based
//              generator keyed by (seed, parent id): the same angle on any
//              number of ranks and in any processing order (the square's
//              90-degree symmetry makes [0, pi/2) cover every pattern).
//   mass       m_d = m_n / 4 (exact: a power of two)
//   velocity   v_d = v_n (conserves linear momentum and kinetic energy; with
//              sum_d m_d o_d = 0 also the centre of mass, hence angular
//              momentum about any point, for both patterns)
//   smoothing  h_d = alpha h_n;  level_d = k + 1;  id_d = ids::daughter(id_n, d)
//   density    the CSPM (Shepard) estimate of eq. 5 with f = rho over the
//              PRE-split configuration (owned + halo + wall ghosts, parent
//              included), each neighbour with its own smoothing length:
//                rho_d = sum_j m_j W(x_d - x_j, h_j) / sum_j (m_j/rho_j) W(x_d - x_j, h_j)
//              summed in cell-list order (stencil cells in global
//              lexicographic order, then id), so rho_d is bitwise the same on
//              any decomposition. 0th-order consistent: a uniform rho is
//              reproduced to round-off. It is the weighted mean of rho_j with
//              weights w_j = V_j W_dj, i.e. rho at the weights' centroid xbar
//              for a linear field: where the support is truncated (a free
//              surface) xbar lies deeper than x_d and rho_d is too large.
//              With linear_density (refinement.density: linear) the linear
//              moving-least-squares value instead:
//                rho_d = rhobar + (x_d - xbar) . G,
//                G = [sum_j w_j y_j y_j^T]^-1 sum_j w_j y_j (rho_j - rhobar),
//                y_j = x_j - xbar,
//              exact for a linear field on any support; G = 0 (the Shepard
//              value) where the moment matrix is degenerate (det below
//              1e-3 of (trace/Dim)^Dim: a line of neighbours, a lone pair).
//   pressure   p_d = eos.pressure(rho_d)
//   integrator a_d = a_n, drho_d = drho_n (copied: the next step's first
//              half-kick, v^{n+1/2} = v^n + dt/2 a^n, uses them, so a daughter
//              starts with its parent's rates until its first evaluation);
//              vh_d = v_d, rhoh_d = rho_d. Every other field
//              (kind, and any field added later) is copied from the parent.
//   Meant for a synchronised state (after the closing kick, before the next
//   kick_drift): x, v, rho, p, a, drho at the same time level; vh and rhoh
//   are scratch there.
//
// Wall rule: a parent is NOT split in this wave (it stays as it is and is
// counted in SplitStats::refused_wall) if any of its daughters would lie
// closer to a wall plane (no-slip or free-slip side) than
// wall_clearance * d_ref(k+1) (default 1/4 of the daughter lattice spacing),
// i.e. if a daughter and its own mirror ghost would be nearer than half the
// daughter spacing. This refuses every daughter behind or on the wall and the
// near-coincident daughter/ghost pairs whose repulsion the cubic spline gets
// wrong (its gradient vanishes at r = 0). Refusing keeps the split exactly
// conservative: moving, shrinking or reflecting daughters would shift the
// centre of mass (angular momentum, potential energy) or change the pattern.
// The stricter "half the daughter spacing" (clearance 0.5) was not taken: a
// wall-adjacent particle sits at d/2 from the wall, its daughters at
// (1 - eps) d/2 = (1 - eps) d_ref(k+1), so clearance 0.5 refuses the whole
// wall layer at eps = 0.55 (the front of a dam break runs along the floor)
// and puts eps = 0.5 on a knife edge (0.5 vs 0.5). At 0.25 both paper
// settings split the wall layer at levels 0 and 1 (aligned pattern); a
// level-2 wall layer (eps = 0.55) is refused, so refinement near a wall
// limits itself. A rotated square reaches a (cos t + sin t) <= sqrt(2) a
// towards a wall: at eps = 0.55 about a third of the wall layer (t within
// ~15 degrees of 45) is refused; at eps = 0.5 none.
// Open sides impose nothing. On periodic axes a daughter that lands outside
// [lower, upper) is wrapped back (after its density was interpolated at the
// unwrapped position, which the periodic halo images cover).
// A daughter may land across a rank border: migration moves it.
//
// Halo precondition for decomposition-independent densities: every entry
// within (per axis) 2 h_max + halo_margin(p) of an owned parent must be
// present (halo exchange with range 2 h_max + halo_margin(p)), and wall
// ghosts made from them (add_wall_ghosts with range 2 h_max suffices).
//
// Static refinement ("fully refined") is not done here: it is the lattice at
// half the spacing, chosen in the case file (resolution.dx halved, same
// h_over_dx; see cases/dambreak.yaml).
//
// No MPI, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "src/boundary.hpp"
#include "src/cell_list.hpp"
#include "src/eos.hpp"
#include "src/particles.hpp"

namespace sph::refine {

enum class Criterion { Velocity, Zone };
enum class Pattern { Aligned, RandomRotation };

/// A closed box [lower, upper] of the zone criterion [m] (D values each).
struct Zone {
  std::vector<double> lower, upper;
};

/// The refinement's parameters, from the case (refine::make_params,
/// src/case_params.cpp): the defaults are the case schema's
/// (src/config/case_schema.cpp), not the zeros the members start with.
struct Params {
  Criterion criterion = Criterion::Velocity;
  double velocity_threshold = 0;  ///< refine where |v| > this [m/s]
  std::vector<Zone> zones;        ///< refine inside any of these boxes
  double epsilon = 0;             ///< square side in units of d_ref(level)
  double alpha = 0;               ///< h_d = alpha h_n
  Pattern pattern = Pattern::Aligned;
  /// Daughter density: false, the Shepard estimate (eq. 5); true, its
  /// first-order (linear moving-least-squares) correction, exact for a linear
  /// density field also where the support is truncated (free surface).
  bool linear_density = false;
  std::uint64_t seed = 0;  ///< key of the rotation angles
  int max_level = 0;       ///< particles at this level are not refined
  double d_ref0 = 0;       ///< initial spacing (resolution.dx) [m]
  /// Minimum distance of a daughter from a wall plane, in units of d_ref(level+1).
  double wall_clearance = 0.25;
  // --- coarsening (src/refine/merge.hpp) ---
  bool merge = false;                   ///< refinement.merge.enabled (with mode dynamic)
  double merge_velocity_threshold = 0;  ///< calm where |v| < this [m/s] (velocity criterion)
  std::uint64_t merge_min_steps = 0;    ///< steps every sibling must have been calm
  std::uint64_t merge_every = 0;        ///< steps between merge waves
  /// Every smoothing length a particle can have: for each block,
  /// h_over_dx dx / 2^s (its static splits s), then alpha times that, level
  /// by level up to max_level, computed as the split computes it (alpha * h);
  /// h_level_k[i] is the number of dynamic splits behind h_levels[i]. A merge
  /// gives the parent the entry whose alpha-multiple is its daughters' h, so
  /// a merged particle has its original h to the bit.
  std::vector<double> h_levels;
  std::vector<int> h_level_k;
  /// Dynamic splits behind a particle of smoothing length h: k of the first
  /// entry of h_levels equal to h with k >= 1, else 0 (an original particle).
  int dynamic_level(double h) const;

  /// Spacing of level k: d_ref0 / 2^k [m].
  double d_ref(int level) const;
};

// Params from the case: refine::make_params in src/case_params.hpp.

/// Largest per-axis distance of a daughter from its parent (level 0) [m]:
/// eps d_ref0 / 2 for the aligned pattern, sqrt(dim) times that when rotated.
double halo_margin(const Params& p, int dim = 2);

/// Rotation angle of the daughters of parent `id` [rad], in [0, pi/2); 0 for
/// the aligned pattern. A pure function of (seed, id).
double rotation_angle(const Params& p, std::uint64_t id);

/// Rotation of the daughters' cube of parent `id` (3D), row-major 3x3: the
/// identity for the aligned pattern, else a uniform random rotation (a unit
/// quaternion from three counter-based uniforms keyed by (seed, id)).
std::array<double, 9> rotation_3d(const Params& p, std::uint64_t id);

/// Offsets of the 2^Dim daughters of parent `id` at `level` from it: the
/// corners of a square (2D, see the file comment) or a cube (3D: corner k
/// has +a on axis d where bit d of k is set, -a elsewhere, a = eps
/// d_ref(level) / 2, rotated by rotation_3d; corner 2^Dim - 1 - k is the
/// exact negation of corner k). They sum to 0 in floating point.
template <int Dim>
std::array<Vec<Dim>, (1 << Dim)> daughter_offsets(const Params& p, std::uint64_t id, int level);

/// Uniform double in [0, 1) from (key, counter): SplitMix64 finaliser applied
/// twice (counter-based; Steele, Lea & Flood 2014), 53 random bits.
double counter_uniform(std::uint64_t key, std::uint64_t counter);

/// The refinement criterion at one point: |v| > threshold (velocity) or x
/// inside one of the zones (zone).
template <int Dim>
bool meets_criterion(const Params& p, const Vec<Dim>& x, const Vec<Dim>& v);

/// The refinement criterion (velocity: |v| > threshold; zone: inside any
/// box), over the owned particles with level < max_level. Ascending indices.
template <int Dim>
std::vector<std::uint32_t> select_candidates(const ParticleSet<Dim>& ps, const Params& p);

struct SplitStats {
  std::uint64_t split = 0;         ///< parents replaced by daughters
  std::uint64_t refused_wall = 0;  ///< parents kept by the wall rule
};

/// Replaces each parent (owned indices, strictly ascending, level < max_level)
/// by its four daughters, see the file comment.
/// Preconditions: ps holds owned + halo + wall ghosts with x, v, rho, m, h,
/// id, level, p set (the pre-split configuration); `cells` was built over
/// all ps.size() entries with cell size >= 2 h_max. Throws
/// std::invalid_argument on a bad parent list, std::logic_error when cells
/// does not match ps.
/// On return: parents removed (the order of the other owned particles kept),
/// daughters appended as owned particles (by parent, then d = 0..3), halo
/// and ghost entries dropped.
/// Dim = 2: four daughters (ids with 2 bits per level); Dim = 3: eight at
/// the corners of a cube (3 bits per level), m/8.
template <int Dim>
SplitStats split(ParticleSet<Dim>& ps, const CellList<Dim>& cells, const std::vector<std::uint32_t>& parents,
                 const Params& p, const Walls<Dim>& walls, const TaitEos& eos);

}  // namespace sph::refine
