// `splitsph plan` (see the header).
#include "app/plan_cmd.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <string_view>

#include "app/block_geometry.hpp"
#include "app/environment.hpp"
#include "app/exit_codes.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"
#include "mpi/dry_run.hpp"
#include "mpi/partition.hpp"
#include "mpi/sfc.hpp"

namespace sph::app {

namespace {

using Clock = std::chrono::steady_clock;
using mpi::Spread;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// METIS prints its complaints on stdout: they go to stderr while f runs, so
/// that the stdout of --json holds the JSON object alone.
template <class F>
auto stdout_to_stderr(F&& f) {
  std::fflush(stdout);
  const int saved = dup(1);
  if (saved >= 0) dup2(2, 1);
  auto r = f();
  std::fflush(stdout);
  if (saved >= 0) {
    dup2(saved, 1);
    close(saved);
  }
  return r;
}

/// The copies of --replicate per axis: "AxB[xC]" as given, or K on the grid
/// whose tiled tank is closest to a cube (the smallest ratio of its longest
/// to its shortest side; the first such grid in lexicographic order).
template <int Dim>
std::array<int, Dim> tiling(const std::string& spec, const Vec<Dim>& L) {
  std::array<int, Dim> k;
  k.fill(1);
  if (spec.empty()) return k;
  const auto bad = [&](const std::string& why) { return ConfigError("--replicate " + spec + ": " + why); };
  std::vector<long long> parts;
  std::size_t at = 0;
  while (at <= spec.size()) {
    const std::size_t x = std::min(spec.find('x', at), spec.size());
    const std::string p = spec.substr(at, x - at);
    if (p.empty() || p.find_first_not_of("0123456789") != std::string::npos || p.size() > 9)
      throw bad("expected a count K or counts per axis AxB" + std::string(Dim == 3 ? "xC" : "") +
                " (positive integers)");
    parts.push_back(std::stoll(p));
    at = x + 1;
  }
  for (const long long p : parts)
    if (p < 1) throw bad("counts must be at least 1");
  if (parts.size() == static_cast<std::size_t>(Dim)) {
    for (int d = 0; d < Dim; ++d)
      k[static_cast<std::size_t>(d)] = static_cast<int>(parts[static_cast<std::size_t>(d)]);
    return k;
  }
  if (parts.size() != 1) throw bad("give one count or " + std::to_string(Dim) + " (one per axis)");
  const long long K = parts[0];
  double best = std::numeric_limits<double>::infinity();
  std::array<int, Dim> t;
  // Every factorisation K = t_0 ... t_{Dim-1}: the divisors of K, Dim - 1 deep.
  std::vector<long long> div;
  for (long long a = 1; a * a <= K; ++a)
    if (K % a == 0) {
      div.push_back(a);
      if (a != K / a) div.push_back(K / a);
    }
  std::sort(div.begin(), div.end());
  const auto score = [&](const std::array<int, Dim>& f) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (int d = 0; d < Dim; ++d) {
      lo = std::min(lo, f[static_cast<std::size_t>(d)] * L[d]);
      hi = std::max(hi, f[static_cast<std::size_t>(d)] * L[d]);
    }
    return hi / lo;
  };
  for (const long long a : div) {
    if constexpr (Dim == 2) {
      t = {static_cast<int>(a), static_cast<int>(K / a)};
      if (const double s = score(t); s < best) best = s, k = t;
    } else {
      for (const long long b : div) {
        if ((K / a) % b != 0) continue;
        t = {static_cast<int>(a), static_cast<int>(b), static_cast<int>(K / a / b)};
        if (const double s = score(t); s < best) best = s, k = t;
      }
    }
  }
  return k;
}

/// Particles per block of one state (all copies), per part of a block
/// (mpi::BlockParts: the neighbours they reach), and the bounding box of the
/// original (untiled) positions.
template <int Dim>
struct Load {
  std::vector<double> particles;
  std::vector<float> parts;  ///< [block * parts per block + part]
  double total = 0;
  Vec<Dim> lo = Vec<Dim>::Constant(std::numeric_limits<double>::infinity());
  Vec<Dim> hi = Vec<Dim>::Constant(-std::numeric_limits<double>::infinity());
  double seconds = 0;
  std::string source;
};

template <int Dim>
class Planner {
 public:
  using V = Vec<Dim>;
  Planner(const CaseConfig& cfg, const PlanOptions& opt);
  PlanReport run();

