#include "app/runner.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "io/csv.hpp"
#include "io/snapshot.hpp"
#include "src/scene.hpp"
#include "src/version.hpp"

namespace sph::app {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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

struct Runner::Outputs {
  std::unique_ptr<io::CsvWriter> diagnostics, surge, height;
  std::unique_ptr<io::XdmfWriter> xdmf;
};

Runner::Runner(const mpi::Comm& comm, const CaseConfig& cfg, const RunOptions& opt)
    : comm_(comm), cfg_(cfg), opt_(opt), io_(std::make_unique<Outputs>()) {
  out_ = opt.out_dir.empty() ? "out/" + cfg.name : opt.out_dir;
  eos_ = make_eos(cfg);
  phys_ = PhysicsParams{cfg.av_alpha, cfg.av_beta, cfg.nu};
  walls_ = make_walls<Dim>(cfg);
  for (int d = 0; d < Dim; ++d) g_[d] = cfg.gravity[static_cast<std::size_t>(d)];
  h_max_ = max_smoothing_length(cfg);
  range_ = CubicSpline<Dim>::support * h_max_;
  typename mpi::BlockDecomposition<Dim>::Geometry geo;
  geo.lower = walls_.lower;
  geo.upper = walls_.upper;
  for (int d = 0; d < Dim; ++d) {
    geo.periodic[static_cast<std::size_t>(d)] = walls_.periodic(d);
    if (walls_.periodic(d) && walls_.upper[d] - walls_.lower[d] < 2.0 * range_)
      throw ConfigError(cfg.file + ": tank: a periodic axis must be at least twice the kernel support (" +
                        std::to_string(2.0 * range_) + " m) long");
  }
  geo.min_cell = range_;
  geo.block_cells = cfg.decomposition.block_cells;
  decomp_ = std::make_unique<mpi::BlockDecomposition<Dim>>(comm, geo);
  omp_set_num_threads(std::max(1, opt.threads));
}

Runner::~Runner() = default;

bool Runner::finished() const {
  const bool by_time = time_ >= cfg_.t_end * (1.0 - 1e-12);
  const bool by_steps = cfg_.max_steps > 0 && step_ >= cfg_.max_steps;
  return by_time || by_steps;
}

void Runner::initialise() {
  // Decomposition first: the block map from the scene's positions, then
  // every rank builds only the particles it owns.
  decomp_->initial_partition([&](const std::function<void(const V&, double)>& visit) {
    enumerate_scene<Dim>(cfg_, eos_, [&](const SceneParticle<Dim>& p) { visit(p.x, 1.0); });
  });
  build_scene<Dim>(cfg_, eos_, ps_, [&](const V& x) { return decomp_->owns(x); });
  global_particles_ = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));
  if (global_particles_ == 0) throw ConfigError(cfg_.file + ": blocks: the scene has no particles");
  for (std::size_t i = 0; i < ps_.n_owned; ++i) ps_.p[i] = eos_.pressure(ps_.rho[i]);
  evaluate();  // a^0, drho^0 and the first dt
  ps_.drop_copies();
  dt_ = dt_next_;
  next_snapshot_ = 0;
  imbalance_ = decomp_->imbalance(ps_);
  if (opt_.write_outputs) {
    if (comm_.root()) {
      fs::create_directories(out_);
      fs::create_directories(out_ + "/probes");
      std::ofstream(out_ + "/parameters.yaml") << "# splitsph " << version() << ": resolved parameters of "
                                                << cfg_.file << "\n"
                                                << YAML::Dump(cfg_.resolved) << "\n";
    }
    const bool root = comm_.root();
    io_->diagnostics = std::make_unique<io::CsvWriter>(
        comm_, out_ + "/diagnostics.csv",
        std::vector<std::string>{"step", "time", "dt", "particles", "mass", "kinetic_energy", "potential_energy",
                                 "momentum_x", "momentum_y", "angular_momentum", "max_speed", "imbalance",
                                 "wall_crossings"});
    if (cfg_.output.surge_front)
      io_->surge = std::make_unique<io::CsvWriter>(
          comm_, out_ + "/probes/surge_front.csv",
          std::vector<std::string>{"time", "t_sqrt_g_over_H0", "Z", "Z_over_Z0"}, io::CsvWriter::Mode::kTruncate, 100);
    if (!cfg_.output.water_height.empty()) {
      std::vector<std::string> cols{"time"};
      for (double x : cfg_.output.water_height) {
        std::ostringstream s;
        s << "H_at_x=" << x;
        cols.push_back(s.str());
      }
      io_->height = std::make_unique<io::CsvWriter>(comm_, out_ + "/probes/water_height.csv", cols, io::CsvWriter::Mode::kTruncate, 100);
    }
    if (cfg_.output.snapshot_every > 0 && root)
      io_->xdmf = std::make_unique<io::XdmfWriter>(out_ + "/snapshots.xdmf");
  }
  write_diagnostics();
  write_probes();
  if (cfg_.output.snapshot_every > 0) write_snapshot();
}

