#include "app/runner.hpp"

#include <omp.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "io/checkpoint.hpp"
#include "io/csv.hpp"
#include "io/snapshot.hpp"
#include "src/case_params.hpp"
#include "src/fault.hpp"
#include "src/refine/merge.hpp"
#include "src/scene.hpp"
#include "src/version.hpp"

namespace sph::app {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Set by SIGTERM / SIGUSR1 (what schedulers send before the wall-time
/// limit): the run checkpoints at the end of the current step and stops.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

/// Keeps the rows of a CSV whose first column is <= last (a restart drops
/// what the interrupted run wrote after its checkpoint). Rank 0 only.
void truncate_csv_after(const std::string& path, double last) {
  std::ifstream in(path);
  if (!in) return;
  std::string header, line, kept;
  std::getline(in, header);
  kept = header + "\n";
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (std::strtod(line.c_str(), nullptr) <= last) kept += line + "\n";
  }
  in.close();
  std::ofstream(path, std::ios::trunc) << kept;
}

/// io::LocalFailureHandler: this rank's write failed while the others wait
/// in the collective call; end the job from here with the I/O exit code.
[[noreturn]] void abort_on_local_io_failure(const io::Error& e) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::fprintf(stderr, "splitsph: rank %d: I/O error: %s\n", rank, e.what());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, kExitIo);
  std::abort();
}

/// MemAvailable of /proc/meminfo [bytes]; 0 when it cannot be read.
double mem_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024.0;
  return 0;
}

/// Memory a run needs per rank, estimated before anything is allocated:
/// kBytesPerParticle per particle (the owned particle's fields, its share of
/// halo and wall-ghost copies, cell list, message and output buffers; 170 B
/// measured as the slope of max_rss_bytes_per_rank between the dam break at
/// 57,600 and 230,400 particles on one rank, rounded up by ~45% for the
/// copies and buffers of a multi-rank run), the block map and block costs
/// (every rank holds all of them), and a fixed base (libraries: 29 MB RSS
/// measured for 2500 particles).
/// In 3D 410: 279 B measured as the slope between the 3D dam break at 50,000
/// and 204,800 particles on one rank, rounded up by the same ~45%.
constexpr double kBytesPerParticle2D = 250, kBytesPerParticle3D = 410;
constexpr double kBytesPerBlock = 24;
constexpr double kBaseBytes = 64.0 * 1024 * 1024;

/// Refuses (ConfigError, exit 2) a case whose estimated memory per rank
/// exceeds run.max_memory_per_rank or the node's MemAvailable divided among
/// its ranks. The estimate reads the parsed case alone. Collective: the
/// ranks agree on the smallest memory available.
void check_memory(const mpi::Comm& comm, const CaseConfig& cfg) {
  const double particles = estimate_particle_count(cfg);
  const double blocks = estimate_block_count(cfg);
  const double kBytesPerParticle = cfg.dimension == 3 ? kBytesPerParticle3D : kBytesPerParticle2D;
  const double need = kBaseBytes + particles / comm.size() * kBytesPerParticle + blocks * kBytesPerBlock;
  double have = cfg.max_memory_per_rank;
  const char* source = "run.max_memory_per_rank";
  if (!(have > 0)) {
    const double avail = mem_available();
    have = avail > 0 ? avail / comm.ranks_on_node() : 0;
    source = "MemAvailable / ranks on the node";
  }
  have = comm.min(have > 0 ? have : std::numeric_limits<double>::max());
  if (need <= have) return;
  char msg[512];
  std::snprintf(
      msg, sizeof msg,
      "%s: the case is too big for this machine: about %.4g particles (%.4g per rank) and %.4g blocks "
      "need an estimated %.3g GB per rank (%.0f B per particle), %.3g GB available (%s); use a coarser "
      "resolution.dx, more ranks, or set run.max_memory_per_rank",
      cfg.file.c_str(), particles, particles / comm.size(), blocks, need / 1e9, kBytesPerParticle, have / 1e9,
      source);
  throw ConfigError(msg);
}

/// Cores this process may run on (its affinity mask); 0 if unknown.
int cores_of_this_rank() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 0;
  return CPU_COUNT(&set);
}

/// More threads than cores in a rank's affinity mask: the threads share
/// cores and run slower than one (Open MPI binds a rank to one core by
/// default: 2 threads under a plain `mpirun -np 1` ran at 0.89x one thread).
/// Collective; rank 0 warns once with the number of ranks affected.
void warn_if_threads_share_cores(const mpi::Comm& comm, int threads) {
  const int cores = cores_of_this_rank();
  const bool short_of_cores = cores > 0 && threads > cores;
  const std::uint64_t affected = comm.sum(static_cast<std::uint64_t>(short_of_cores ? 1 : 0));
  const double fewest = comm.min(cores > 0 ? cores : 1e9);
  if (affected == 0 || !comm.root()) return;
  std::fprintf(stderr,
               "splitsph: warning: %llu of %d rank(s) run %d threads on fewer cores (as few as %.0f in the "
               "affinity mask): the threads share cores. Bind each rank to %d cores: mpirun --map-by "
               "slot:PE=%d --bind-to core (or --bind-to none); Slurm: srun --cpus-per-task=%d "
               "--cpu-bind=cores (README, \"Threads and binding\")\n",
               static_cast<unsigned long long>(affected), comm.size(), threads, fewest, threads, threads,
               threads);
}

/// Adds the wall time of a scope to a phase counter.
class ScopedTimer {
 public:
  explicit ScopedTimer(double& acc) : acc_(acc), t0_(Clock::now()) {}
  ~ScopedTimer() { acc_ += seconds_since(t0_); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double& acc_;
  Clock::time_point t0_;
};
}  // namespace

template <int D>
struct Runner<D>::Outputs {
  std::unique_ptr<io::CsvWriter> diagnostics, surge, height, points;
  std::unique_ptr<io::XdmfWriter> xdmf;
};