 private:
  void add(Load<Dim>& l, const V& x) const;
  Load<Dim> scene_load() const;
  Load<Dim> snapshot_load(const std::string& path) const;
  Load<Dim> empty_load(std::string source) const;
  /// The first state with a splitting wave: its particles in the wave's boxes times the factor.
  Load<Dim> wave_load(Load<Dim>&& a, std::string* what) const;
  PlanMap partition(const Load<Dim>& l, int nparts) const;
  /// The second state (from the first, which it consumes, or --then) rebalanced from the first map.
  PlanSecond second_state(Load<Dim>&& a, const PlanMap& first) const;
  std::vector<PlanHybrid> hybrid(const Load<Dim>& a, int nodes) const;
  double cube_bound(double owned) const;

  const CaseConfig& cfg_;
  const PlanOptions& opt_;
  V tank_ = V::Zero();  ///< the case's tank extent per axis
  std::array<int, Dim> tiles_;
  std::vector<V> offsets_;  ///< of the copies
  mpi::BlockGeometry<Dim> geo_;
  std::unique_ptr<mpi::BlockLayout<Dim>> layout_;
  std::unique_ptr<mpi::BlockParts<Dim>> parts_;
  double range_ = 0;
};

template <int Dim>
Planner<Dim>::Planner(const CaseConfig& cfg, const PlanOptions& opt) : cfg_(cfg), opt_(opt) {
  geo_ = block_geometry<Dim>(cfg);
  range_ = interaction_range<Dim>(cfg);
  tank_ = geo_.upper - geo_.lower;
  tiles_ = tiling<Dim>(opt.replicate, tank_);
  double many = 1;
  for (int d = 0; d < Dim; ++d) many *= tiles_[static_cast<std::size_t>(d)];
  // An offset per copy (24 B in 3D): 1e7 copies take 240 MB.
  if (many > 1e7) throw ConfigError("--replicate " + opt.replicate + ": more than 1e7 copies");
  const auto copies = static_cast<std::int64_t>(many);
  for (std::int64_t c = 0; c < copies; ++c) {
    V o;
    std::int64_t r = c;
    for (int d = Dim - 1; d >= 0; --d) {
      o[d] = static_cast<double>(r % tiles_[static_cast<std::size_t>(d)]) * tank_[d];
      r /= tiles_[static_cast<std::size_t>(d)];
    }
    offsets_.push_back(o);
  }
  for (int d = 0; d < Dim; ++d)
    if (tiles_[static_cast<std::size_t>(d)] > 1)
      geo_.upper[d] = geo_.lower[d] + tiles_[static_cast<std::size_t>(d)] * tank_[d];
  try {
    layout_ = std::make_unique<mpi::BlockLayout<Dim>>(geo_);
  } catch (const std::runtime_error& e) {
    throw ConfigError(cfg.file + ": " + e.what());
  }
  parts_ = std::make_unique<mpi::BlockParts<Dim>>(*layout_, range_);
}

template <int Dim>
Load<Dim> Planner<Dim>::empty_load(std::string source) const {
  Load<Dim> l;
  l.source = std::move(source);
  l.particles.assign(static_cast<std::size_t>(layout_->grid.count()), 0.0);
  l.parts.assign(l.particles.size() * static_cast<std::size_t>(parts_->per_block()), 0.0f);
  return l;
}

template <int Dim>
void Planner<Dim>::add(Load<Dim>& l, const V& x) const {
  l.lo = l.lo.cwiseMin(x);
  l.hi = l.hi.cwiseMax(x);
  const auto n = static_cast<std::size_t>(parts_->per_block());
  for (const V& o : offsets_) {
    const V y = x + o;
    const auto k = static_cast<std::size_t>(layout_->block_of(y));
    l.particles[k] += 1;
    l.parts[k * n + static_cast<std::size_t>(parts_->part_of(y))] += 1;
  }
  l.total += static_cast<double>(offsets_.size());
}

template <int Dim>
Load<Dim> Planner<Dim>::scene_load() const {
  const auto t0 = Clock::now();
  Load<Dim> l = empty_load("the case's scene");
  // The run's own enumeration (its cost per particle is 1 before the first evaluation).
  visit_scene_costs<Dim>(cfg_, make_eos(cfg_), [&](const V& x, double) { add(l, x); });
  l.seconds = seconds_since(t0);
  return l;
}

template <int Dim>
Load<Dim> Planner<Dim>::snapshot_load(const std::string& path) const {
  const auto t0 = Clock::now();
  Load<Dim> l = empty_load(path);
  const mpi::Comm self(MPI_COMM_SELF);
  auto f = io::File::open(self, path);
  const int dim = f.read_attribute<int>("dimension");
  if (dim != Dim)
    throw ConfigError(path + ": a " + std::to_string(dim) + "D snapshot, and " + cfg_.file + " is a " +
                      std::to_string(Dim) + "D case");
  const auto g = f.open_group(std::string(io::kParticlesGroup));
  const auto info = g.dataset_info("position");
  if (info.shape.size() != 2)
    throw ConfigError(path + ": dataset /particles/position is " + info.describe() + ", not N x " +
                      std::to_string(Dim));
  const std::uint64_t n = info.shape[0];
  constexpr std::uint64_t kPiece = 1u << 20;  // rows read at once (16 or 24 MB)
  for (std::uint64_t at = 0; at < n; at += kPiece) {
    const std::uint64_t end = std::min(n, at + kPiece);
    const auto rows = io::read_rows<double>(g, self, "position", at, end, Dim);
    for (std::size_t i = 0; i < end - at; ++i) {
      V x;
      for (int d = 0; d < Dim; ++d) x[d] = rows[i * Dim + static_cast<std::size_t>(d)];
      if (!x.allFinite())
        throw ConfigError(path + ": dataset /particles/position: row " + std::to_string(at + i) +
                          " is not finite");
      add(l, x);
    }
  }
  if (n == 0) throw ConfigError(path + ": no particles");
  l.seconds = seconds_since(t0);
  return l;
}

template <int Dim>
Load<Dim> Planner<Dim>::wave_load(Load<Dim>&& a, std::string* what) const {
  // The wave's boxes: --wave-box, else the case's refinement zones, else the
  // upper right quarter of the scene (upper half along x and along the last,
  // vertical axis), in the coordinates of one copy of the tank.
  std::vector<std::pair<V, V>> boxes;
  if (!opt_.wave_box.empty()) {
    V lo, hi;
    for (int d = 0; d < Dim; ++d) {
      lo[d] = opt_.wave_box[static_cast<std::size_t>(d)];
      hi[d] = opt_.wave_box[static_cast<std::size_t>(Dim + d)];
    }
    boxes.emplace_back(lo, hi);
  } else if (cfg_.refinement.criterion == RefinementCriterion::Zone && !cfg_.refinement.zones.empty()) {
    for (const ZoneSpec& z : cfg_.refinement.zones) {
      V lo, hi;
      for (int d = 0; d < Dim; ++d) {
        lo[d] = z.lower[static_cast<std::size_t>(d)];
        hi[d] = z.upper[static_cast<std::size_t>(d)];
      }
      boxes.emplace_back(lo, hi);
    }
  } else {
    V lo = a.lo, hi = a.hi;
    lo[0] = 0.5 * (a.lo[0] + a.hi[0]);
    lo[Dim - 1] = 0.5 * (a.lo[Dim - 1] + a.hi[Dim - 1]);
    boxes.emplace_back(lo, hi);
  }
  const double F = opt_.wave_factor > 0 ? opt_.wave_factor : static_cast<double>(1 << Dim);
  char buf[256];
  std::string where;
  for (const auto& [lo, hi] : boxes) {
    where += where.empty() ? "" : " and ";
    for (int d = 0; d < Dim; ++d) {
      std::snprintf(buf, sizeof buf, "%s[%.4g, %.4g]", d ? " x " : "", lo[d], hi[d]);
      where += buf;
    }
  }
  std::snprintf(buf, sizeof buf, "%g", F);
  *what = "a splitting wave: the particles of the blocks whose centre is in " + where +
          " (in every copy) x " + buf;
  Load<Dim> b = std::move(a);
  const auto& g = layout_->grid;
  const auto n = static_cast<std::size_t>(parts_->per_block());
  for (std::int64_t k = 0; k < g.count(); ++k) {
    if (!(b.particles[static_cast<std::size_t>(k)] > 0)) continue;
    std::int64_t r = k;
    V c;
    for (int d = Dim - 1; d >= 0; --d) {
      const auto i = r % g.dims[static_cast<std::size_t>(d)];
      r /= g.dims[static_cast<std::size_t>(d)];
      const double x = (static_cast<double>(i) + 0.5) * layout_->block_size[d];
      c[d] = geo_.lower[d] + (tiles_[static_cast<std::size_t>(d)] > 1 ? std::fmod(x, tank_[d]) : x);
    }
    for (const auto& [lo, hi] : boxes)
      if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all()) {
        b.particles[static_cast<std::size_t>(k)] *= F;
        for (std::size_t p = 0; p < n; ++p)
          b.parts[static_cast<std::size_t>(k) * n + p] *= static_cast<float>(F);
        break;
      }
  }
  return b;
}