double Runner::next_stop() const {
  double t = cfg_.t_end;
  if (cfg_.output.snapshot_every > 0) t = std::min(t, next_snapshot_);
  return t;
}

void Runner::evaluate() {
  {
    ScopedTimer t(times_.halo);
    decomp_->exchange_halo(ps_, range_, kEval);
    for (std::size_t k = ps_.n_owned; k < ps_.n_local(); ++k) ps_.p[k] = eos_.pressure(ps_.rho[k]);
    add_wall_ghosts(ps_, walls_, range_, eos_, g_);
  }
  {
    ScopedTimer t(times_.neighbour);
    cells_.build(ps_.x, ps_.id, ps_.size(), decomp_->origin(), decomp_->cell_size());
  }
  StepLimits lim;
  {
    ScopedTimer t(times_.pairs);
    lim = loop_.evaluate(ps_, cells_, eos_, phys_, g_);
  }
  dt_next_ = decomp_->min(Integrator<Dim>::time_step(lim, cfg_.cfl));
}

void Runner::step() {
  // Land exactly on output times and on the end time.
  const double dt = std::min(dt_, next_stop() - time_);
  {
    ScopedTimer t(times_.integration);
    Integrator<Dim>::kick_drift(ps_, dt);  // v^{n+1/2}, rho^{n+1/2}, x^{n+1}
    Integrator<Dim>::wrap_periodic(ps_, walls_);
    wall_crossings_ += Integrator<Dim>::enforce_walls(ps_, walls_);
  }
  {
    ScopedTimer t(times_.migration);
    decomp_->migrate(ps_);  // owned particles that left this rank's blocks
  }
  if (cfg_.decomposition.rebalance_every > 0 && (step_ + 1) % cfg_.decomposition.rebalance_every == 0) {
    ScopedTimer t(times_.rebalance);
    decomp_->rebalance(ps_, cfg_.decomposition.rebalance_trigger, false);
  }
  {
    ScopedTimer t(times_.integration);
    Integrator<Dim>::predict(ps_, dt, eos_);  // evaluation state v*, rho*, p*
  }
  evaluate();  // halo exchange, wall ghosts, cell list, pair loop, global dt
  ps_.drop_copies();
  {
    ScopedTimer t(times_.integration);
    Integrator<Dim>::kick(ps_, dt, eos_);  // v^{n+1}, rho^{n+1}
  }
  time_ += dt;
  dt_ = dt_next_;
  ++step_;
  global_particles_ = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));
  particle_steps_ += static_cast<double>(global_particles_);

  if (step_ % static_cast<std::uint64_t>(cfg_.output.diagnostics_every) == 0) write_diagnostics();
  write_probes();
  if (cfg_.output.snapshot_every > 0 && time_ >= next_snapshot_ * (1 - 1e-12)) write_snapshot();
  progress(false);
}