template <int D>
Runner<D>::Runner(const mpi::Comm& comm, const CaseConfig& cfg, const RunOptions& opt)
    : comm_(comm), cfg_(cfg), opt_(opt), io_(std::make_unique<Outputs>()) {
  out_ = opt.out_dir.empty() ? "out/" + cfg.name : opt.out_dir;
  eos_ = make_eos(cfg);
  walls_ = make_walls<Dim>(cfg);
  phys_ = make_physics_params<Dim>(cfg, walls_);
  for (int d = 0; d < Dim; ++d) g_[d] = cfg.gravity[static_cast<std::size_t>(d)];
  h_max_ = max_smoothing_length(cfg);
  range_ = CubicSpline<Dim>::support * h_max_;
  typename mpi::BlockDecomposition<Dim>::Geometry geo;
  geo.lower = walls_.lower;
  geo.upper = walls_.upper;
  // The case's schema has checked the tank against the kernel support
  // (src/config/case_schema.cpp).
  for (int d = 0; d < Dim; ++d) geo.periodic[static_cast<std::size_t>(d)] = walls_.periodic(d);
  refining_ = cfg.refinement.mode == RefinementMode::Dynamic;
  refine_ = refine::make_params(cfg);
  {
    int top = 0;  // the deepest level a particle can reach
    for (const BlockSpec& b : cfg.blocks) top = std::max(top, b.level);
    level_columns_ = top + (refining_ ? refine_.max_level : 0) + 1;
  }
  geo.min_cell = range_;
  geo.block_cells = cfg.decomposition.block_cells;
  // Refuse a case too big for the memory before the block map or a particle
  // is allocated.
  check_memory(comm, cfg);
  decomp_ = std::make_unique<mpi::BlockDecomposition<Dim>>(comm, geo);
  ps_.set_optional(phys_.diffusion == Diffusion::Antuono, phys_.shift_A > 0, refine_.merge);
  omp_set_num_threads(std::max(1, opt.threads));
  warn_if_threads_share_cores(comm, std::max(1, opt.threads));
}

template <int D>
Runner<D>::~Runner() = default;

template <int D>
bool Runner<D>::finished() const {
  const bool by_time = time_ >= cfg_.t_end * (1.0 - 1e-12);
  const bool by_steps = cfg_.max_steps > 0 && step_ >= cfg_.max_steps;
  return by_time || by_steps;
}

template <int D>
void Runner<D>::initialise() {
  // Decomposition first: the block map from the scene's positions, then
  // every rank builds only the particles it owns.
  decomp_->initial_partition([&](const std::function<void(const V&, double)>& visit) {
    enumerate_scene<Dim>(cfg_, eos_, [&](const SceneParticle<Dim>& p) { visit(p.x, 1.0); });
  });
  build_scene<Dim>(cfg_, eos_, ps_, [&](const V& x) { return decomp_->owns(x); });
  global_particles_ = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));  // > 0: the schema checks it
  {
    // Fresh ids of adopted groups (refine::adopt) start above every original one.
    double top = 0;
    for (std::size_t i = 0; i < ps_.n_owned; ++i)
      top = std::max(top, static_cast<double>(ps_.id[i] & ids::kOriginMask<Dim>));  // < 2^40: exact
    next_origin_ = static_cast<std::uint64_t>(decomp_->max(top)) + 1;
  }
  for (std::size_t i = 0; i < ps_.n_owned; ++i) ps_.p[i] = eos_.pressure(ps_.rho[i]);
  update_cell_size();
  evaluate();  // a^0, drho^0 and the first dt
  ps_.drop_copies();
  sort_owned();  // from the scene's order (a restart keeps the checkpoint's)
  dt_ = dt_next_;
  next_snapshot_ = 0;
  imbalance_ = decomp_->imbalance(ps_);
  open_outputs(false);
  write_diagnostics();
  write_probes();
  if (cfg_.output.snapshot_every > 0) write_snapshot();
}

template <int D>
void Runner<D>::open_outputs(bool append) {
  const auto mode = append ? io::CsvWriter::Mode::kAppend : io::CsvWriter::Mode::kTruncate;
  if (!opt_.write_outputs) return;
  {
    if (comm_.root()) {
      fs::create_directories(out_);
      fs::create_directories(out_ + "/probes");
      std::ofstream(out_ + "/parameters.yaml")
          << "# splitsph " << version() << ": resolved parameters of " << cfg_.file << "\n"
          << YAML::Dump(cfg_.resolved) << "\n";
    }
    const bool root = comm_.root();
    std::vector<std::string> diag_cols{"step",
                                       "time",
                                       "dt",
                                       "particles",
                                       "mass",
                                       "kinetic_energy",
                                       "potential_energy",
                                       "max_speed",
                                       "imbalance",
                                       "wall_crossings",
                                       "particles_split",
                                       "rebalances",
                                       "particles_moved",
                                       "particles_left",
                                       "mass_left",
                                       "particles_merged",
                                       "merge_energy_change"};
    // Momentum and angular momentum after the potential energy: 2D px, py, L
    // (its z component); 3D px, py, pz, Lx, Ly, Lz.
    {
      std::vector<std::string> mom{"momentum_x", "momentum_y"};
      if constexpr (Dim == 3)
        mom.insert(mom.end(),
                   {"momentum_z", "angular_momentum_x", "angular_momentum_y", "angular_momentum_z"});
      else
        mom.push_back("angular_momentum");
      diag_cols.insert(diag_cols.begin() + 7, mom.begin(), mom.end());
    }
    for (int k = 0; k < level_columns_; ++k) diag_cols.push_back("particles_level_" + std::to_string(k));
    io_->diagnostics = std::make_unique<io::CsvWriter>(comm_, out_ + "/diagnostics.csv", diag_cols, mode);
    if (cfg_.output.surge_front)
      io_->surge = std::make_unique<io::CsvWriter>(
          comm_, out_ + "/probes/surge_front.csv",
          std::vector<std::string>{"time", "t_sqrt_g_over_H0", "Z", "Z_over_Z0"}, mode, 100);
    if (!cfg_.output.water_height.empty()) {
      std::vector<std::string> cols{"time"};
      for (const auto& at : cfg_.output.water_height) {
        std::ostringstream s;
        s << "H_at_x=" << at[0];
        if constexpr (Dim == 3) s << "_y=" << at[1];
        cols.push_back(s.str());
      }
      io_->height =
          std::make_unique<io::CsvWriter>(comm_, out_ + "/probes/water_height.csv", cols, mode, 100);
    }
    if (!cfg_.output.points.empty()) {
      std::vector<std::string> cols{"time"};
      const char* axes[] = {"vx", "vy", "vz"};
      for (const auto& pr : cfg_.output.points) {
        cols.push_back(pr.name + "_p");
        for (int d = 0; d < Dim; ++d) cols.push_back(pr.name + "_" + axes[d]);
        cols.push_back(pr.name + "_n");
      }
      io_->points = std::make_unique<io::CsvWriter>(comm_, out_ + "/probes/points.csv", cols, mode, 100);
    }
    if (cfg_.output.snapshot_every > 0 && root)
      io_->xdmf = std::make_unique<io::XdmfWriter>(out_ + "/snapshots.xdmf");
  }
}

template <int D>
double Runner<D>::next_stop() const {
  double t = cfg_.t_end;
  if (cfg_.output.snapshot_every > 0) t = std::min(t, next_snapshot_);
  return t;
}

