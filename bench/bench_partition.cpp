// Partition quality on real particle distributions, by simulation of P ranks
// on one process: the METIS block map (the rebalancer's, mpi/partition.hpp)
// against the equal-cost slab map, at P = 16, 64, 256, 1024 by default.
//
//   bench_partition A.h5 [B.h5] [--lower X,Y] [--upper X,Y] [--cell C]
//                   [--block-cells K] [--periodic AXES] [--ranks 16,64,...]
//
// A.h5, B.h5: splitsph snapshots (/particles/position, N x dim float64). The
// block grid is BlockDecomposition's (a block is K neighbour cells of side
// C; C defaults to 2 max(smoothing_length) of A, the interaction range the
// runner uses; tank defaults to the dam break's [0,0]-[150,60]; --periodic
// lists periodic axes, e.g. "0"). Per-block cost = particle count.
//
// Table 1, on A: imbalance (max/mean particles per rank); halo per owned
// particle as the halo plan sends it (a particle goes to every other rank
// owning a block that its range box [x - C, x + C] overlaps, periodic wrap
// included), the largest rank's halo over the mean owned count, and the
// looser count of the particles in other ranks' blocks adjacent to a rank's
// blocks; the time to compute the map.
// Table 2, A -> B (only with B): the map computed on A is stale on B
// (imbalance); the map recomputed on B's cost, relabelled to overlap the old
// one (relabel_to_overlap), and the particles of B whose owner changes
// (with and without the relabelling).
// Not a test: never run by ctest.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/hdf5_file.hpp"
#include "mpi/comm.hpp"
#include "mpi/decomposition.hpp"
#include "mpi/partition.hpp"

namespace {

namespace io = sph::io;
namespace smpi = sph::mpi;

struct Options {
  std::string snap_a, snap_b;
  std::vector<double> lower{0, 0}, upper{150, 60};
  double cell = 0;  // 0: 2 max(h) of A
  int block_cells = 2;
  std::vector<int> periodic_axes;
  std::vector<int> ranks{16, 64, 256, 1024};
};

std::vector<double> parse_doubles(const std::string& s) {
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stod(item));
  return v;
}
std::vector<int> parse_ints(const std::string& s) {
  std::vector<int> v;
  for (double d : parse_doubles(s)) v.push_back(static_cast<int>(d));
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  std::vector<std::string> pos;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument("bench_partition: " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--lower")
      o.lower = parse_doubles(value());
    else if (a == "--upper")
      o.upper = parse_doubles(value());
    else if (a == "--cell")
      o.cell = std::stod(value());
    else if (a == "--block-cells")
      o.block_cells = std::stoi(value());
    else if (a == "--periodic")
      o.periodic_axes = parse_ints(value());
    else if (a == "--ranks")
      o.ranks = parse_ints(value());
    else if (!a.empty() && a[0] == '-')
      throw std::invalid_argument("bench_partition: unknown option " + a);
    else
      pos.push_back(a);
  }
  if (pos.empty() || pos.size() > 2)
    throw std::invalid_argument(
        "usage: bench_partition A.h5 [B.h5] [--lower X,Y] [--upper X,Y] [--cell C] [--block-cells K] "
        "[--periodic AXES] [--ranks 16,64,256,1024]");
  o.snap_a = pos[0];
  if (pos.size() == 2) o.snap_b = pos[1];
  return o;
}

struct Snapshot {
  std::string path;
  double time = 0;
  int dim = 2;
  std::vector<double> x;  // N x dim, row-major
  double h_max = 0;
  std::size_t size() const { return x.size() / static_cast<std::size_t>(dim); }
};

Snapshot read_snapshot(const smpi::Comm& comm, const std::string& path) {
  Snapshot s;
  s.path = path;
  auto f = io::File::open(comm, path);
  s.time = f.read_attribute<double>("time");
  s.dim = f.read_attribute<int>("dimension");
  const auto g = f.open_group("particles");
  const std::uint64_t n = g.dataset_info("position").shape.at(0);
  s.x = io::read_rows<double>(g, comm, "position", 0, n, static_cast<std::size_t>(s.dim));
  if (g.exists("smoothing_length")) {
    const auto h = io::read_rows<double>(g, comm, "smoothing_length", 0, n, 1);
    for (double v : h) s.h_max = std::max(s.h_max, v);
  }
  return s;
}

/// METIS prints its own complaints to stdout; keep them out of the table.
template <class F>
auto quiet_stdout(F&& f) {
  std::fflush(stdout);
  const int saved = dup(1);
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) dup2(null, 1);
  auto r = f();
  std::fflush(stdout);
  if (saved >= 0) dup2(saved, 1);
  if (null >= 0) close(null);
  if (saved >= 0) close(saved);
  return r;
}

