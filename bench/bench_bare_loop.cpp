// The bare loop alone (bench/bare_loop.hpp), 2D or 3D, scalar or with its
// SIMD variant, interleaved round by round:
//   bench_bare_loop [--dimension 2|3] [--n N] [--steps S] [--repeat R]
// N particles per side (default 480 in 2D: 230,400; 60 in 3D: 216,000).
// Prints each round and the medians. Not a test: never run by ctest.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <vector>

#include "bench/bare_loop.hpp"

int main(int argc, char** argv) {
  int dim = 2, n = 0, steps = 20, repeat = 3;
  CLI::App app{"bare-loop benchmark"};
  app.add_option("--dimension", dim)->check(CLI::IsMember({2, 3}));
  app.add_option("--n", n, "particles per side (0: 480 in 2D, 60 in 3D)");
  app.add_option("--steps", steps);
  app.add_option("--repeat", repeat);
  CLI11_PARSE(app, argc, argv);
  if (n <= 0) n = dim == 2 ? 480 : 60;
  const double dx = 25.0 / n;  // the dam break's 25 m column
  std::vector<double> scalar, simd;
  for (int r = 0; r < repeat; ++r) {
    const auto a = dim == 2 ? bare::run(n, dx, steps, false) : bare::run3d(n, dx, steps, false);
    const auto b = dim == 2 ? bare::run(n, dx, steps, true) : bare::run3d(n, dx, steps, true);
    scalar.push_back(a.rate);
    simd.push_back(b.rate);
    std::printf(
        "%dD, %zu particles, %.1f neighbours each: scalar %.3g, SIMD variant %.3g particle-steps/s (%.3f)\n",
        dim, a.particles, a.pairs_per_particle, a.rate, b.rate, b.rate / a.rate);
  }
  std::sort(scalar.begin(), scalar.end());
  std::sort(simd.begin(), simd.end());
  std::printf("median: scalar %.4g, SIMD variant %.4g particle-steps/s\n", scalar[scalar.size() / 2],
              simd[simd.size() / 2]);
  return 0;
}