template <int D>
void Runner<D>::gather_neighbours(double halo_range, unsigned uses, double* halo_seconds,
                                  double* cell_seconds) {
  {
    double unused = 0;
    ScopedTimer t(halo_seconds ? *halo_seconds : unused);
    decomp_->exchange_halo(ps_, halo_range, uses);
    const auto n0 = static_cast<std::int64_t>(ps_.n_owned), n1 = static_cast<std::int64_t>(ps_.n_local());
#pragma omp parallel for schedule(static)
    for (std::int64_t k = n0; k < n1; ++k) ps_.p[k] = eos_.pressure(ps_.rho[k]);
    add_wall_ghosts(ps_, walls_, range_, eos_, g_);
  }
  {
    double unused = 0;
    ScopedTimer t(cell_seconds ? *cell_seconds : unused);
    cells_.build(ps_.x, ps_.id, ps_.h, ps_.size(), decomp_->origin(), cell_size_);
  }
  // The halo and the ghosts reach 2 h_max of the case (range_): a larger h
  // would miss neighbours on other ranks. The cell list itself is exact for
  // any h (its queries use the h it holds).
  if (cells_.h_max() > h_max_ * (1 + 1e-12))
    throw std::logic_error("a smoothing length of " + std::to_string(cells_.h_max()) +
                           " m exceeds the case's h_max = " + std::to_string(h_max_) +
                           " m, on which the halo width is based");
}

template <int D>
void Runner<D>::update_cell_size() {
  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (std::size_t i = 0; i < ps_.n_owned; ++i) {
    lo = std::min(lo, ps_.h[i]);
    hi = std::max(hi, ps_.h[i]);
  }
  lo = decomp_->min(lo);
  hi = decomp_->max(hi);
  if (hi > 0) cell_size_ = CellList<Dim>::default_cell_size(lo, hi);
}

template <int D>
void Runner<D>::evaluate() {
  gather_neighbours(range_, kEval, &times_.halo, &times_.neighbour);
  StepLimits lim;
  {
    ScopedTimer t(times_.pairs);
    lim = loop_.evaluate(ps_, cells_, eos_, phys_, g_, [&] {
      // Antuono's gradient: owned -> halo copies, then the ghosts again
      // (the same entries in the same order, now with mirrored gradients).
      decomp_->refresh_halo(ps_, kGradient);
      add_wall_ghosts(ps_, walls_, range_, eos_, g_, true);
    });
  }
  dt_next_ = decomp_->min(Integrator<Dim>::time_step(lim, cfg_.cfl));
}

template <int D>
void Runner<D>::sort_owned() {
  ScopedTimer t(times_.neighbour);
  cells_.consume_order(ps_.n_owned, [&](std::vector<std::uint32_t>& perm) {
    if (perm.size() != ps_.n_owned)
      throw std::logic_error("sort_owned: the cell list does not hold every owned particle");
    ps_.permute_owned(perm);
  });
}

template <int D>
void Runner<D>::step() {
  // Land exactly on output times and on the end time.
  const double dt = std::min(dt_, next_stop() - time_);
  const FaultSpec& fault = fault_spec();
  if (fault.nan && step_ + 1 == fault.nan_step && comm_.rank() == fault.nan_rank && ps_.n_owned > 0)
    ps_.v[0][0] = std::numeric_limits<double>::quiet_NaN();  // SPLITSPH_FAULT=nan:STEP:RANK
  {
    ScopedTimer t(times_.integration);
    Integrator<Dim>::kick_drift(ps_, dt);  // v^{n+1/2}, rho^{n+1/2}, x^{n+1}
  }
  check_blowup(dt);  // before the block map and the cell list cast positions to integers
  {
    ScopedTimer t(times_.integration);
    const auto out = Integrator<Dim>::remove_outflow(ps_, walls_);  // left through an open side
    particles_left_ += out.count;
    mass_left_ += out.mass;
    Integrator<Dim>::wrap_periodic(ps_, walls_);
    wall_crossings_ += Integrator<Dim>::enforce_walls(ps_, walls_);
  }
  {
    ScopedTimer t(times_.migration);
    decomp_->migrate(ps_);  // owned particles that left this rank's blocks
  }
  if (cfg_.decomposition.rebalance_every > 0 && (step_ + 1) % cfg_.decomposition.rebalance_every == 0)
    rebalance(false);
  {
    ScopedTimer t(times_.integration);
    Integrator<Dim>::kick(ps_, dt, eos_);  // evaluation state v*, rho*, p*
  }
  evaluate();  // halo exchange, wall ghosts, cell list, pair loop, global dt
  ps_.drop_copies();
  if ((step_ + 1) % kSortEvery == 0) sort_owned();
  {
    ScopedTimer t(times_.integration);
    Integrator<Dim>::kick(ps_, dt, eos_);  // v^{n+1}, rho^{n+1}
    if (phys_.shift_A > 0) {
      // Particle shifting: the positions move by the evaluation's dr (v, rho
      // unchanged: momentum is untouched); the drift of the next step starts
      // from there.
      const auto n = static_cast<std::int64_t>(ps_.n_owned);
#pragma omp parallel for schedule(static)
      for (std::int64_t i = 0; i < n; ++i) ps_.x[i] += ps_.shift[i];
      Integrator<Dim>::wrap_periodic(ps_, walls_);
    }
  }
  time_ += dt;
  dt_ = dt_next_;
  ++step_;
  particle_steps_ += static_cast<double>(global_particles_);
  // A wave's rebalance waits for this step's evaluation: the daughters'
  // measured cost (their interactions) is known only now.
  if (rebalance_pending_) {
    rebalance_pending_ = false;
    rebalance(false);
  }
  if (refining_ && step_ % static_cast<std::uint64_t>(cfg_.refinement.every) == 0) {
    refine_wave();
    if (refine_.merge) merge_wave();  // calm counters; merges every merge.every steps
  }
  global_particles_ = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));

  if (step_ % static_cast<std::uint64_t>(cfg_.output.diagnostics_every) == 0) write_diagnostics();
  write_probes();
  if (cfg_.output.snapshot_every > 0 && time_ >= next_snapshot_ * (1 - 1e-12)) write_snapshot();
  progress(false);
}