template <int Dim>
struct Scene {
  using D = smpi::BlockDecomposition<Dim>;
  const D& dec;
  double range;                     // interaction range [m]
  sph::Vec<Dim> block_size;         // [m]
  std::vector<std::int64_t> block;  // per particle
  std::vector<double> cost;         // per block

  Scene(const D& d, double r, int block_cells, const Snapshot& s)
      : dec(d), range(r), block_size(d.cell_size() * static_cast<double>(block_cells)) {
    cost.assign(static_cast<std::size_t>(d.grid().count()), 0.0);
    for (std::size_t i = 0; i < s.size(); ++i) {
      sph::Vec<Dim> x;
      for (int k = 0; k < Dim; ++k) x[k] = s.x[i * Dim + static_cast<std::size_t>(k)];
      block.push_back(d.block_of(x));
      cost[static_cast<std::size_t>(block.back())] += 1.0;
    }
  }
};

struct Quality {
  double imbalance = 0;
  int empty_parts = 0;
  double halo_per_owned = 0;      // halo plan: sum of entries sent / N
  double max_halo_over_mean = 0;  // largest rank's halo / mean owned
  double adjacent_per_owned = 0;  // particles in other ranks' blocks adjacent to a rank's blocks / N
};

template <int Dim>
std::array<std::int64_t, Dim> coords(const smpi::BlockGrid& g, std::int64_t k) {
  std::array<std::int64_t, Dim> c{};
  for (int d = Dim - 1; d >= 0; --d) {
    c[static_cast<std::size_t>(d)] = k % g.dims[static_cast<std::size_t>(d)];
    k /= g.dims[static_cast<std::size_t>(d)];
  }
  return c;
}

/// Calls f(block) for every block of the box [lo, hi] of block coordinates
/// (wrapped on periodic axes, clipped on the others); on an axis of fewer
/// than 3 blocks a block may come twice.
template <int Dim, class F>
void for_blocks(const smpi::BlockGrid& g, std::array<std::int64_t, Dim> lo, std::array<std::int64_t, Dim> hi,
                F&& f) {
  for (int d = 0; d < Dim; ++d) {
    const auto D = g.dims[static_cast<std::size_t>(d)];
    auto& a = lo[static_cast<std::size_t>(d)];
    auto& b = hi[static_cast<std::size_t>(d)];
    if (g.periodic[static_cast<std::size_t>(d)]) {
      if (b - a + 1 >= D) {
        a = 0;
        b = D - 1;
      }
    } else {
      a = std::clamp<std::int64_t>(a, 0, D - 1);
      b = std::clamp<std::int64_t>(b, 0, D - 1);
    }
  }
  std::array<std::int64_t, Dim> c = lo;
  while (true) {
    std::int64_t k = 0;
    for (int d = 0; d < Dim; ++d) {
      const auto D = g.dims[static_cast<std::size_t>(d)];
      k = k * D + ((c[static_cast<std::size_t>(d)] % D) + D) % D;
    }
    f(k);
    int d = Dim - 1;
    while (d >= 0 && c[static_cast<std::size_t>(d)] == hi[static_cast<std::size_t>(d)]) {
      c[static_cast<std::size_t>(d)] = lo[static_cast<std::size_t>(d)];
      --d;
    }
    if (d < 0) break;
    ++c[static_cast<std::size_t>(d)];
  }
}