template <int Dim>
PlanMap Planner<Dim>::partition(const Load<Dim>& l, int nparts) const {
  const std::vector<double>& particles = l.particles;
  PlanMap m;
  const auto t0 = Clock::now();
  // The run's first map (BlockDecomposition::initial_partition on rank 0);
  // its cost per particle is 1, so the particles are the cost.
  if (geo_.partitioner == mpi::Partitioner::kHilbert) {
    // The cuts on rank 0, then the map on every rank (from the cuts).
    m.cuts = mpi::first_cuts(layout_->grid, particles, nparts);
    m.map = mpi::map_of_cuts(mpi::HilbertCurve(layout_->grid), layout_->grid, m.cuts);
    m.seconds = seconds_since(t0);
    m.partitioner = "hilbert";
    m.box_cells = mpi::own_box_cells(layout_->grid, m.map, nparts, mpi::kOwnerBoxPad);
  } else {
    m.map = stdout_to_stderr(
        [&] { return mpi::first_map(layout_->grid, particles, nparts, !opt_.no_metis, &m.why); });
    m.seconds = seconds_since(t0);
    if (!m.why.empty() || opt_.no_metis) m.partitioner = "slab";
    if (opt_.no_metis) m.why = "--no-metis";
  }
  m.fig = mpi::map_figures(m.map, particles, particles, nparts);
  m.owned.assign(static_cast<std::size_t>(nparts), 0.0);
  for (std::size_t k = 0; k < m.map.size(); ++k) m.owned[static_cast<std::size_t>(m.map[k])] += particles[k];
  auto h = mpi::count_halo(*parts_, m.map, l.parts, nparts, 0);
  m.halo = std::move(h.received);
  m.halo_total = h.total;
  m.halo_max = *std::max_element(m.halo.begin(), m.halo.end());
  return m;
}