template <int D>
void Runner<D>::check_blowup(double dt) {
  const auto bad = Integrator<Dim>::find_blowup(ps_, cfg_.density_min, cfg_.density_max);
  // The lowest rank that found one reports it (one allreduce per step).
  const int first = static_cast<int>(comm_.min(bad ? comm_.rank() : comm_.size()));
  if (first >= comm_.size()) return;
  const std::uint64_t step = step_ + 1;
  const double t = time_ + dt;
  std::string msg;
  if (bad) {
    const std::size_t i = bad->index;
    std::ostringstream s;
    s.precision(9);
    s << "blow-up at step " << step << ", t = " << t << " s: particle " << ps_.id[i] << " (rank "
      << comm_.rank() << ") has " << bad->field;
    if (bad->component >= 0)
      s << "_"
        << "xyz"[bad->component];
    s << " = " << bad->value;
    if (std::string(bad->field) == "density")
      s << " kg/m^3, outside [fluid.density_min, fluid.density_max] = [" << cfg_.density_min << ", "
        << cfg_.density_max << "]";
    s << ", at position (";
    for (int d = 0; d < Dim; ++d) s << (d ? ", " : "") << ps_.x[i][d];
    s << ")";
    msg = s.str();
  }
  msg = comm_.broadcast(msg, first);
  std::string where;
  if (opt_.write_outputs) {
    char name[64];
    std::snprintf(name, sizeof name, "blowup_%06llu.h5", static_cast<unsigned long long>(step));
    where = out_ + "/snapshots/" + name;
    io::write_snapshot<Dim>(comm_, where, ps_, t, step);
  }
  if (comm_.root()) {
    std::fprintf(stderr, "splitsph: error: %s%s\n", msg.c_str(),
                 where.empty() ? "" : ("; last state in " + where).c_str());
    std::fflush(stderr);
  }
  throw BlowUpError(msg);
}

template <int D>
void Runner<D>::refine_wave() {
  // The state is synchronised here (after the closing kick): the CSPM
  // densities of the daughters are interpolated from the configuration at
  // t^{n+1}, over halo copies refreshed for it and the wall ghosts.
  std::uint64_t counts[2] = {0, 0};
  {
    ScopedTimer t(times_.refine);
    const auto parents = refine::select_candidates<Dim>(ps_, refine_);
    if (decomp_->sum(static_cast<std::uint64_t>(parents.size())) == 0) return;
    ++waves_;
    gather_neighbours(range_ + refine::halo_margin(refine_), kEval | kRefine, nullptr,
                      nullptr);  // in refine time
    // Drops the copies; daughters come back inside the tank (wrapped on periodic axes).
    const auto st = refine::split<Dim>(ps_, cells_, parents, refine_, walls_, eos_);
    counts[0] = st.split;
    counts[1] = st.refused_wall;
    decomp_->sum(std::span<std::uint64_t>(counts, 2));
    particles_split_ += counts[0];
    refused_wall_ += counts[1];
    if (counts[0] > 0) update_cell_size();  // the daughters' h
  }
  if (counts[0] > 0) {
    // dt_ was limited by the parents' h at the last evaluation; the
    // daughters' h is alpha h, and the CFL limit h/(c + mu) scales with it
    // (the force limit sqrt(h/|a|) by sqrt(alpha) only): the next step runs at
    // alpha dt, after which the evaluation with the daughters sets dt again.
    dt_ *= cfg_.refinement.alpha;
    {
      ScopedTimer t(times_.migration);
      decomp_->migrate(ps_);  // daughters placed across a border
    }
    rebalance_pending_ = true;  // the wave changed the load: rebalance after the next evaluation
  }
}

