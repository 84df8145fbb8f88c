// Kernel gradient error of the square splitting pattern (Reyes López, Roose &
// Recarey Morfa, "Dynamic particle refinement in SPH", sec. 3.4-3.5, eq. 11):
//
//   E(eps, alpha) = ∫_R² Σ_a ( ∂W_n/∂x^a − Σ_{d=1..4} ¼ ∂W_d/∂x^a )² dx,
//   W_j(x) = W(x − x_j, (h(x) + h_j)/2)        (arithmetic-mean symmetrisation)
//
// with the parent n at the origin (h_n = h0) and the four daughters at the
// corners (±s, ±s), s = eps·d_ref/2, of an axis-aligned square of side
// eps·d_ref (h_d = alpha·h0). h(x) is constant over the influence domain, one of
// two cases (HCase): h(x) = h0 or h(x) = alpha·h0, so ∇W_j has no ∂h/∂x term.
//
// UNITS. E has dimension length^-4 in 2D (∇W ~ L^-3, squared, times an area),
// so the paper's threshold 0.009 only means something in a stated length
// unit. ASSUMPTION: the paper evaluated E with d_ref = 1, i.e. all lengths in
// units of the initial spacing; here h0 = h_over_dref, s = eps/2. (Metres
// cannot be meant: its two dam-break runs have d_ref = 0.83 m and 1.67 m and
// would need two different Fig. 1 maps.) E in units of h0 is E · h_over_dref^4.
// Exact scaling: E(eps, alpha, r) · r^4 = E(eps/r, alpha, 1), so the map at any
// h0/d_ref = r is the r = 1 map with eps stretched by r.
// Fig. 1 (E < 0.009 in BOTH cases contains (0.55, 0.7)) holds only for
// h0/d_ref in [0.956, 1.111] (d_ref units) or [0.949, 1.064] (h0 units); at
// h0/d_ref = 1 the two unit conventions coincide, so the reading
// "h0 = d_ref, E in units of d_ref = h0" is the one taken (kFig1HOverDref).
// At the case default h/dx = 1.3, E(0.55, 0.7) = 0.0122 / 0.0196: outside.
//
// Pure math: no MPI, no I/O.
#pragma once

#include <optional>
#include <vector>

namespace sph::refine {

/// The smoothing length field h(x) of eq. 11 over the influence domain.
enum class HCase {
  H0,       ///< h(x) = h0 everywhere (refined particle among unrefined ones)
  AlphaH0,  ///< h(x) = alpha·h0 everywhere (among already refined particles)
};

/// Composite tensor-product Gauss–Legendre rule over the quadrant [0, R]²
/// (the integrand has the square pattern's D4 symmetry, so E = 4 × quadrant).
/// R covers the union of all five supports. The 1D breakpoints (the same in x
/// and y) include every centre coordinate (0, ±s) and the projections x_j ± h,
/// x_j ± 2h of every kernel's kink circles (q = 1, q = 2); between breakpoints
/// the interval is split into pieces no longer than h_loc / cells_per_h, h_loc
/// the smallest symmetrised smoothing length of the kernels whose support
/// covers that piece in x. The cell count so stays bounded as alpha → 0,
/// while the small daughter kernels are resolved. The integrand is C¹ (∇W of
/// the cubic spline has a continuous first derivative; its second derivative
/// jumps on the kink circles), so the rule converges like cells_per_h^-3
/// rather than spectrally. Measured against {48, 6} over eps, alpha in
/// {0.1, 0.2, .., 1}, h0/d_ref in {1, 1.3}: the defaults {6, 4} err by
/// < 4e-6 relative where E >= 0.1 and by < 2e-7 absolute (< 6e-5 relative)
/// where E < 0.1, i.e. far below the 0.009 threshold's scale;
/// tests/test_kernel_error.cpp checks this at a few points.
struct Quadrature {
  int cells_per_h = 6;   ///< sub-intervals per local smoothing length (>= 1)
  int gauss_points = 4;  ///< Gauss–Legendre points per cell and direction (1..8)
};

/// h0/d_ref that reproduces the paper's Fig. 1 (see UNITS above; the band is
/// [0.956, 1.111]; tests/test_kernel_error.cpp checks 1.0 in, 1.3 and 0.9 out).
inline constexpr double kFig1HOverDref = 1.0;
/// The threshold of the paper's Fig. 1 [d_ref^-4].
inline constexpr double kFig1Threshold = 0.009;

/// Kernel gradient error E of eq. 11 [d_ref^-4] for the 2D cubic spline
/// (square pattern, 4 daughters, share 1/4), or with dimension 3 for the 3D
/// cubic spline and the cube pattern (8 daughters at (+-s, +-s, +-s), share
/// 1/8; E in d_ref^-5, exact scaling E(eps, alpha, r) r^5 = E(eps/r,
/// alpha, 1)). The paper's threshold is a 2D figure: none is published for
/// 3D. Preconditions: eps >= 0, alpha > 0, h_over_dref > 0, dimension 2 or
/// 3 (throws std::invalid_argument otherwise).
double kernel_gradient_error(double eps, double alpha, double h_over_dref, HCase which,
                             const Quadrature& q = {}, int dimension = 2);

/// One grid point of the map.
struct KernelErrorPoint {
  double epsilon = 0;
  double alpha = 0;
  double error_h0 = 0;        ///< E with h(x) = h0 [d_ref^-4]
  double error_alpha_h0 = 0;  ///< E with h(x) = alpha·h0 [d_ref^-4]
};

/// E over the grid (eps_i, alpha_j) = (i·step, j·step), i, j = 1..n,
/// n = round(1/step) (so the grid covers (0, 1]²). When 1/step is an integer
/// the values are computed as i/n (the integer multiple i·step, correctly
/// rounded, so 0.5, 0.55 and 0.7 are the same doubles as those literals);
/// otherwise as i·step. Points are ordered eps-major (eps outer, alpha inner).
struct KernelErrorMap {
  double h_over_dref = 0;
  int dimension = 2;
  double step = 0;
  int n = 0;  ///< grid points per axis
  std::vector<KernelErrorPoint> points;