template <int Dim>
PlanSecond Planner<Dim>::second_state(Load<Dim>&& a, const PlanMap& first) const {
  PlanSecond s;
  Load<Dim> l;
  if (!opt_.then.empty()) {
    a = Load<Dim>();  // the first state is no longer needed
    l = snapshot_load(opt_.then);
    s.source = "the snapshot " + opt_.then;
  } else {
    l = wave_load(std::move(a), &s.source);
  }
  const std::vector<double>& b = l.particles;
  for (const double x : b) s.particles += x;
  const int P = opt_.ranks;
  s.imbalance_before = mpi::map_imbalance(first.map, b, P);
  s.imbalance_after = s.imbalance_before;
  // BlockDecomposition::rebalance: nothing on one rank or under the trigger.
  s.triggered = P > 1 && s.imbalance_before > cfg_.decomposition.rebalance_trigger;
  std::vector<int> map = first.map;
  if (s.triggered) {
    const auto t0 = Clock::now();
    std::optional<std::vector<int>> fresh;
    if (geo_.partitioner == mpi::Partitioner::kHilbert) {
      auto cuts = mpi::rebalanced_cuts(layout_->grid, first.cuts, b, P, cfg_.decomposition.rebalance_trigger);
      if (cuts) fresh = mpi::map_of_cuts(mpi::HilbertCurve(layout_->grid), layout_->grid, *cuts);
    } else {
      fresh = stdout_to_stderr(
          [&] { return mpi::rebalanced_map(layout_->grid, first.map, b, P, !opt_.no_metis, &s.why); });
      if (opt_.no_metis) s.why = "--no-metis";
    }
    s.seconds = seconds_since(t0);
    if (fresh) {
      s.adopted = true;
      map = std::move(*fresh);
      for (std::size_t k = 0; k < map.size(); ++k)
        if (map[k] != first.map[k]) s.moved += b[k];
      s.imbalance_after = mpi::map_imbalance(map, b, P);
    }
  }
  s.halo_total = mpi::count_halo(*parts_, map, l.parts, P, 0).total;
  s.block_particles = std::move(l.particles);
  s.map = std::move(map);
  return s;
}