template <int D>
void Runner<D>::merge_wave() {
  // After the split wave, on the same synchronised state. The siblings'
  // fields come from halo copies refreshed now (range 2 h_max: every sibling
  // of an owned particle that can pass the distance test is there).
  std::uint64_t counts[2] = {0, 0};
  double sums[2] = {0, 0};
  {
    ScopedTimer t(times_.merge);
    const std::uint64_t ready = refine::update_calm<Dim>(ps_, refine_, cfg_.refinement.every);
    // A merge wave costs a halo exchange: every merge.every steps only.
    if (step_ % refine_.merge_every != 0) return;
    if (decomp_->sum(ready) == 0) return;
    decomp_->exchange_halo(ps_, range_, kMerge);  // the siblings beside this rank: no ghosts, no cell list
    auto st = refine::merge<Dim>(ps_, refine_, walls_, eos_);
    const std::uint64_t waves_per_adoption =
        std::max<std::uint64_t>(1, refine_.merge_min_steps / refine_.merge_every);
    if ((step_ / refine_.merge_every) % waves_per_adoption == 0) {
      // Adoption of the orphans (src/refine/merge.hpp), every min_steps
      // steps: their records gathered on every rank, grouped alike.
      const auto orphans = decomp_->allgatherv(refine::pack_orphans<Dim>(ps_, st.orphans));
      const auto ad = refine::adopt<Dim>(ps_, refine_, walls_, eos_, orphans, next_origin_);
      st.merged += ad.merged;
      st.changes.insert(st.changes.end(), ad.changes.begin(), ad.changes.end());
      adopted_ += decomp_->sum(ad.merged);
    }
    counts[0] = st.merged;
    counts[1] = st.across;
    decomp_->sum(std::span<std::uint64_t>(counts, 2));
    if (counts[0] == 0) return;
    // The energy and angular-momentum changes summed in parent-id order over
    // all ranks: the same figures on any number of ranks (and after a restart).
    std::vector<double> mine;
    mine.reserve(3 * st.changes.size());
    for (const auto& c : st.changes) {
      double id;
      std::memcpy(&id, &c.id, sizeof id);  // the id's bits ride in a double
      mine.insert(mine.end(), {id, c.kinetic, c.angular[2]});
    }
    const std::vector<double> all = decomp_->allgatherv(mine);
    std::vector<refine::MergeStats::Change> ch(all.size() / 3);
    for (std::size_t k = 0; k < ch.size(); ++k) {
      std::memcpy(&ch[k].id, &all[3 * k], sizeof ch[k].id);
      ch[k].kinetic = all[3 * k + 1];
      ch[k].angular = {0, 0, all[3 * k + 2]};  // 2D: z
    }
    std::sort(ch.begin(), ch.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
    for (const auto& c : ch) {
      sums[0] += c.kinetic;
      sums[1] += c.angular[2];
    }
    ++merge_waves_;
    particles_merged_ += counts[0];
    merges_across_ranks_ += counts[1];
    merge_energy_change_ += sums[0];
    merge_angular_change_ += sums[1];
    merge_energy_wave_max_ = std::max(merge_energy_wave_max_, std::abs(sums[0]));
    merge_angular_wave_max_ = std::max(merge_angular_wave_max_, std::abs(sums[1]));
    update_cell_size();  // the parents' h
  }
  {
    ScopedTimer t(times_.migration);
    decomp_->migrate(ps_);  // a parent whose centre of mass is in another rank's block
  }
  rebalance_pending_ = true;  // as after a split wave
}

template <int D>
void Runner<D>::rebalance(bool force) {
  ScopedTimer t(times_.rebalance);
  const auto st = decomp_->rebalance(ps_, cfg_.decomposition.rebalance_trigger, force);
  if (!st.attempted) return;
  last_rebalance_ = st;
  if (st.changed) {
    ++rebalances_;
    particles_moved_ += st.moved;
  }
  if (comm_.root() && !opt_.quiet)
    std::printf("rebalance at step %llu: imbalance %.3f -> %.3f, %llu particles moved, %.3f s%s\n",
                static_cast<unsigned long long>(step_), st.imbalance_before, st.imbalance_after,
                static_cast<unsigned long long>(st.moved), st.seconds, st.changed ? "" : " (old map kept)");
}

template <int D>
void Runner<D>::write_diagnostics() {
  ScopedTimer t(times_.output);
  imbalance_ = decomp_->imbalance(ps_);
  // mass, ke, pe, wall crossings, particles left, mass left, momentum (Dim),
  // angular momentum (1 in 2D, 3 in 3D), then the particle count of each
  // level (the `level` field: static and dynamic).
  constexpr int kL = Dim == 3 ? 3 : 1;
  constexpr int kSums = 6 + Dim + kL;
  diag_sums_.assign(static_cast<std::size_t>(kSums + level_columns_), 0.0);
  double* s = diag_sums_.data();
  double vmax = 0;
  for (std::size_t i = 0; i < ps_.n_owned; ++i) {
    s[kSums + std::min<int>(ps_.level[i], level_columns_ - 1)] += 1;
    const double m = ps_.m[i];
    const V& x = ps_.x[i];
    const V& v = ps_.v[i];
    s[0] += m;
    s[1] += 0.5 * m * v.squaredNorm();
    s[2] -= m * g_.dot(x - walls_.lower);
    for (int d = 0; d < Dim; ++d) s[6 + d] += m * v[d];
    if constexpr (Dim == 3) {
      const V L = m * x.cross(v);
      for (int d = 0; d < 3; ++d) s[6 + Dim + d] += L[d];
    } else {
      s[6 + Dim] += m * (x[0] * v[1] - x[1] * v[0]);
    }
    vmax = std::max(vmax, v.norm());
  }
  s[3] = static_cast<double>(wall_crossings_);
  s[4] = static_cast<double>(particles_left_);
  s[5] = mass_left_;
  decomp_->sum(std::span<double>(diag_sums_));
  vmax = decomp_->max(vmax);
  if (!io_->diagnostics) return;
  diag_row_.assign(
      {static_cast<double>(step_), time_, dt_, static_cast<double>(global_particles_), s[0], s[1], s[2]});
  for (int k = 0; k < Dim + kL; ++k) diag_row_.push_back(s[6 + k]);
  diag_row_.insert(diag_row_.end(),
                   {vmax, imbalance_, s[3], static_cast<double>(particles_split_),
                    static_cast<double>(rebalances_), static_cast<double>(particles_moved_), s[4], s[5],
                    static_cast<double>(particles_merged_), merge_energy_change_});
  for (int k = 0; k < level_columns_; ++k) diag_row_.push_back(s[kSums + k]);
  io_->diagnostics->row(diag_row_);
}

template <int D>
double Runner<D>::surge_front() const {
  // Z = max_i (x_i + d_i/2) - origin over fluid particles, d_i = h_i/(h/dx):
  // the leading edge of the front particle's volume, so that Z = Z0 at t = 0.
  double z = -1e300;
  for (std::size_t i = 0; i < ps_.n_owned; ++i)
    z = std::max(z, ps_.x[i][0] + 0.5 * ps_.h[i] / cfg_.h_over_dx);
  return decomp_->max(z) - cfg_.output.surge_origin;
}

template <int D>
double Runner<D>::water_height(double xp, double yp) const {
  // Height of the water column at x = xp: particles within one spacing of xp,
  // walked upward from the floor while the centre-to-centre gap to the next
  // one is at most 1.5 spacings (a detached drop or splash above is not the
  // water surface; the lattice itself has gaps of one spacing).
  std::vector<double> ys;
  const int up = Dim - 1;
  // The spacing of the lattice a particle was placed on at t = 0, h/(h/dx)
  // of its ancestor: a dynamic daughter's h is alpha^k times its ancestor's,
  // k = ids::level_of(id) the dynamic splits only (not `level`, which also
  // counts a block's static splits, whose lattice is filled in at h/(h/dx));
  // its neighbours are as far apart as the ancestor's lattice wherever the
  // refinement has not filled it in.
  const double alpha = cfg_.refinement.alpha;
  for (std::size_t i = 0; i < ps_.n_owned; ++i) {
    const double d = ps_.h[i] / cfg_.h_over_dx / std::pow(alpha, static_cast<int>(ids::level_of(ps_.id[i])));
    if (std::abs(ps_.x[i][0] - xp) < d && (Dim == 2 || std::abs(ps_.x[i][1] - yp) < d)) {
      ys.push_back(ps_.x[i][up]);
      ys.push_back(d);
    }
  }
  const auto all = decomp_->allgatherv(ys);
  std::vector<std::pair<double, double>> col;
  for (std::size_t k = 0; k + 1 < all.size(); k += 2) col.emplace_back(all[k], all[k + 1]);
  std::sort(col.begin(), col.end());
  double top = walls_.lower[up], prev = walls_.lower[up] - 0.5 * (col.empty() ? 0.0 : col.front().second);
  for (const auto& [y, d] : col) {
    if (y - prev > 1.5 * d) break;
    prev = std::max(prev, y);
    top = std::max(top, y + 0.5 * d);
  }
  return top - walls_.lower[up];
}

template <int D>
std::vector<ProbeValue<D>> Runner<D>::point_probes() const {
  // Each rank's terms (owned fluid particles only), packed as
  // [probe, id bits, w, w p, w v]; every rank gathers all of them and sums
  // each probe's terms in id order (probe_value): bitwise the same result on
  // any number of ranks. Supports are small, so the terms are few.
  const auto& P = cfg_.output.points;
  constexpr std::size_t stride = 4 + Dim;
  std::vector<V> points(P.size());
  for (std::size_t k = 0; k < P.size(); ++k)
    for (int d = 0; d < Dim; ++d) points[k][d] = P[k].position[static_cast<std::size_t>(d)];
  std::vector<std::vector<ProbeTerm<Dim>>> terms;
  probe_terms<Dim>(ps_, ps_.n_owned, points, walls_, terms);
  std::vector<double> mine;
  for (std::size_t k = 0; k < P.size(); ++k)
    for (const auto& tm : terms[k]) {
      mine.push_back(static_cast<double>(k));
      mine.push_back(std::bit_cast<double>(tm.id));
      mine.push_back(tm.w);
      mine.push_back(tm.wp);
      for (int d = 0; d < Dim; ++d) mine.push_back(tm.wv[d]);
    }
  const std::vector<double> all = decomp_->allgatherv(mine);
  std::vector<std::vector<ProbeTerm<Dim>>> per(P.size());
  for (std::size_t o = 0; o + stride <= all.size(); o += stride) {
    ProbeTerm<Dim> tm;
    tm.id = std::bit_cast<std::uint64_t>(all[o + 1]);
    tm.w = all[o + 2];
    tm.wp = all[o + 3];
    for (int d = 0; d < Dim; ++d) tm.wv[d] = all[o + 4 + static_cast<std::size_t>(d)];
    per[static_cast<std::size_t>(all[o])].push_back(tm);
  }
  std::vector<ProbeValue<Dim>> out;
  for (auto& ts : per) out.push_back(probe_value<Dim>(ts));
  return out;
}

template <int D>
void Runner<D>::write_probes() {
  ScopedTimer t(times_.probes);
  // Every output.probes.every steps (step 0 included); a restart keeps the
  // schedule, since step_ continues.
  if (step_ % static_cast<std::uint64_t>(cfg_.output.probes_every) != 0) return;
  if (cfg_.output.surge_front) {
    const double z = surge_front();
    const double g = g_.norm();
    if (io_->surge) {
      const double row[] = {time_, time_ * std::sqrt(g / cfg_.output.surge_H0), z, z / cfg_.output.surge_Z0};
      io_->surge->row(row);
    }
  }
  if (!cfg_.output.water_height.empty()) {
    std::vector<double> row{time_};
    for (const auto& at : cfg_.output.water_height)
      row.push_back(water_height(at[0], Dim == 3 ? at[1] : 0.0));
    if (io_->height) io_->height->row(row);
  }
  if (!cfg_.output.points.empty()) {
    std::vector<double> row{time_};
    for (const auto& pv : point_probes()) {
      row.push_back(pv.p);
      for (int d = 0; d < Dim; ++d) row.push_back(pv.v[d]);
      row.push_back(static_cast<double>(pv.n));
    }
    if (io_->points) io_->points->row(row);
  }
}

template <int D>
void Runner<D>::write_snapshot() {
  ScopedTimer t(times_.output);
  // The next output time after this one, from the time (not the count): an
  // extra snapshot of a final state off the schedule does not shift it.
  const double every = cfg_.output.snapshot_every;
  next_snapshot_ = (std::floor(time_ / every * (1 + 1e-12)) + 1) * every;
  if (!opt_.write_outputs) {
    ++snapshot_index_;
    return;
  }
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%06llu.h5", static_cast<unsigned long long>(snapshot_index_));
  const std::uint64_t n = io::write_snapshot<Dim>(comm_, out_ + "/snapshots/" + name, ps_, time_, step_);
  last_snapshot_time_ = time_;
  if (io_->xdmf) io_->xdmf->add(std::string("snapshots/") + name, time_, n, Dim);
  ++snapshot_index_;
}

template <int D>
void Runner<D>::progress(bool force) {
  if (opt_.quiet || !comm_.root()) return;
  const double since = seconds_since(last_progress_);
  if (!force && since < cfg_.output.progress_interval) return;
  last_progress_ = Clock::now();
  const double wall = seconds_since(start_);
  const double rate = wall > 0 ? particle_steps_ / wall : 0;
  const double eta = time_ > 0 ? wall * (cfg_.t_end - time_) / time_ : 0;
  std::printf(
      "step %8llu  t = %.4f / %.4f s  dt = %.3e s  particles %llu  %.3g particle-steps/s  imbalance %.3f"
      "  eta %.0f s",
      static_cast<unsigned long long>(step_), time_, cfg_.t_end, dt_,
      static_cast<unsigned long long>(global_particles_), rate, imbalance_, eta);
  if (refining_) std::printf("  split %llu", static_cast<unsigned long long>(particles_split_));
  if (refine_.merge) std::printf("  merged %llu", static_cast<unsigned long long>(particles_merged_));
  if (rebalances_ > 0)
    std::printf("  rebalances %llu (last %.3f -> %.3f)", static_cast<unsigned long long>(rebalances_),
                last_rebalance_.imbalance_before, last_rebalance_.imbalance_after);
  std::printf("\n");
  std::fflush(stdout);
}

template <int D>
bool Runner<D>::stop_requested() {
  // Signals arrive on any rank; the stop file is looked at by rank 0. All
  // ranks agree, in one reduction per step.
  bool stop = g_stop_signal != 0;
  // stat(2) on a path made once: no allocation per step.
  if (stop_path_.empty()) stop_path_ = out_ + "/STOP";
  struct stat st {};
  if (comm_.root() && opt_.write_outputs && ::stat(stop_path_.c_str(), &st) == 0) stop = true;
  return comm_.any(stop);
}

template <int D>
int Runner<D>::run() {
  start_ = Clock::now();
  last_progress_ = start_;
  last_checkpoint_wall_ = start_;
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGUSR1, on_stop_signal);
  if (opt_.restart.empty())
    initialise();
  else
    restore(opt_.restart);
  progress(true);
  bool stopped = false;
  while (!finished()) {
    step();
    const auto& O = cfg_.output;
    bool ckpt = O.checkpoint_every > 0 && time_ >= next_checkpoint_ * (1 - 1e-12);
    if (O.checkpoint_wall_interval > 0)
      ckpt = ckpt ||
             comm_.any(comm_.root() && seconds_since(last_checkpoint_wall_) >= O.checkpoint_wall_interval);
    if (stop_requested()) {
      stopped = true;
      break;
    }
    if (ckpt) write_checkpoint();
  }
  if (cfg_.output.snapshot_every > 0 && time_ > last_snapshot_time_)
    write_snapshot();  // the final state, when it did not fall on an output time
  if (step_ % static_cast<std::uint64_t>(cfg_.output.diagnostics_every) != 0) write_diagnostics();
  if (stopped || cfg_.output.checkpoint_at_end) write_checkpoint();
  progress(true);
  write_summary(seconds_since(start_));
  if (stopped && comm_.root())
    std::printf(
        "splitsph: stopped at step %llu (t = %.6g s) by %s after writing a checkpoint; continue with\n"
        "  splitsph run %s --out %s --restart latest\n",
        static_cast<unsigned long long>(step_), time_, g_stop_signal ? "a signal" : "the stop file",
        cfg_.file.c_str(), out_.c_str());
  if (stopped && comm_.root() && opt_.write_outputs) fs::remove(out_ + "/STOP");
  return stopped ? kExitCheckpointed : kExitOk;
}