void Runner::write_diagnostics() {
  ScopedTimer t(times_.output);
  imbalance_ = decomp_->imbalance(ps_);
  double s[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // mass, ke, pe, px, py, L, wall crossings
  double vmax = 0;
  for (std::size_t i = 0; i < ps_.n_owned; ++i) {
    const double m = ps_.m[i];
    const V& x = ps_.x[i];
    const V& v = ps_.v[i];
    s[0] += m;
    s[1] += 0.5 * m * v.squaredNorm();
    s[2] -= m * g_.dot(x - walls_.lower);
    s[3] += m * v[0];
    s[4] += m * v[1];
    s[5] += m * (x[0] * v[1] - x[1] * v[0]);
    vmax = std::max(vmax, v.norm());
  }
  s[6] = static_cast<double>(wall_crossings_);
  decomp_->sum(std::span<double>(s, 7));
  vmax = decomp_->max(vmax);
  if (!io_->diagnostics) return;
  const double row[] = {static_cast<double>(step_), time_, dt_, static_cast<double>(global_particles_), s[0], s[1],
                        s[2], s[3], s[4], s[5], vmax, imbalance_, s[6]};
  io_->diagnostics->row(row);
}

double Runner::surge_front() const {
  // Z = max_i (x_i + d_i/2) - origin over fluid particles, d_i = h_i/(h/dx):
  // the leading edge of the front particle's volume, so that Z = Z0 at t = 0.
  double z = -1e300;
  for (std::size_t i = 0; i < ps_.n_owned; ++i) z = std::max(z, ps_.x[i][0] + 0.5 * ps_.h[i] / cfg_.h_over_dx);
  return decomp_->max(z) - cfg_.output.surge_origin;
}

double Runner::water_height(double xp) const {
  // Height of the water column at x = xp: particles within one spacing of xp,
  // walked upward from the floor while the gap to the next one is below two
  // spacings (a detached drop or splash above is not the water surface).
  std::vector<double> ys;
  const int up = Dim - 1;
  for (std::size_t i = 0; i < ps_.n_owned; ++i) {
    const double d = ps_.h[i] / cfg_.h_over_dx;
    if (std::abs(ps_.x[i][0] - xp) < d) {
      ys.push_back(ps_.x[i][up]);
      ys.push_back(d);
    }
  }
  const auto all = decomp_->allgatherv(ys);
  std::vector<std::pair<double, double>> col;
  for (std::size_t k = 0; k + 1 < all.size(); k += 2) col.emplace_back(all[k], all[k + 1]);
  std::sort(col.begin(), col.end());
  double top = walls_.lower[up];
  for (const auto& [y, d] : col) {
    if (y - 0.5 * d > top + 2.0 * d) break;
    top = std::max(top, y + 0.5 * d);
  }
  return top - walls_.lower[up];
}

void Runner::write_probes() {
  ScopedTimer t(times_.probes);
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
    for (double x : cfg_.output.water_height) row.push_back(water_height(x));
    if (io_->height) io_->height->row(row);
  }
}

void Runner::write_snapshot() {
  ScopedTimer t(times_.output);
  next_snapshot_ = static_cast<double>(snapshot_index_ + 1) * cfg_.output.snapshot_every;
  if (!opt_.write_outputs) {
    ++snapshot_index_;
    return;
  }
  char name[64];
  std::snprintf(name, sizeof name, "snapshot_%06llu.h5", static_cast<unsigned long long>(snapshot_index_));
  const std::uint64_t n = io::write_snapshot<Dim>(comm_, out_ + "/snapshots/" + name, ps_, time_, step_);
  if (io_->xdmf) io_->xdmf->add(std::string("snapshots/") + name, time_, n, Dim);
  ++snapshot_index_;
}

void Runner::progress(bool force) {
  if (opt_.quiet || !comm_.root()) return;
  const double since = seconds_since(last_progress_);
  if (!force && since < cfg_.output.progress_interval) return;
  last_progress_ = Clock::now();
  const double wall = seconds_since(start_);
  const double rate = wall > 0 ? particle_steps_ / wall : 0;
  const double eta = time_ > 0 ? wall * (cfg_.t_end - time_) / time_ : 0;
  std::printf("step %8llu  t = %.4f / %.4f s  dt = %.3e s  particles %llu  %.3g particle-steps/s  imbalance %.3f"
              "  eta %.0f s\n",
              static_cast<unsigned long long>(step_), time_, cfg_.t_end, dt_,
              static_cast<unsigned long long>(global_particles_), rate, imbalance_, eta);
  std::fflush(stdout);
}

