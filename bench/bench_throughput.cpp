// Throughput of the dam break on one rank: particle-steps per second, the
// split of step time between phases, and bytes of memory per particle,
// against the bare loop (bench/bare_loop.hpp) of the same column run in the
// same process, interleaved repeat by repeat.
//   bench_throughput [--dimension 2|3] [--dx DX] [--steps N] [--threads T] [--repeat R] [--no-bare]
//                    [--bare-simd] [--case FILE] [--set key=value ...]
// 2D: cases/dambreak.yaml, the bare loop on the 25 m square column at dx.
// 3D: cases/dambreak_3d.yaml (the column 25 x 10 x 25 m), the 3D bare loop
// on a cube of as many particles (n = round(cbrt(N))) at the same dx.
// Prints one line per repeat and the medians. Not a test: never run by ctest.
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "app/runner.hpp"
#include "bench/bare_loop.hpp"
#include "src/scene.hpp"

int main(int argc, char** argv) {
  sph::mpi::Environment env(argc, argv);
  sph::mpi::Comm comm;
  double dx = 0.416667;
  int steps = 200, threads = 1, repeat = 3, dimension = 2;
  std::string case_file;
  CLI::App app{"splitsph throughput benchmark"};
  app.add_option("--dimension", dimension, "2 or 3")->check(CLI::IsMember({2, 3}));
  app.add_option("--case", case_file, "default cases/dambreak.yaml (2D) or cases/dambreak_3d.yaml (3D)");
  app.add_option("--dx", dx, "particle spacing [m] (0.416667: 3600 particles; 0.0520833: 230,400)");
  app.add_option("--steps", steps);
  app.add_option("--threads", threads);
  app.add_option("--repeat", repeat);
  bool no_bare = false, bare_simd = false;
  app.add_flag("--no-bare", no_bare, "skip the bare loop");
  app.add_flag("--bare-simd", bare_simd, "also run the bare loop's SIMD variant (compacted neighbours)");
  std::vector<std::string> sets;
  app.add_option("--set", sets, "extra case overrides key.path=value");
  CLI11_PARSE(app, argc, argv);
  if (case_file.empty())
    case_file = SPLITSPH_SOURCE_DIR +
                std::string(dimension == 3 ? "/cases/dambreak_3d.yaml" : "/cases/dambreak.yaml");
  const auto bench = [&]<int Dim>() {
    std::vector<double> rates, bare_rates, ratios;
    for (int rep = 0; rep < repeat; ++rep) {
      sph::app::RunOptions opt;
      opt.quiet = true;
      opt.write_outputs = false;
      opt.threads = threads;
      std::vector<std::string> ov{"resolution.dx=" + std::to_string(dx), "output.snapshot_every=0",
                                  "time.max_steps=" + std::to_string(steps)};
      ov.insert(ov.end(), sets.begin(), sets.end());
      const auto cfg = sph::load_case(case_file, ov);
      sph::app::Runner<Dim> r(comm, cfg, opt);
      r.initialise();
      const auto t0 = std::chrono::steady_clock::now();
      while (!r.finished()) r.step();
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double rate = r.particle_steps() / wall / comm.size();
      if (comm.root()) std::printf("wall %.4f s for %d steps on %d rank(s)\n", wall, steps, comm.size());
      {
        const auto pairs = comm.allgather(r.times().pairs);
        const auto owned = comm.allgather(static_cast<std::uint64_t>(r.particles().n_owned));
        if (comm.root() && comm.size() > 1) {
          std::printf("per rank: pair-loop seconds / particles:");
          for (int k = 0; k < comm.size(); ++k)
            std::printf("  %.3f / %llu", pairs[static_cast<std::size_t>(k)],
                        static_cast<unsigned long long>(owned[static_cast<std::size_t>(k)]));
          std::printf("\n");
        }
      }
      rates.push_back(rate);
      if (!no_bare && comm.size() == 1) {
        // The bare loop on the unrefined column of the same spacing (2D:
        // the dam break's 25 m square; 3D: a cube of as many particles as
        // the unrefined 3D column), one thread, the same number of steps.
        const int side = Dim == 2
                             ? static_cast<int>(std::lround(25.0 / dx))
                             : static_cast<int>(std::lround(std::cbrt(sph::estimate_particle_count(cfg))));
        const auto b = Dim == 2 ? bare::run(side, dx, steps) : bare::run3d(side, dx, steps);
        bare_rates.push_back(b.rate);
        ratios.push_back(rate / b.rate);
        std::printf("bare loop: %zu particles  %.3g particle-steps/s  %.1f neighbours/particle  ratio %.3f\n",
                    b.particles, b.rate, b.pairs_per_particle, rate / b.rate);
        if (bare_simd) {
          const auto v = Dim == 2 ? bare::run(side, dx, steps, true) : bare::run3d(side, dx, steps, true);
          std::printf("bare loop, SIMD variant: %.3g particle-steps/s  %.3f x the scalar bare loop\n", v.rate,
                      v.rate / b.rate);
        }
      }
      const auto& t = r.times();
      const double total = t.neighbour + t.pairs + t.integration + t.halo + t.migration + t.output +
                           t.probes + t.refine + t.rebalance;
      struct rusage ru {};
      getrusage(RUSAGE_SELF, &ru);
      const double n = static_cast<double>(r.particles().n_owned);
      if (comm.root())
        std::printf(
            "particles %.0f  steps %llu  wall %.3f s  %.3g particle-steps/s/rank  | neighbour %.1f%%  pairs "
            "%.1f%%  integration %.1f%%  halo+ghosts %.1f%%  migration %.1f%%  refine %.1f%%  rebalance "
            "%.1f%% "
            " "
            "output+probes %.1f%%  | split %llu  rebalances %llu | max RSS %.0f bytes/particle\n",
            n * comm.size(), static_cast<unsigned long long>(r.steps()), wall, rate,
            100 * t.neighbour / total, 100 * t.pairs / total, 100 * t.integration / total,
            100 * t.halo / total, 100 * t.migration / total, 100 * t.refine / total,
            100 * t.rebalance / total, 100 * (t.output + t.probes) / total,
            static_cast<unsigned long long>(r.particles_split()),
            static_cast<unsigned long long>(r.rebalances()), static_cast<double>(ru.ru_maxrss) * 1024.0 / n);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : v[v.size() / 2];
    };
    if (comm.root()) {
      std::printf("median %.4g particle-steps/s per rank over %d repeats\n", median(rates), repeat);
      if (!bare_rates.empty())
        std::printf("median bare loop %.4g particle-steps/s; median ratio %.3f\n", median(bare_rates),
                    median(ratios));
    }
  };
  try {
    if (dimension == 3)
      bench.template operator()<3>();
    else
      bench.template operator()<2>();
  } catch (const std::exception& e) {
    if (comm.root()) std::fprintf(stderr, "bench_throughput: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