template <int D>
void Runner<D>::write_checkpoint() {
  if (!opt_.write_outputs) return;
  ScopedTimer t(times_.output);
  const std::string dir = out_ + "/checkpoints";
  if (comm_.root()) fs::create_directories(dir);
  char name[64];
  std::snprintf(name, sizeof name, "checkpoint_%06llu.h5",
                static_cast<unsigned long long>(checkpoint_index_));
  const double every = cfg_.output.checkpoint_every;
  io::CheckpointState st;
  st.case_name = cfg_.name;
  st.parameters = YAML::Dump(cfg_.resolved);
  st.code_version = version();
  st.time = time_;
  st.dt = dt_;
  st.step = step_;
  st.particle_steps = particle_steps_;
  st.wall_crossings = decomp_->sum(wall_crossings_);
  st.snapshot_index = snapshot_index_;
  st.next_snapshot = next_snapshot_;
  st.last_snapshot_time = last_snapshot_time_;
  st.checkpoint_index = checkpoint_index_ + 1;
  st.next_checkpoint = every > 0 ? (std::floor(time_ / every * (1 + 1e-12)) + 1) * every : 0;
  st.particles_split = particles_split_;
  st.rebalances = rebalances_;
  st.particles_moved = particles_moved_;
  st.refine_seconds = refine_seconds_before_ + decomp_->max(times_.refine);
  st.rebalance_seconds = rebalance_seconds_before_ + decomp_->max(times_.rebalance);
  st.waves = waves_;
  st.splits_refused_near_wall = refused_wall_;
  st.rebalance_pending = rebalance_pending_ ? 1 : 0;
  st.last_rebalance_before = last_rebalance_.imbalance_before;
  st.last_rebalance_after = last_rebalance_.imbalance_after;
  st.last_rebalance_seconds = last_rebalance_.seconds;
  st.last_rebalance_moved = last_rebalance_.moved;
  st.particles_left = decomp_->sum(particles_left_);
  st.mass_left = mass_left_;
  decomp_->sum(std::span<double>(&st.mass_left, 1));
  st.particles_merged = particles_merged_;
  st.merges_by_adoption = adopted_;
  st.next_origin = next_origin_;
  st.merge_waves = merge_waves_;
  st.merge_seconds = merge_seconds_before_ + decomp_->max(times_.merge);
  st.merge_energy_change = merge_energy_change_;
  st.merge_angular_change = merge_angular_change_;
  st.merge_energy_wave_max = merge_energy_wave_max_;
  st.merge_angular_wave_max = merge_angular_wave_max_;
  if (io_->diagnostics) io_->diagnostics->flush();
  if (io_->surge) io_->surge->flush();
  if (io_->height) io_->height->flush();
  if (io_->points) io_->points->flush();
  io::write_checkpoint<Dim>(comm_, dir + "/" + name, ps_, st);
  if (comm_.root()) io::prune_checkpoints(dir, cfg_.output.checkpoint_keep);
  ++checkpoint_index_;
  next_checkpoint_ = st.next_checkpoint;
  last_checkpoint_wall_ = Clock::now();
}