template <int Dim>
std::vector<PlanHybrid> Planner<Dim>::hybrid(const Load<Dim>& a, int M) const {
  std::vector<PlanHybrid> out;
  const int C = opt_.cores_per_node;
  if (C <= 0) return out;
  for (int rpn = C; rpn >= 1; --rpn) {
    if (C % rpn != 0) continue;
    PlanHybrid c;
    c.ranks_per_node = rpn;
    c.threads_per_rank = C / rpn;
    c.ranks = M * rpn;
    c.m = partition(a, c.ranks);
    const auto h = mpi::count_halo(*parts_, c.m.map, a.parts, c.ranks, rpn);
    std::vector<double> node(static_cast<std::size_t>(M), 0.0), inter(static_cast<std::size_t>(M), 0.0);
    for (int r = 0; r < c.ranks; ++r) {
      node[static_cast<std::size_t>(r / rpn)] += h.received[static_cast<std::size_t>(r)];
      inter[static_cast<std::size_t>(r / rpn)] += h.internode[static_cast<std::size_t>(r)];
    }
    const auto spread = [](const std::vector<double>& v) {
      Spread s{*std::min_element(v.begin(), v.end()), 0, *std::max_element(v.begin(), v.end())};
      for (const double x : v) s.mean += x / static_cast<double>(v.size());
      return s;
    };
    c.halo_node = spread(node);
    c.internode_node = spread(inter);
    for (const double x : inter) c.internode_total += x;
    out.push_back(std::move(c));
  }
  return out;
}

template <int Dim>
double Planner<Dim>::cube_bound(double owned) const {
  // A rank owning a cube (2D: a square) of `owned` particles on the case's
  // lattice, side s = owned^(1/D) dx, receives the particles within the
  // range r outside it: (s + 2r)^D - s^D of them.
  const double s = std::pow(owned, 1.0 / Dim) * cfg_.dx;
  return std::pow(1 + 2 * range_ / s, Dim) - 1;
}

template <int Dim>
PlanReport Planner<Dim>::run() {
  Load<Dim> a = opt_.from.empty() ? scene_load() : snapshot_load(opt_.from);
  if (!(a.total > 0)) throw ConfigError(cfg_.file + ": the scene has no particles");
  PlanReport r;
  r.source = a.source;
  r.tiles.assign(tiles_.begin(), tiles_.end());
  r.copies = offsets_.size();
  r.ranks = opt_.ranks;
  r.block_cells = geo_.block_cells;
  r.range = range_;
  r.grid = layout_->grid;
  for (int d = 0; d < Dim; ++d) r.block_size.push_back(layout_->block_size[d]);
  r.particles = a.total;
  r.nonempty_blocks = static_cast<double>(
      std::count_if(a.particles.begin(), a.particles.end(), [](double x) { return x > 0; }));
  r.load_seconds = a.seconds;
  const double rss0 = max_rss_bytes();
  r.first = partition(a, opt_.ranks);
  r.metis_peak_bytes = std::max(0.0, max_rss_bytes() - rss0);
  // Rank 0's peak: what every rank holds, and the partition's own (METIS's
  // work space included, as measured here, when that is more than its graph
  // by the containers' sizes).
  r.cube_bound = cube_bound(a.total / opt_.ranks);
  const double box =
      r.first.box_cells.empty()
          ? 0.0
          : static_cast<double>(*std::max_element(r.first.box_cells.begin(), r.first.box_cells.end()));
  r.memory = mpi::memory_account<Dim>(layout_->grid, opt_.ranks, r.first.fig.particles.max, r.first.halo_max,
                                      geo_.partitioner, r.nonempty_blocks, box);
  r.memory.root = std::max(r.memory.root, r.memory.every_rank + r.metis_peak_bytes);
  r.cores_per_node = opt_.cores_per_node;
  r.nodes = opt_.nodes > 0 ? opt_.nodes : std::max(1, opt_.ranks / std::max(1, opt_.cores_per_node));
  r.hybrid = hybrid(a, r.nodes);
  r.second = second_state(std::move(a), r.first);
  return r;
}