template <int Dim>
Quality quality(const Scene<Dim>& sc, const Snapshot& s, const std::vector<int>& map, int P) {
  Quality q;
  const auto& g = sc.dec.grid();
  const auto P_ = static_cast<std::size_t>(P);
  std::vector<double> owned(P_, 0.0), halo(P_, 0.0), adjacent(P_, 0.0);
  for (std::size_t k = 0; k < map.size(); ++k) owned[static_cast<std::size_t>(map[k])] += sc.cost[k];
  const double N = static_cast<double>(s.size());
  q.imbalance = smpi::map_imbalance(map, sc.cost, P);
  q.empty_parts = static_cast<int>(std::count(owned.begin(), owned.end(), 0.0));

  // Halo plan: each particle to every other owner of a block its box overlaps.
  const auto origin = sc.dec.origin();
  std::vector<int> dest;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const int own = map[static_cast<std::size_t>(sc.block[i])];
    std::array<std::int64_t, Dim> lo{}, hi{};
    for (int d = 0; d < Dim; ++d) {
      const double b = sc.block_size[d];
      const double xd = s.x[i * Dim + static_cast<std::size_t>(d)] - origin[d];
      lo[static_cast<std::size_t>(d)] = static_cast<std::int64_t>(std::floor((xd - sc.range) / b));
      hi[static_cast<std::size_t>(d)] = static_cast<std::int64_t>(std::floor((xd + sc.range) / b));
    }
    dest.clear();
    for_blocks<Dim>(g, lo, hi, [&](std::int64_t k) {
      const int r = map[static_cast<std::size_t>(k)];
      if (r != own && std::find(dest.begin(), dest.end(), r) == dest.end()) dest.push_back(r);
    });
    for (int r : dest) halo[static_cast<std::size_t>(r)] += 1.0;
  }
  // Adjacent blocks: for each rank, the other ranks' blocks among the 3^Dim
  // neighbours of its blocks, each counted once per rank.
  std::vector<std::pair<int, std::int64_t>> seen;
  for (std::size_t k = 0; k < map.size(); ++k) {
    const auto c = coords<Dim>(g, static_cast<std::int64_t>(k));
    std::array<std::int64_t, Dim> lo{}, hi{};
    for (int d = 0; d < Dim; ++d) {
      lo[static_cast<std::size_t>(d)] = c[static_cast<std::size_t>(d)] - 1;
      hi[static_cast<std::size_t>(d)] = c[static_cast<std::size_t>(d)] + 1;
    }
    for_blocks<Dim>(g, lo, hi, [&](std::int64_t kk) {
      if (map[static_cast<std::size_t>(kk)] != map[k] && sc.cost[static_cast<std::size_t>(kk)] > 0)
        seen.emplace_back(map[k], kk);
    });
  }
  std::sort(seen.begin(), seen.end());
  seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
  for (const auto& [r, kk] : seen)
    adjacent[static_cast<std::size_t>(r)] += sc.cost[static_cast<std::size_t>(kk)];

  double hsum = 0, asum = 0, hmax = 0;
  for (std::size_t r = 0; r < P_; ++r) {
    hsum += halo[r];
    asum += adjacent[r];
    hmax = std::max(hmax, halo[r]);
  }
  q.halo_per_owned = hsum / N;
  q.adjacent_per_owned = asum / N;
  q.max_halo_over_mean = hmax / (N / P);
  return q;
}

struct Row {
  int P = 0;
  std::string name;
  std::optional<std::vector<int>> map;  // nullopt: METIS refused (why)
  std::string why;
  double ms = 0;
};

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