template <int D>
void Runner<D>::restore(const std::string& checkpoint) {
  std::string path = checkpoint;
  if (path == "latest") {
    // Rank 0 looks, every rank uses its answer.
    path = comm_.broadcast(comm_.root() ? io::latest_checkpoint(out_ + "/checkpoints") : std::string());
    if (path.empty())
      throw ConfigError(out_ + "/checkpoints: --restart latest: no complete checkpoint there");
  }
  ps_.drop_copies();
  io::CheckpointState st;
  try {
    st = io::read_checkpoint<Dim>(comm_, path, cfg_.name, ps_);
  } catch (const io::Error& e) {
    // read_checkpoint agrees on every failure: a bad checkpoint is bad input.
    throw ConfigError(e.what());
  }
  // Even slabs as read; the block map from their cost, then every particle
  // moves to its owner (the all-ranks exchange of a new map).
  for (std::size_t i = 0; i < ps_.n_owned; ++i) ps_.p[i] = eos_.pressure(ps_.rho[i]);
  decomp_->rebalance(ps_, cfg_.decomposition.rebalance_trigger, true);
  time_ = st.time;
  dt_ = st.dt;
  step_ = st.step;
  particle_steps_ = st.particle_steps;
  wall_crossings_ = comm_.root() ? st.wall_crossings : 0;  // a global count, kept on rank 0
  snapshot_index_ = st.snapshot_index;
  next_snapshot_ = st.next_snapshot;
  last_snapshot_time_ = st.last_snapshot_time;
  checkpoint_index_ = st.checkpoint_index;
  next_checkpoint_ = st.next_checkpoint;
  particles_split_ = st.particles_split;
  rebalances_ = st.rebalances;
  particles_moved_ = st.particles_moved;
  waves_ = st.waves;
  refused_wall_ = st.splits_refused_near_wall;
  rebalance_pending_ = st.rebalance_pending != 0;
  last_rebalance_.imbalance_before = st.last_rebalance_before;
  last_rebalance_.imbalance_after = st.last_rebalance_after;
  last_rebalance_.seconds = st.last_rebalance_seconds;
  last_rebalance_.moved = st.last_rebalance_moved;
  particles_left_ = comm_.root() ? st.particles_left : 0;  // global, kept on rank 0
  mass_left_ = comm_.root() ? st.mass_left : 0;
  refine_seconds_before_ = st.refine_seconds;
  rebalance_seconds_before_ = st.rebalance_seconds;
  particles_merged_ = st.particles_merged;
  adopted_ = st.merges_by_adoption;
  next_origin_ = st.next_origin;
  merge_waves_ = st.merge_waves;
  merge_seconds_before_ = st.merge_seconds;
  merge_energy_change_ = st.merge_energy_change;
  merge_angular_change_ = st.merge_angular_change;
  merge_energy_wave_max_ = st.merge_energy_wave_max;
  merge_angular_wave_max_ = st.merge_angular_wave_max;
  global_particles_ = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));
  update_cell_size();
  imbalance_ = decomp_->imbalance(ps_);
  if (opt_.write_outputs) {
    if (comm_.root()) {
      truncate_csv_after(out_ + "/diagnostics.csv", static_cast<double>(step_));
      truncate_csv_after(out_ + "/probes/surge_front.csv", time_);
      truncate_csv_after(out_ + "/probes/water_height.csv", time_);
      truncate_csv_after(out_ + "/probes/points.csv", time_);
    }
    comm_.barrier();
    open_outputs(true);
    // The XDMF index again lists the snapshots written before the checkpoint.
    if (cfg_.output.snapshot_every > 0) {
      for (std::uint64_t k = 0; k < snapshot_index_; ++k) {
        char name[64];
        std::snprintf(name, sizeof name, "snapshots/snapshot_%06llu.h5", static_cast<unsigned long long>(k));
        if (!fs::exists(out_ + "/" + name)) continue;
        const auto f = io::File::open(comm_, out_ + "/" + name);
        const double t = f.read_attribute<double>("time");
        const auto n = f.dataset_info("particles/id").shape.at(0);
        if (io_->xdmf) io_->xdmf->add(name, t, n, Dim);
      }
    }
  }
  if (comm_.root() && !opt_.quiet)
    std::printf("restarted from %s: step %llu, t = %.6g s, %llu particles on %d rank(s)\n", path.c_str(),
                static_cast<unsigned long long>(step_), time_,
                static_cast<unsigned long long>(global_particles_), comm_.size());
}

