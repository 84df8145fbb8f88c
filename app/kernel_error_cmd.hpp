// `splitsph kernel-error`: the paper's Fig. 1 map of the kernel gradient error
// (eq. 11, src/refine/kernel_error.hpp) over (eps, alpha) in (0, 1]².
//
// Writes <out_dir>/kernel_error.csv, columns exactly
//   epsilon,alpha,error_h0,error_alpha_h0      (%.17g; E in units of d_ref^-4)
// and, when png is set, <out_dir>/kernel_error.png made by
//   /usr/bin/python3 <tools dir>/plot_kernel_error.py
// where <tools dir> is $SPLITSPH_TOOLS_DIR if set, else SPLITSPH_SOURCE_DIR/tools
// (a compile definition of sph_app only). Prints E at (0.5, 0.5) and (0.55, 0.7) for both cases
// and the point chosen by sph::refine::select_refinement_parameters.
#pragma once

#include <string>

#include "src/refine/kernel_error.hpp"

namespace sph {

struct KernelErrorOptions {
  /// h0/d_ref. Default: the ratio for which the paper's Fig. 1 is reproduced
  /// (h0 = d_ref, see refine::kFig1HOverDref); the cases' default h/dx = 1.3
  /// is one `--h-over-dx 1.3` away.
  double h_over_dx = refine::kFig1HOverDref;
  double step = 0.025;  ///< grid step in eps and alpha
  int dimension = 2;    ///< 2: square pattern; 3: cube pattern (E in d_ref^-5)
  std::string out_dir = "out/kernel_error";
  bool png = true;  ///< run the plotting script
};

/// Returns 0 on success, 1 on a bad option or a failed write; a failed PNG
/// (no python3/matplotlib) is reported and returns 2, the CSV is kept.
int kernel_error_main(const KernelErrorOptions& opt);

}  // namespace sph