template <int Dim>
int run(const smpi::Comm& comm, const Options& o, const Snapshot& a, const std::optional<Snapshot>& b) {
  using D = smpi::BlockDecomposition<Dim>;
  typename D::Geometry geo;
  if (o.lower.size() != Dim || o.upper.size() != Dim)
    throw std::invalid_argument("bench_partition: --lower/--upper need " + std::to_string(Dim) + " values");
  for (int d = 0; d < Dim; ++d) {
    geo.lower[d] = o.lower[static_cast<std::size_t>(d)];
    geo.upper[d] = o.upper[static_cast<std::size_t>(d)];
  }
  for (int ax : o.periodic_axes) {
    if (ax < 0 || ax >= Dim) throw std::invalid_argument("bench_partition: --periodic axis out of range");
    geo.periodic[static_cast<std::size_t>(ax)] = true;
  }
  const double cell = o.cell > 0 ? o.cell : 2.0 * a.h_max;
  if (!(cell > 0))
    throw std::invalid_argument("bench_partition: no --cell and no smoothing_length in " + a.path);
  geo.min_cell = cell;
  geo.block_cells = o.block_cells;
  const D dec(comm, geo);  // one process: only the block grid and block_of are used
  const Scene<Dim> sa(dec, cell, o.block_cells, a);
  std::optional<Scene<Dim>> sb;
  if (b) sb.emplace(dec, cell, o.block_cells, *b);

  const auto& g = dec.grid();
  auto nonempty = [](const std::vector<double>& c) {
    return std::count_if(c.begin(), c.end(), [](double v) { return v > 0; });
  };
  std::printf("A: %s (t = %g s, %zu particles, %lld non-empty blocks)\n", a.path.c_str(), a.time, a.size(),
              static_cast<long long>(nonempty(sa.cost)));
  if (b)
    std::printf("B: %s (t = %g s, %zu particles, %lld non-empty blocks)\n", b->path.c_str(), b->time,
                b->size(), static_cast<long long>(nonempty(sb->cost)));
  std::printf("block grid");
  for (int d = 0; d < Dim; ++d)
    std::printf("%s%lld", d ? " x " : " ", static_cast<long long>(g.dims[static_cast<std::size_t>(d)]));
  std::printf(" blocks of %d cells of %g m (range %g m)\n\n", o.block_cells, cell, cell);

  auto metis = [](const Scene<Dim>& sc, int P, Row& r) {
    const auto t0 = std::chrono::steady_clock::now();
    r.map = quiet_stdout([&] { return smpi::partition_blocks(sc.dec.grid(), sc.cost, P, &r.why); });
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  auto slab = [](const Scene<Dim>& sc, int P, Row& r) {
    const auto t0 = std::chrono::steady_clock::now();
    r.map = smpi::slab_partition(sc.dec.grid(), sc.cost, P);
    r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };

  std::printf(
      "| P | map | imbalance | empty ranks | halo / owned | max rank halo / mean owned | "
      "adjacent-block halo / owned | map ms |\n|---|---|---|---|---|---|---|---|\n");
  std::vector<std::array<Row, 2>> rows_a;
  for (int P : o.ranks) {
    std::array<Row, 2> rr;
    rr[0].P = rr[1].P = P;
    rr[0].name = "METIS";
    rr[1].name = "slab";
    metis(sa, P, rr[0]);
    slab(sa, P, rr[1]);
    for (const auto& r : rr) {
      if (!r.map) {
        std::printf("| %d | %s | failed: %s | | | | | %.1f |\n", P, r.name.c_str(), r.why.c_str(), r.ms);
        continue;
      }
      const auto q = quality(sa, a, *r.map, P);
      std::printf("| %d | %s | %.3f | %d | %.3f | %.2f | %.3f | %.1f |\n", P, r.name.c_str(), q.imbalance,
                  q.empty_parts, q.halo_per_owned, q.max_halo_over_mean, q.adjacent_per_owned, r.ms);
    }
    rows_a.push_back(std::move(rr));
  }
  if (!b) return 0;

  std::printf(
      "\nRebalance A -> B: the map of A on B's cost, then the map of B relabelled to overlap it.\n\n"
      "| P | map | stale imbalance on B | imbalance after | moved | moved %% of N | moved without relabel "
      "| halo / owned after |\n|---|---|---|---|---|---|---|---|\n");
  const double N = static_cast<double>(b->size());
  for (auto& rr : rows_a) {
    for (auto& ra : rr) {
      const int P = ra.P;
      Row rb;
      rb.P = P;
      rb.name = ra.name;
      if (ra.name == "METIS")
        metis(*sb, P, rb);
      else
        slab(*sb, P, rb);
      if (!ra.map || !rb.map) {
        std::printf("| %d | %s | %s | | | | | |\n", P, ra.name.c_str(),
                    ("failed: " + (ra.map ? rb.why : ra.why)).c_str());
        continue;
      }
      const double stale = smpi::map_imbalance(*ra.map, sb->cost, P);
      const auto relabelled = smpi::relabel_to_overlap(*ra.map, *rb.map, sb->cost, P);
      std::uint64_t moved = 0, moved_raw = 0;
      for (const auto k : sb->block) {
        const auto kk = static_cast<std::size_t>(k);
        moved += (*ra.map)[kk] != relabelled[kk];
        moved_raw += (*ra.map)[kk] != (*rb.map)[kk];
      }
      const auto q = quality(*sb, *b, relabelled, P);
      std::printf("| %d | %s | %.3f | %.3f | %llu | %s | %llu | %.3f |\n", P, ra.name.c_str(), stale,
                  q.imbalance, static_cast<unsigned long long>(moved),
                  fmt("%.1f", 100.0 * static_cast<double>(moved) / N).c_str(),
                  static_cast<unsigned long long>(moved_raw), q.halo_per_owned);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  sph::mpi::Environment env(argc, argv);
  smpi::Comm comm;
  try {
    if (comm.size() != 1) throw std::runtime_error("bench_partition: run it on one process");
    const Options o = parse(argc, argv);
    const Snapshot a = read_snapshot(comm, o.snap_a);
    std::optional<Snapshot> b;
    if (!o.snap_b.empty()) {
      b = read_snapshot(comm, o.snap_b);
      if (b->dim != a.dim) throw std::runtime_error("bench_partition: snapshots of different dimension");
    }
    if (a.dim == 2) return run<2>(comm, o, a, b);
    if (a.dim == 3) return run<3>(comm, o, a, b);
    throw std::runtime_error("bench_partition: dimension " + std::to_string(a.dim) + " in " + a.path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