void Runner::run() {
  start_ = Clock::now();
  last_progress_ = start_;
  initialise();
  progress(true);
  while (!finished()) step();
  if (cfg_.output.snapshot_every > 0 && snapshot_index_ > 0 && next_snapshot_ > time_ * (1 + 1e-12) &&
      time_ > (static_cast<double>(snapshot_index_) - 1) * cfg_.output.snapshot_every * (1 + 1e-12))
    write_snapshot();  // the final state, when it did not fall on an output time
  if (step_ % static_cast<std::uint64_t>(cfg_.output.diagnostics_every) != 0) write_diagnostics();
  progress(true);
  write_summary(seconds_since(start_));
}

void Runner::write_summary(double wall) {
  if (!opt_.write_outputs) return;
  // Phase times: max over ranks (the slowest rank sets the pace).
  double ph[9] = {times_.neighbour, times_.pairs, times_.integration, times_.halo, times_.migration,
                  times_.rebalance, times_.refine, times_.output, times_.probes};
  for (double& x : ph) x = decomp_->max(x);
  struct rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  const double rss = decomp_->max(static_cast<double>(ru.ru_maxrss) * 1024.0);
  const std::uint64_t crossings = decomp_->sum(wall_crossings_);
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
  j << "  \"particles_split\": 0,\n";
  j << "  \"refine_seconds\": " << ph[6] << ",\n";
  j << "  \"rebalance_seconds\": " << ph[5] << ",\n";
  j << "  \"imbalance\": " << imbalance_ << ",\n";
  j << "  \"wall_crossings\": " << crossings << ",\n";
  j << "  \"max_rss_bytes_per_rank\": " << rss << ",\n";
  j << "  \"phase_seconds\": {\"neighbour_search\": " << ph[0] << ", \"pair_loops\": " << ph[1]
    << ", \"integration\": " << ph[2] << ", \"halo_and_ghosts\": " << ph[3] << ", \"migration\": " << ph[4]
    << ", \"rebalance\": " << ph[5] << ", \"refine\": " << ph[6] << ", \"output\": " << ph[7]
    << ", \"probes\": " << ph[8] << "},\n";
  j << "  \"versions\": {\"splitsph\": \"" << version() << "\", \"hdf5\": \"" << H5_VERS_MAJOR << "."
    << H5_VERS_MINOR << "." << H5_VERS_RELEASE << "\", \"mpi\": \"" << MPI_VERSION << "." << MPI_SUBVERSION
    << "\", \"eigen\": \"" << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION
    << "\"},\n";
  j << "  \"parameters\": " << yaml_to_json(cfg_.resolved, 2) << "\n";
  j << "}\n";
}

int run_main(const mpi::Comm& comm, const RunOptions& opt) {
  CaseConfig cfg;
  try {
    cfg = load_case(opt.case_file, opt.overrides);
  } catch (const ConfigError& e) {
    if (comm.root()) std::fprintf(stderr, "splitsph: error: %s\n", e.what());
    return 2;
  }
  try {
    Runner r(comm, cfg, opt);
    if (comm.root() && !opt.quiet)
      std::printf("splitsph %s: case %s on %d rank(s) x %d thread(s), c0 = %.4g m/s, output in %s\n", version(),
                  cfg.name.c_str(), comm.size(), opt.threads, cfg.c0,
                  (opt.out_dir.empty() ? "out/" + cfg.name : opt.out_dir).c_str());
    r.run();
  } catch (const ConfigError& e) {
    if (comm.root()) std::fprintf(stderr, "splitsph: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    comm.abort(std::string("error: ") + e.what(), 1);
  }
  return 0;
}

}  // namespace sph::app