template <int D>
void Runner<D>::write_summary(double wall) {
  if (!opt_.write_outputs) return;
  // Phase times: max over ranks (the slowest rank sets the pace).
  double ph[9] = {times_.neighbour, times_.pairs,  times_.integration, times_.halo,  times_.migration,
                  times_.rebalance, times_.refine, times_.output,      times_.probes};
  for (double& x : ph) x = decomp_->max(x);
  const double decomp_merge_max = decomp_->max(times_.merge);
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  const double rss = decomp_->max(static_cast<double>(ru.ru_maxrss) * 1024.0);
  const std::uint64_t crossings = decomp_->sum(wall_crossings_);
  const std::uint64_t left = decomp_->sum(particles_left_);
  double mass_left = mass_left_;
  decomp_->sum(std::span<double>(&mass_left, 1));
  if (!comm_.root()) return;
  std::ofstream j(out_ + "/run.json");
  j.precision(17);
  j << "{\n";
  j << "  \"case\": \"" << cfg_.name << "\",\n";
  j << "  \"case_file\": \"" << cfg_.file << "\",\n";
  j << "  \"ranks\": " << comm_.size() << ",\n";
  j << "  \"threads\": " << opt_.threads << ",\n";
  j << "  \"steps\": " << step_ << ",\n";
  j << "  \"simulated_time\": " << time_ << ",\n";
  j << "  \"wall_seconds\": " << wall << ",\n";
  j << "  \"particle_steps\": " << particle_steps_ << ",\n";
  j << "  \"particle_steps_per_second\": " << (wall > 0 ? particle_steps_ / wall : 0) << ",\n";
  j << "  \"final_particles\": " << global_particles_ << ",\n";
  j << "  \"particles_split\": " << particles_split_ << ",\n";
  j << "  \"splits_refused_near_wall\": " << refused_wall_ << ",\n";
  j << "  \"refinement_waves\": " << waves_ << ",\n";
  j << "  \"particles_merged\": " << particles_merged_ << ",\n";
  j << "  \"merge_waves\": " << merge_waves_ << ",\n";
  j << "  \"merges_across_ranks\": " << merges_across_ranks_ << ",\n";
  j << "  \"merges_by_adoption\": " << adopted_ << ",\n";
  j << "  \"merge_seconds\": " << merge_seconds_before_ + decomp_merge_max << ",\n";
  j << "  \"merge_energy_change\": " << merge_energy_change_ << ",\n";
  j << "  \"merge_energy_change_wave_max\": " << merge_energy_wave_max_ << ",\n";
  j << "  \"merge_angular_momentum_change\": " << merge_angular_change_ << ",\n";
  j << "  \"merge_angular_momentum_change_wave_max\": " << merge_angular_wave_max_ << ",\n";
  j << "  \"rebalances\": " << rebalances_ << ",\n";
  j << "  \"particles_moved_by_rebalance\": " << particles_moved_ << ",\n";
  j << "  \"last_rebalance\": {\"imbalance_before\": " << last_rebalance_.imbalance_before
    << ", \"imbalance_after\": " << last_rebalance_.imbalance_after
    << ", \"moved\": " << last_rebalance_.moved << ", \"seconds\": " << last_rebalance_.seconds << "},\n";
  j << "  \"refine_seconds\": " << refine_seconds_before_ + ph[6] << ",\n";
  j << "  \"refine_fraction_of_wall\": " << (wall > 0 ? ph[6] / wall : 0) << ",\n";
  j << "  \"rebalance_seconds\": " << rebalance_seconds_before_ + ph[5] << ",\n";
  j << "  \"imbalance\": " << imbalance_ << ",\n";
  j << "  \"wall_crossings\": " << crossings << ",\n";
  j << "  \"particles_left\": " << left << ",\n";
  j << "  \"mass_left\": " << mass_left << ",\n";
  j << "  \"max_rss_bytes_per_rank\": " << rss << ",\n";
  j << "  \"phase_seconds\": {\"neighbour_search\": " << ph[0] << ", \"pair_loops\": " << ph[1]
    << ", \"integration\": " << ph[2] << ", \"halo_and_ghosts\": " << ph[3] << ", \"migration\": " << ph[4]
    << ", \"rebalance\": " << ph[5] << ", \"refine\": " << ph[6] << ", \"output\": " << ph[7]
    << ", \"probes\": " << ph[8] << ", \"merge\": " << decomp_merge_max << "},\n";
  j << "  \"versions\": {\"splitsph\": \"" << version() << "\", \"hdf5\": \"" << H5_VERS_MAJOR << "."
    << H5_VERS_MINOR << "." << H5_VERS_RELEASE << "\", \"mpi\": \"" << MPI_VERSION << "." << MPI_SUBVERSION
    << "\", \"eigen\": \"" << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION
    << "\"},\n";
  j << "  \"parameters\": " << yaml_to_json(cfg_.resolved, 2) << "\n";
  j << "}\n";
}

template class Runner<2>;
template class Runner<3>;

int run_main(const mpi::Comm& comm, const RunOptions& opt) {
  // Errors every rank sees alike are reported by rank 0 and returned by every
  // rank; an error of one rank alone is reported by that rank, which ends the
  // job with MPI_Abort (so that no rank waits forever in a collective).
  const auto report = [&](const char* what, const std::exception& e) {
    if (comm.root()) std::fprintf(stderr, "splitsph: %s: %s\n", what, e.what());
  };
  CaseConfig cfg;
  try {
    (void)fault_spec();  // a bad SPLITSPH_FAULT is bad input
    io::set_local_failure_handler(abort_on_local_io_failure);
    cfg = load_case(opt.case_file, opt.overrides);
  } catch (const ConfigError& e) {
    report("error", e);
    return kExitBadInput;
  }
  try {
    const auto go = [&](auto&& r) {
      if (comm.root() && !opt.quiet)
        std::printf("splitsph %s: case %s (%dD) on %d rank(s) x %d thread(s), c0 = %.4g m/s, output in %s\n",
                    version(), cfg.name.c_str(), cfg.dimension, comm.size(), opt.threads, cfg.c0,
                    (opt.out_dir.empty() ? "out/" + cfg.name : opt.out_dir).c_str());
      return r.run();
    };
    if (cfg.dimension == 3) return go(Runner<3>(comm, cfg, opt));
    return go(Runner<2>(comm, cfg, opt));
  } catch (const ConfigError& e) {
    report("error", e);
    return kExitBadInput;
  } catch (const BlowUpError&) {
    return kExitBlowUp;  // reported by Runner::check_blowup
  } catch (const io::Error& e) {
    if (e.agreed()) {
      report("I/O error", e);
      return kExitIo;
    }
    comm.abort(std::string("I/O error: ") + e.what(), kExitIo);
  } catch (const std::exception& e) {
    comm.abort(std::string("error: ") + e.what(), kExitInternal);
  }
  return kExitInternal;
}

}  // namespace sph::app