/// "1.23 MB" and the like.
std::string bytes_text(double b) {
  char buf[64];
  if (b >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
  else if (b >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3g MB", b / 1e6);
  else
    std::snprintf(buf, sizeof buf, "%.3g kB", b / 1e3);
  return buf;
}

/// One JSON object, keys in the order added.
class Json {
 public:
  Json& num(std::string_view k, double v) {
    char buf[64];
    if (std::isfinite(v))
      std::snprintf(buf, sizeof buf, "%.10g", v);
    else
      std::snprintf(buf, sizeof buf, "null");
    return raw(k, buf);
  }
  Json& str(std::string_view k, std::string_view v) {
    std::string q = "\"";
    for (const char c : v) {
      if (c == '"' || c == '\\') q += '\\';
      if (static_cast<unsigned char>(c) < 0x20) continue;
      q += c;
    }
    return raw(k, q + "\"");
  }
  Json& boolean(std::string_view k, bool v) { return raw(k, v ? "true" : "false"); }
  Json& spread(std::string_view k, const Spread& s) {
    return raw(k, Json().num("min", s.min).num("mean", s.mean).num("max", s.max).text());
  }
  template <class T>
  Json& list(std::string_view k, const std::vector<T>& v) {
    std::string t = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%s%.10g", i ? ", " : "", static_cast<double>(v[i]));
      t += buf;
    }
    return raw(k, t + "]");
  }
  Json& raw(std::string_view k, const std::string& json) {
    s_ += (s_.empty() ? "\"" : ", \"") + std::string(k) + "\": " + json;
    return *this;
  }
  std::string text() const { return "{" + s_ + "}"; }

 private:
  std::string s_;
};

double per(double a, double b) { return b > 0 ? a / b : 0; }

void print_json(const CaseConfig& cfg, const PlanReport& r) {
  const PlanMap& m = r.first;
  const PlanSecond& s = r.second;
  Json j;
  j.str("case", cfg.name).str("case_file", cfg.file).num("dimension", cfg.dimension).str("source", r.source);
  j.list("replicate", r.tiles).num("copies", static_cast<double>(r.copies));
  j.num("particles", r.particles).num("ranks", r.ranks).num("blocks", static_cast<double>(r.grid.count()));
  j.list("block_grid", r.grid.dims).list("block_size", r.block_size).num("block_cells", r.block_cells);
  j.num("interaction_range", r.range)
      .num("nonempty_blocks", r.nonempty_blocks)
      .num("load_seconds", r.load_seconds);
  j.str("partitioner", m.partitioner).str("metis_not_used", m.why).num("partition_seconds", m.seconds);
  j.num("imbalance", m.fig.imbalance).num("empty_ranks", m.fig.empty_ranks);
  j.spread("blocks_per_rank", m.fig.blocks).spread("particles_per_rank", m.fig.particles);
  j.num("halo_per_owned", per(m.halo_total, r.particles)).num("halo_max_per_rank", m.halo_max);
  j.num("halo_cube_bound", r.cube_bound).str("halo_method", "counted per block part");
  j.num("decomposition_bytes_per_rank", r.memory.every_rank).num("decomposition_bytes_rank0", r.memory.root);
  j.num("block_bytes_per_rank", r.memory.block_bytes);
  if (m.partitioner == "hilbert") j.num("owner_box_blocks_max", r.memory.box_blocks);
  j.num("metis_graph_bytes", r.memory.metis_graph).num("overlap_matrix_bytes", r.memory.overlap_matrix);
  j.num("curve_sort_bytes", r.memory.curve_sort);
  j.num("metis_peak_bytes_measured", r.metis_peak_bytes);
  Json b;
  b.str("source", s.source).num("particles", s.particles).num("imbalance_before", s.imbalance_before);
  b.num("rebalance_trigger", cfg.decomposition.rebalance_trigger).boolean("rebalanced", s.triggered);
  b.boolean("adopted", s.adopted).str("metis_not_used", s.why).num("partition_seconds", s.seconds);
  b.num("imbalance_after", s.imbalance_after).num("moved_particles", s.moved);
  b.num("moved_fraction", per(s.moved, s.particles)).num("halo_per_owned", per(s.halo_total, s.particles));
  j.raw("second_state", b.text()).num("moved_fraction", per(s.moved, s.particles));
  j.num("imbalance_after_rebalance", s.imbalance_after);
  if (!r.hybrid.empty()) {
    std::string list = "[";
    for (const PlanHybrid& c : r.hybrid) {
      Json h;
      h.num("ranks_per_node", c.ranks_per_node)
          .num("threads_per_rank", c.threads_per_rank)
          .num("ranks", c.ranks);
      h.str("partitioner", c.m.partitioner).num("partition_seconds", c.m.seconds);
      h.num("imbalance", c.m.fig.imbalance).spread("halo_per_node", c.halo_node);
      h.num("halo_per_owned", per(c.m.halo_total, r.particles))
          .spread("internode_halo_per_node", c.internode_node);
      h.num("internode_halo_per_owned", per(c.internode_total, r.particles));
      list += (list.size() > 1 ? ", " : "") + h.text();
    }
    j.raw("hybrid", Json()
                        .num("cores_per_node", r.cores_per_node)
                        .num("nodes", r.nodes)
                        .raw("choices", list + "]")
                        .text());
  }
  std::printf("%s\n", j.text().c_str());
}

void print_second(const CaseConfig& cfg, const PlanSecond& s, const std::string& partitioner) {
  std::printf("second state: %s, %.0f particles\n", s.source.c_str(), s.particles);
  if (!s.triggered)
    std::printf("  imbalance on the first map %.3f: no rebalance (trigger %.3g)\n", s.imbalance_before,
                cfg.decomposition.rebalance_trigger);
  else if (!s.adopted)
    std::printf("  imbalance on the first map %.3f: the rebalance keeps the old map (%s), %.3f s\n",
                s.imbalance_before,
                s.why.empty()
                    ? (partitioner == "hilbert" ? "new cuts do not improve it" : "METIS does not improve it")
                    : s.why.c_str(),
                s.seconds);
  else
    std::printf(
        "  imbalance on the first map %.3f -> rebalance -> %.3f, %.1f%% of the particles move, %.3f s\n",
        s.imbalance_before, s.imbalance_after, 100 * per(s.moved, s.particles), s.seconds);
}

void print_hybrid(const PlanReport& r) {
  std::printf("\n%d node(s) of %d cores: halo copies per node for each ranks-per-node x threads-per-rank\n",
              r.nodes, r.cores_per_node);
  std::printf(
      "| ranks/node x threads | ranks | imbalance | halo per node (mean, max) | halo per owned | from other "
      "nodes per node | from other nodes per owned |\n|---|---|---|---|---|---|---|\n");
  for (const PlanHybrid& c : r.hybrid)
    std::printf("| %d x %d | %d | %.3f%s | %.0f, %.0f | %.3f | %.0f | %.3f |\n", c.ranks_per_node,
                c.threads_per_rank, c.ranks, c.m.fig.imbalance, c.m.partitioner == "slab" ? " (slab)" : "",
                c.halo_node.mean, c.halo_node.max, per(c.m.halo_total, r.particles), c.internode_node.mean,
                per(c.internode_total, r.particles));
}

void print_text(const CaseConfig& cfg, const PlanReport& r) {
  const PlanMap& m = r.first;
  std::printf("splitsph plan: case %s (%dD) on %d rank(s): %.0f particles from %s", cfg.name.c_str(),
              cfg.dimension, r.ranks, r.particles, r.source.c_str());
  if (r.copies > 1) {
    std::printf(", %zu copies tiled", r.copies);
    for (std::size_t d = 0; d < r.tiles.size(); ++d) std::printf("%s%d", d ? " x " : " ", r.tiles[d]);
  }
  std::printf(" (%.2f s)\nblock grid", r.load_seconds);
  for (std::size_t d = 0; d < r.grid.dims.size(); ++d)
    std::printf("%s%lld", d ? " x " : " ", static_cast<long long>(r.grid.dims[d]));
  std::printf(" = %lld blocks of side %.4g m (%d cells of the range %.4g m), %.0f with particles\n",
              static_cast<long long>(r.grid.count()), r.block_size[0], r.block_cells, r.range,
              r.nonempty_blocks);
  if (m.partitioner == "hilbert")
    std::printf("partition: Hilbert curve, %.3f s\n", m.seconds);
  else if (m.partitioner == "slab")
    std::printf("partition: slabs along x (METIS not used: %s), %.3f s\n", m.why.c_str(), m.seconds);
  else
    std::printf("partition: METIS, %.3f s\n", m.seconds);
  std::printf("                       min         mean          max\n");
  std::printf("blocks per rank    %10.0f   %10.1f   %10.0f\n", m.fig.blocks.min, m.fig.blocks.mean,
              m.fig.blocks.max);
  std::printf("particles per rank %10.0f   %10.1f   %10.0f\n", m.fig.particles.min, m.fig.particles.mean,
              m.fig.particles.max);
  std::printf("imbalance (max/mean particles) %.3f, %d rank(s) without particles\n", m.fig.imbalance,
              m.fig.empty_ranks);
  std::printf(
      "halo: %.3f copies per owned particle (a cube of %.0f particles: %.3f), the "
      "largest "
      "rank's %.0f\n",
      per(m.halo_total, r.particles), r.particles / r.ranks, r.cube_bound, m.halo_max);
  if (m.partitioner == "hilbert")
    std::printf(
        "decomposition memory: every rank %s (the owner box, at most %.0f blocks of %.0f: %s), rank 0 %s "
        "(the "
        "curve's sort %s)\n",
        bytes_text(r.memory.every_rank).c_str(), r.memory.box_blocks, static_cast<double>(r.grid.count()),
        bytes_text(r.memory.block_bytes).c_str(), bytes_text(r.memory.root).c_str(),
        bytes_text(r.memory.curve_sort).c_str());
  else
    std::printf(
        "decomposition memory: every rank %s (%.0f B per block: %s), rank 0 %s (METIS graph %s, overlap "
        "matrix "
        "%s; "
        "METIS measured: %s)\n",
        bytes_text(r.memory.every_rank).c_str(), r.memory.per_block_every_rank,
        bytes_text(r.memory.block_bytes).c_str(), bytes_text(r.memory.root).c_str(),
        bytes_text(r.memory.metis_graph).c_str(), bytes_text(r.memory.overlap_matrix).c_str(),
        bytes_text(r.metis_peak_bytes).c_str());
  print_second(cfg, r.second, m.partitioner);
  if (!r.hybrid.empty()) print_hybrid(r);
}

/// The checks of the options that need no case.
void check_options(const PlanOptions& o, int dim) {
  if (!o.then.empty() && o.from.empty())
    throw ConfigError("--then " + o.then + ": needs --from (the first state)");
  if (!o.wave_box.empty() && !o.then.empty())
    throw ConfigError("--wave-box: the second state is --then " + o.then + "; give one of them");
  if (!o.wave_box.empty()) {
    if (o.wave_box.size() != static_cast<std::size_t>(2 * dim))
      throw ConfigError("--wave-box: " + std::to_string(2 * dim) +
                        " values (the lower corner, then the upper) for a " + std::to_string(dim) +
                        "D case, " + std::to_string(o.wave_box.size()) + " given");
    for (int d = 0; d < dim; ++d)
      if (!(o.wave_box[static_cast<std::size_t>(d)] < o.wave_box[static_cast<std::size_t>(dim + d)]))
        throw ConfigError("--wave-box: the upper corner must be above the lower one on every axis");
  }
  if (o.nodes > 0 && o.cores_per_node <= 0) throw ConfigError("--nodes: needs --cores-per-node");
}

}  // namespace

PlanReport make_plan(const CaseConfig& cfg, const PlanOptions& opt) {
  check_options(opt, cfg.dimension);
  if (opt.ranks < 1) throw ConfigError("--ranks: at least 1");
  if (cfg.dimension == 3) return Planner<3>(cfg, opt).run();
  return Planner<2>(cfg, opt).run();
}

int plan_main(const mpi::Comm& comm, const PlanOptions& opt) {
  if (!comm.root()) return kExitOk;
  try {
    const CaseConfig cfg = load_case(opt.case_file, opt.overrides);
    const PlanReport r = make_plan(cfg, opt);
    if (opt.json)
      print_json(cfg, r);
    else
      print_text(cfg, r);
    return kExitOk;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "splitsph: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const io::Error& e) {
    // A snapshot that cannot be read is bad input; the message names the file.
    std::fprintf(stderr, "splitsph: error: %s\n", e.what());
    return kExitBadInput;
  } catch (const std::bad_alloc&) {
    std::fprintf(
        stderr,
        "splitsph: error: %s: the plan does not fit in this machine's memory (it holds 8 B per block "
        "and 4 B per part of a block, and METIS's graph)\n",
        opt.case_file.c_str());
    return kExitInternal;
  }
}

}  // namespace sph::app