  const KernelErrorPoint& at(int i_eps, int i_alpha) const {  // 1-based indices
    return points[static_cast<std::size_t>(i_eps - 1) * static_cast<std::size_t>(n) +
                  static_cast<std::size_t>(i_alpha - 1)];
  }
};

/// Grid coordinate i·step (see KernelErrorMap).
double grid_value(int i, double step);

/// Computes the map; parallel over grid points with OpenMP when compiled with
/// it (each E is independent; the result does not depend on the thread count).
KernelErrorMap kernel_error_map(double h_over_dref, double step = 0.025, const Quadrature& q = {},
                                int dimension = 2);

/// Selection rule for (eps, alpha) (paper sec. 3.5: small E in both cases,
/// alpha not too large, eps neither clumped nor spaced out):
///   among the grid points with alpha <= alpha_max and eps_min <= eps <= eps_max,
///   minimise max(E_h0, E_alpha_h0); ties go to the smaller alpha, then to the
///   eps closer to 0.5.
/// Defaults: eps in [0.4, 0.6] keeps the daughters within ±20% of the uniform
/// refined lattice (eps = 0.5 puts them at spacing d_ref/2, the same as
/// between neighbouring families); alpha <= 0.7 caps a daughter's support at
/// 1.4× that of a particle of the refined lattice (alpha = 0.5), about twice
/// its neighbour count. Both bounds are the paper's point's (0.55, 0.7)
/// neighbourhood made explicit; E decreases towards alpha = 1 and eps = 0
/// (E = 0 there: the split is a no-op), so without them the rule would pick
/// that corner. In practice alpha = alpha_max is active and the rule returns
/// the eps of the error valley at that alpha: (0.55, 0.7) at h0/d_ref = 1,
/// (0.6, 0.7) at 1.3 (eps_max active; the valley is at eps ≈ 0.7 there, and
/// max E = 0.0094 > 0.009).
struct SelectionRule {
  double eps_min = 0.4;
  double eps_max = 0.6;
  double alpha_max = 0.7;
};

/// The selected point, or nullopt when no grid point satisfies the bounds.
/// `below_threshold` tells whether both errors are below kFig1Threshold.
struct Selection {
  KernelErrorPoint point;
  bool below_threshold = false;
};
std::optional<Selection> select_refinement_parameters(const KernelErrorMap& map,
                                                      const SelectionRule& rule = {});

}  // namespace sph::refine
