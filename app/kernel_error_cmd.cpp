// `splitsph kernel-error` (see the header).
#include "app/kernel_error_cmd.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

namespace sph {
namespace {

/// Single-quotes a path for /bin/sh.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string tools_dir() {
  if (const char* env = std::getenv("SPLITSPH_TOOLS_DIR"); env != nullptr && *env != '\0') return env;
#ifdef SPLITSPH_SOURCE_DIR
  return std::string(SPLITSPH_SOURCE_DIR) + "/tools";
#else
  return {};
#endif
}

}  // namespace

int kernel_error_main(const KernelErrorOptions& opt) {
  using refine::HCase;
  if (!(opt.h_over_dx > 0.0) || !(opt.step > 0.0) || opt.step > 0.5) {
    std::fprintf(stderr, "kernel-error: need h-over-dx > 0 and 0 < step <= 0.5; got %g, %g\n", opt.h_over_dx,
                 opt.step);
    return 1;
  }
  namespace fs = std::filesystem;
  const fs::path dir(opt.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "kernel-error: cannot create '%s': %s\n", dir.c_str(), ec.message().c_str());
    return 1;
  }

  const auto t0 = std::chrono::steady_clock::now();
  if (opt.dimension != 2 && opt.dimension != 3) {
    std::fprintf(stderr, "kernel-error: dimension must be 2 or 3; got %d\n", opt.dimension);
    return 1;
  }
  const int D = opt.dimension;
  const refine::KernelErrorMap map = refine::kernel_error_map(opt.h_over_dx, opt.step, {}, D);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const fs::path csv = dir / "kernel_error.csv";
  {
    std::FILE* f = std::fopen(csv.c_str(), "w");
    if (f == nullptr) {
      std::fprintf(stderr, "kernel-error: cannot open '%s' for writing\n", csv.c_str());
      return 1;
    }
    std::fprintf(f, "epsilon,alpha,error_h0,error_alpha_h0\n");
    for (const auto& p : map.points)
      std::fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", p.epsilon, p.alpha, p.error_h0, p.error_alpha_h0);
    if (std::fclose(f) != 0) {
      std::fprintf(stderr, "kernel-error: write to '%s' failed\n", csv.c_str());
      return 1;
    }
  }

  if (D == 2)
    std::printf("kernel gradient error (eq. 11), h0/d_ref = %g, E in units of d_ref^-4, threshold %g\n",
                opt.h_over_dx, refine::kFig1Threshold);
  else
    std::printf(
        "kernel gradient error (eq. 11), 3D cube pattern (8 daughters), h0/d_ref = %g, E in units of "
        "d_ref^-5 (no published threshold in 3D)\n",
        opt.h_over_dx);
  std::printf("  %zu grid points (step %g) in %.2f s -> %s\n", map.points.size(), opt.step, seconds,
              csv.c_str());
  for (const auto& [e, a] : {std::pair{0.5, 0.5}, std::pair{0.55, 0.7}}) {
    const double e0 = refine::kernel_gradient_error(e, a, opt.h_over_dx, HCase::H0, {}, D);
    const double e1 = refine::kernel_gradient_error(e, a, opt.h_over_dx, HCase::AlphaH0, {}, D);
    std::printf("  (eps, alpha) = (%.2f, %.2f): E[h=h0] = %.5f, E[h=alpha h0] = %.5f%s\n", e, a, e0, e1,
                (D == 2 && e0 < refine::kFig1Threshold && e1 < refine::kFig1Threshold)
                    ? "  (both below threshold)"
                    : "");
  }
  const refine::SelectionRule rule;
  const auto sel = refine::select_refinement_parameters(map, rule);
  if (sel) {
    std::printf(
        "  selected (min max(E) over eps in [%g, %g], alpha <= %g): (%.3f, %.3f), E = %.5f / %.5f%s\n",
        rule.eps_min, rule.eps_max, rule.alpha_max, sel->point.epsilon, sel->point.alpha, sel->point.error_h0,
        sel->point.error_alpha_h0, (D == 3 || sel->below_threshold) ? "" : "  (NOT below threshold)");
  } else {
    std::printf("  selected: none (no grid point within the rule's bounds)\n");
  }

  if (!opt.png) return 0;
  const std::string tools = tools_dir();
  if (tools.empty()) {
    std::fprintf(stderr, "kernel-error: no tools dir (set SPLITSPH_TOOLS_DIR); PNG skipped\n");
    return 2;
  }
  const fs::path png = dir / "kernel_error.png";
  // 3D: no published threshold; the map shades E below the selected
  // point's larger error (the level the selection rule reached).
  const double level = D == 2 ? refine::kFig1Threshold
                              : (sel ? std::max(sel->point.error_h0, sel->point.error_alpha_h0) : 1.0);
  std::string cmd = "/usr/bin/python3 " + shell_quote(tools + "/plot_kernel_error.py") + " " +
                    shell_quote(csv.string()) + " " + shell_quote(png.string()) + " --h-over-dx " +
                    fmt(opt.h_over_dx) + " --threshold " + fmt(level) + " --dimension " + std::to_string(D);
  if (sel) cmd += " --selected " + fmt(sel->point.epsilon) + " " + fmt(sel->point.alpha);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "kernel-error: plotting failed (rc %d): %s\n", rc, cmd.c_str());
    return 2;
  }
  std::printf("  map -> %s\n", png.c_str());
  return 0;
}

}  // namespace sph
