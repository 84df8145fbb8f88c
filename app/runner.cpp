#include "app/runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "app/block_geometry.hpp"
#include "app/environment.hpp"
#include "app/outputs.hpp"
#include "app/restart.hpp"
#include "io/checkpoint.hpp"
#include "src/case_params.hpp"
#include "src/fault.hpp"
#include "src/scene.hpp"
#include "src/version.hpp"

namespace sph::app {

using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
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

/// Runs f() and adds its wall time to a phase counter.
template <class F>
void timed(double& acc, F&& f) {
  ScopedTimer t(acc);
  f();
}
}  // namespace

template <int D>
Runner<D>::Runner(const mpi::Comm& comm, const CaseConfig& cfg, const RunOptions& opt)
    : comm_(comm), cfg_(cfg), opt_(opt) {
  out_ = opt.out_dir.empty() ? "out/" + cfg.name : opt.out_dir;
  eos_ = make_eos(cfg);
  walls_ = make_walls<Dim>(cfg);
  phys_ = make_physics_params<Dim>(cfg, walls_);
  loop_.configure(phys_);
  for (int d = 0; d < Dim; ++d) g_[d] = cfg.gravity[static_cast<std::size_t>(d)];
  h_max_ = max_smoothing_length(cfg);
  range_ = interaction_range<Dim>(cfg);
  refining_ = cfg.refinement.mode == RefinementMode::Dynamic;
  refine_ = refine::make_params(cfg);
  int level_columns = 1;  // diagnostics.csv particles_level_0 .. level_columns - 1
  {
    int top = 0;  // the deepest level a particle can reach
    for (const BlockSpec& b : cfg.blocks) top = std::max(top, b.level);
    level_columns = top + (refining_ ? refine_.max_level : 0) + 1;
  }
  outputs_ = std::make_unique<Outputs<Dim>>(comm, cfg_, out_, opt.write_outputs, level_columns);
  diagnostics_ = Diagnostics<Dim>(level_columns);
  // Refuse a case too big for the memory before the block map or a particle
  // is allocated.
  check_memory(comm, cfg);
  decomp_ = std::make_unique<mpi::BlockDecomposition<Dim>>(comm, block_geometry<Dim>(cfg));
  ps_.set_optional(phys_.diffusion.model == Diffusion::Antuono, phys_.shifting.enabled, refine_.merge);
  set_threads(comm, opt.threads);
}

template <int D>
Runner<D>::~Runner() = default;

template <int D>
bool Runner<D>::finished() const {
  const bool by_time = state_.simulated_time >= cfg_.t_end * (1.0 - 1e-12);
  const bool by_steps = cfg_.max_steps > 0 && state_.steps >= cfg_.max_steps;
  return by_time || by_steps;
}

template <int D>
void Runner<D>::initialise() {
  // Decomposition first: the block map from the scene's positions, then
  // every rank builds only the particles it owns.
  decomp_->initial_partition(
      [&](const std::function<void(const V&, double)>& visit) { visit_scene_costs<Dim>(cfg_, eos_, visit); });
  build_scene<Dim>(cfg_, eos_, ps_, [&](const V& x) { return decomp_->owns(x); });
  state_.particles = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));  // > 0: the schema checks it
  {
    // Fresh ids of adopted groups (refine::adopt) start above every original one.
    double top = 0;
    for (std::size_t i = 0; i < ps_.n_owned; ++i)
      top = std::max(top, static_cast<double>(ps_.id[i] & ids::kOriginMask<Dim>));  // < 2^40: exact
    state_.next_origin = static_cast<std::uint64_t>(decomp_->max(top)) + 1;
  }
  for (std::size_t i = 0; i < ps_.n_owned; ++i) ps_.p[i] = eos_.pressure(ps_.rho[i]);
  update_cell_size();
  evaluate();  // a^0, drho^0 and the first dt
  ps_.drop_copies();
  sort_owned();  // from the scene's order (a restart keeps the checkpoint's)
  state_.dt = dt_next_;
  state_.next_snapshot = 0;
  state_.imbalance = decomp_->imbalance(ps_);
  outputs_->open();
  write_diagnostics();
  write_probes();
  if (cfg_.output.snapshot_every > 0) write_snapshot();
}

template <int D>
double Runner<D>::next_stop() const {
  double t = cfg_.t_end;
  if (cfg_.output.snapshot_every > 0) t = std::min(t, state_.next_snapshot);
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
  timed(times_.pairs, [&] { loop_.prepare(ps_, cells_, eos_, g_); });  // per-entry values, the support pass
  if (loop_.needs_density_gradient()) {
    // Antuono's diffusion: its gradient pass over the owned particles, then
    // owned -> halo copies, then the ghosts again (the same entries in the
    // same order, now with mirrored gradients).
    timed(times_.pairs, [&] { loop_.density_gradient(ps_); });
    timed(times_.halo, [&] {
      decomp_->refresh_halo(ps_, kGradient);
      add_wall_ghosts(ps_, walls_, range_, eos_, g_, true);
    });
  }
  StepLimits lim;
  timed(times_.pairs, [&] { lim = loop_.forces(ps_); });  // the pair terms: a, drho, the shift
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
  RunState& s = state_;
  const double dt = std::min(s.dt, next_stop() - s.simulated_time);  // land exactly on output and end times
  const FaultSpec& fault = fault_spec();
  if (fault.nan && s.steps + 1 == fault.nan_step && comm_.rank() == fault.nan_rank && ps_.n_owned > 0)
    ps_.v[0][0] = std::numeric_limits<double>::quiet_NaN();  // SPLITSPH_FAULT=nan:STEP:RANK

  timed(times_.integration,
        [&] { Integrator<Dim>::kick_drift(ps_, dt); });  // v^{n+1/2}, rho^{n+1/2}, x^{n+1}
  check_blowup(dt);  // one reduction; before the block map and the cell list cast positions to integers
  timed(times_.integration, [&] { apply_boundaries(); });   // outflow, periodic wrap, wall guard
  timed(times_.migration, [&] { decomp_->migrate(ps_); });  // owned particles that left this rank's blocks
  if (cfg_.decomposition.rebalance_every > 0 && (s.steps + 1) % cfg_.decomposition.rebalance_every == 0)
    rebalance(false);
  timed(times_.integration, [&] { Integrator<Dim>::kick(ps_, dt, eos_); });  // evaluation state v*, rho*, p*
  evaluate();  // halo exchange, wall ghosts, cell list, pair loop, global dt
  ps_.drop_copies();
  if ((s.steps + 1) % kSortEvery == 0) sort_owned();
  timed(times_.integration, [&] {
    Integrator<Dim>::kick(ps_, dt, eos_);  // v^{n+1}, rho^{n+1}
    if (phys_.shifting.enabled) shift_positions();
  });
  s.simulated_time += dt;
  s.dt = dt_next_;
  ++s.steps;
  s.particle_steps += static_cast<double>(s.particles);

  // A wave's rebalance waits for this step's evaluation: the daughters'
  // measured cost (their interactions) is known only now.
  if (s.rebalance_pending) {
    s.rebalance_pending = false;
    rebalance(false);
  }
  if (refining_ && s.steps % static_cast<std::uint64_t>(cfg_.refinement.every) == 0) {
    refine_wave();
    if (refine_.merge) merge_wave();  // calm counters; merges every merge.every steps
  }
  s.particles = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));

  if (s.steps % static_cast<std::uint64_t>(cfg_.output.diagnostics_every) == 0) write_diagnostics();
  write_probes();
  if (cfg_.output.snapshot_every > 0 && s.simulated_time >= s.next_snapshot * (1 - 1e-12)) write_snapshot();
  progress(false);
}

template <int D>
void Runner<D>::apply_boundaries() {
  const auto out = Integrator<Dim>::remove_outflow(ps_, walls_);  // left through an open side
  state_.particles_left += out.count;
  state_.mass_left += out.mass;
  Integrator<Dim>::wrap_periodic(ps_, walls_);
  state_.wall_crossings += Integrator<Dim>::enforce_walls(ps_, walls_);
}

template <int D>
void Runner<D>::shift_positions() {
  const auto n = static_cast<std::int64_t>(ps_.n_owned);
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) ps_.x[i] += ps_.shift[i];
  Integrator<Dim>::wrap_periodic(ps_, walls_);
}

template <int D>
void Runner<D>::check_blowup(double dt) {
  const auto bad = Integrator<Dim>::find_blowup(ps_, cfg_.density_min, cfg_.density_max);
  // The lowest rank that found one reports it (one allreduce per step).
  const int first = static_cast<int>(comm_.min(bad ? comm_.rank() : comm_.size()));
  if (first >= comm_.size()) return;
  const std::uint64_t step = state_.steps + 1;
  const double t = state_.simulated_time + dt;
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
  const std::string where = outputs_->blowup_snapshot(ps_, t, step);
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
    ++state_.refinement_waves;
    gather_neighbours(range_ + refine::halo_margin(refine_), kEval | kRefine, nullptr,
                      nullptr);  // in refine time
    // Drops the copies; daughters come back inside the tank (wrapped on periodic axes).
    const auto st = refine::split<Dim>(ps_, cells_, parents, refine_, walls_, eos_);
    counts[0] = st.split;
    counts[1] = st.refused_wall;
    decomp_->sum(std::span<std::uint64_t>(counts, 2));
    state_.particles_split += counts[0];
    state_.splits_refused_near_wall += counts[1];
    if (counts[0] > 0) update_cell_size();  // the daughters' h
  }
  if (counts[0] > 0) {
    // dt was limited by the parents' h at the last evaluation; the
    // daughters' h is alpha h, and the CFL limit h/(c + mu) scales with it
    // (the force limit sqrt(h/|a|) by sqrt(alpha) only): the next step runs at
    // alpha dt, after which the evaluation with the daughters sets dt again.
    state_.dt *= cfg_.refinement.alpha;
    timed(times_.migration, [&] { decomp_->migrate(ps_); });  // daughters placed across a border
    state_.rebalance_pending = true;  // the wave changed the load: rebalance after the next evaluation
  }
}

template <int D>
void Runner<D>::merge_wave() {
  // After the split wave, on the same synchronised state. The siblings'
  // fields come from halo copies refreshed now (range 2 h_max: every sibling
  // of an owned particle that can pass the distance test is there).
  RunState& s = state_;
  {
    ScopedTimer t(times_.merge);
    const std::uint64_t ready = refine::update_calm<Dim>(ps_, refine_, cfg_.refinement.every);
    // A merge wave costs a halo exchange: every merge.every steps only.
    if (s.steps % refine_.merge_every != 0) return;
    if (decomp_->sum(ready) == 0) return;
    decomp_->exchange_halo(ps_, range_, kMerge);  // the siblings beside this rank: no ghosts, no cell list
    auto st = refine::merge<Dim>(ps_, refine_, walls_, eos_);
    const std::uint64_t waves_per_adoption =
        std::max<std::uint64_t>(1, refine_.merge_min_steps / refine_.merge_every);
    if ((s.steps / refine_.merge_every) % waves_per_adoption == 0) {
      // Adoption of the orphans (src/refine/merge.hpp), every min_steps
      // steps: their records gathered on every rank, grouped alike.
      const auto orphans = decomp_->allgatherv(refine::pack_orphans<Dim>(ps_, st.orphans));
      const auto ad = refine::adopt<Dim>(ps_, refine_, walls_, eos_, orphans, s.next_origin);
      st.merged += ad.merged;
      st.changes.insert(st.changes.end(), ad.changes.begin(), ad.changes.end());
      s.merges_by_adoption += decomp_->sum(ad.merged);
    }
    std::uint64_t counts[2] = {st.merged, st.across};
    decomp_->sum(std::span<std::uint64_t>(counts, 2));
    if (counts[0] == 0) return;
    const std::array<double, 2> sums = merge_changes(st.changes);
    ++s.merge_waves;
    s.particles_merged += counts[0];
    s.merges_across_ranks += counts[1];
    s.merge_energy_change += sums[0];
    s.merge_angular_momentum_change += sums[1];
    s.merge_energy_change_wave_max = std::max(s.merge_energy_change_wave_max, std::abs(sums[0]));
    s.merge_angular_momentum_change_wave_max =
        std::max(s.merge_angular_momentum_change_wave_max, std::abs(sums[1]));
    update_cell_size();  // the parents' h
  }
  // A parent whose centre of mass is in another rank's block.
  timed(times_.migration, [&] { decomp_->migrate(ps_); });
  s.rebalance_pending = true;  // as after a split wave
}

template <int D>
std::array<double, 2> Runner<D>::merge_changes(const std::vector<refine::MergeStats::Change>& changes) const {
  // The energy and angular-momentum changes summed in parent-id order over
  // all ranks: the same figures on any number of ranks (and after a restart).
  std::vector<double> mine;
  mine.reserve(3 * changes.size());
  for (const auto& c : changes) {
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
  std::array<double, 2> sums = {0, 0};
  for (const auto& c : ch) {
    sums[0] += c.kinetic;
    sums[1] += c.angular[2];
  }
  return sums;
}

template <int D>
void Runner<D>::rebalance(bool force) {
  ScopedTimer t(times_.rebalance);
  const auto st = decomp_->rebalance(ps_, cfg_.decomposition.rebalance_trigger, force);
  if (!st.attempted) return;
  state_.set_last_rebalance(st);
  if (st.changed) {
    ++state_.rebalances;
    state_.particles_moved_by_rebalance += st.moved;
  }
  if (comm_.root() && !opt_.quiet)
    std::printf("rebalance at step %llu: imbalance %.3f -> %.3f, %llu particles moved, %.3f s%s\n",
                static_cast<unsigned long long>(state_.steps), st.imbalance_before, st.imbalance_after,
                static_cast<unsigned long long>(st.moved), st.seconds, st.changed ? "" : " (old map kept)");
}

template <int D>
void Runner<D>::write_diagnostics() {
  ScopedTimer t(times_.output);
  state_.imbalance = decomp_->imbalance(ps_);
  const std::vector<double>& row = diagnostics_.row(ps_, *decomp_, g_, walls_.lower, state_);
  outputs_->row(CsvFile::kDiagnostics, row);
}

template <int D>
double Runner<D>::surge_front() const {
  return app::surge_front<Dim>(ps_, *decomp_, cfg_);
}

template <int D>
double Runner<D>::water_height(double xp, double yp) const {
  return app::water_height<Dim>(ps_, *decomp_, walls_, cfg_, xp, yp);
}

template <int D>
std::vector<ProbeValue<D>> Runner<D>::point_probes() const {
  return app::point_probes<Dim>(ps_, *decomp_, walls_, cfg_);
}

template <int D>
void Runner<D>::write_probes() {
  ScopedTimer t(times_.probes);
  // Every output.probes.every steps (step 0 included); a restart keeps the
  // schedule, since the step count continues.
  if (state_.steps % static_cast<std::uint64_t>(cfg_.output.probes_every) != 0) return;
  const double time = state_.simulated_time;
  const auto& O = cfg_.output;
  if (O.surge_front) {
    const double z = surge_front();
    const double row[] = {time, time * std::sqrt(g_.norm() / O.surge_H0), z, z / O.surge_Z0};
    outputs_->row(CsvFile::kSurgeFront, row);
  }
  if (!O.water_height.empty()) {
    std::vector<double> row{time};
    for (const auto& at : O.water_height) row.push_back(water_height(at[0], Dim == 3 ? at[1] : 0.0));
    outputs_->row(CsvFile::kWaterHeight, row);
  }
  if (!O.points.empty()) {
    std::vector<double> row{time};
    for (const auto& pv : point_probes()) {
      row.push_back(pv.p);
      for (int d = 0; d < Dim; ++d) row.push_back(pv.v[d]);
      row.push_back(static_cast<double>(pv.n));
    }
    outputs_->row(CsvFile::kPoints, row);
  }
}

template <int D>
void Runner<D>::write_snapshot() {
  ScopedTimer t(times_.output);
  // The next output time after this one, from the time (not the count): an
  // extra snapshot of a final state off the schedule does not shift it.
  const double every = cfg_.output.snapshot_every;
  state_.next_snapshot = (std::floor(state_.simulated_time / every * (1 + 1e-12)) + 1) * every;
  if (outputs_->enabled()) {
    outputs_->snapshot(ps_, state_.simulated_time, state_.steps, state_.snapshot_index);
    state_.last_snapshot_time = state_.simulated_time;
  }
  ++state_.snapshot_index;
}

template <int D>
void Runner<D>::progress(bool force) {
  if (opt_.quiet || !comm_.root()) return;
  const double since = seconds_since(last_progress_);
  if (!force && since < cfg_.output.progress_interval) return;
  last_progress_ = Clock::now();
  const RunState& s = state_;
  const double wall = seconds_since(start_);
  const double rate = wall > 0 ? s.particle_steps / wall : 0;
  const double eta = s.simulated_time > 0 ? wall * (cfg_.t_end - s.simulated_time) / s.simulated_time : 0;
  std::printf(
      "step %8llu  t = %.4f / %.4f s  dt = %.3e s  particles %llu  %.3g particle-steps/s  imbalance %.3f"
      "  eta %.0f s",
      static_cast<unsigned long long>(s.steps), s.simulated_time, cfg_.t_end, s.dt,
      static_cast<unsigned long long>(s.particles), rate, s.imbalance, eta);
  if (refining_) std::printf("  split %llu", static_cast<unsigned long long>(s.particles_split));
  if (refine_.merge) std::printf("  merged %llu", static_cast<unsigned long long>(s.particles_merged));
  if (s.rebalances > 0)
    std::printf("  rebalances %llu (last %.3f -> %.3f)", static_cast<unsigned long long>(s.rebalances),
                s.last_rebalance_imbalance_before, s.last_rebalance_imbalance_after);
  std::printf("\n");
  std::fflush(stdout);
}

template <int D>
bool Runner<D>::checkpoint_due() const {
  const auto& O = cfg_.output;
  bool due = O.checkpoint_every > 0 && state_.simulated_time >= state_.next_checkpoint * (1 - 1e-12);
  if (O.checkpoint_wall_interval > 0)
    due =
        due || comm_.any(comm_.root() && seconds_since(last_checkpoint_wall_) >= O.checkpoint_wall_interval);
  return due;
}

template <int D>
int Runner<D>::run() {
  start_ = Clock::now();
  last_progress_ = start_;
  last_checkpoint_wall_ = start_;
  const StopRequest stop(opt_.write_outputs ? out_ + "/STOP" : "");
  if (opt_.restart.empty())
    initialise();
  else
    restore(opt_.restart);
  progress(true);
  bool stopped = false;
  while (!finished()) {
    step();
    const bool ckpt = checkpoint_due();
    if (stop.requested(comm_)) {
      stopped = true;
      break;
    }
    if (ckpt) write_checkpoint();
  }
  if (cfg_.output.snapshot_every > 0 && state_.simulated_time > state_.last_snapshot_time)
    write_snapshot();  // the final state, when it did not fall on an output time
  if (state_.steps % static_cast<std::uint64_t>(cfg_.output.diagnostics_every) != 0) write_diagnostics();
  if (stopped || cfg_.output.checkpoint_at_end) write_checkpoint();
  progress(true);
  write_summary(seconds_since(start_));
  if (stopped && comm_.root())
    std::printf(
        "splitsph: stopped at step %llu (t = %.6g s) by %s after writing a checkpoint; continue with\n"
        "  splitsph run %s --out %s --restart latest\n",
        static_cast<unsigned long long>(state_.steps), state_.simulated_time, stop.cause(), cfg_.file.c_str(),
        out_.c_str());
  if (stopped) stop.clear(comm_);
  return stopped ? kExitCheckpointed : kExitOk;
}

template <int D>
void Runner<D>::write_checkpoint() {
  if (!outputs_->enabled()) return;
  ScopedTimer t(times_.output);
  // The state as the whole run sees it, with the schedule after this
  // checkpoint: the next checkpoint's number and time.
  RunState totals = run_totals(state_, times_, *decomp_);
  const double every = cfg_.output.checkpoint_every;
  totals.checkpoint_index = state_.checkpoint_index + 1;
  totals.next_checkpoint =
      every > 0 ? (std::floor(state_.simulated_time / every * (1 + 1e-12)) + 1) * every : 0;
  const io::CheckpointState st{cfg_.name, YAML::Dump(cfg_.resolved), version(), checkpoint_scalars(totals)};
  outputs_->checkpoint(ps_, state_.checkpoint_index, st);
  ++state_.checkpoint_index;
  state_.next_checkpoint = totals.next_checkpoint;
  last_checkpoint_wall_ = Clock::now();
}

template <int D>
void Runner<D>::restore(const std::string& checkpoint) {
  ps_.drop_copies();
  // The checkpoint named, or the newest that passes its checks (checksums,
  // layout, a physical state: app/restart.hpp); a bad one is bad input.
  StateBounds<Dim> bounds{walls_, h_max_, 0};
  for (const BlockSpec& b : cfg_.blocks) bounds.max_level = std::max(bounds.max_level, b.level);
  if (refining_) bounds.max_level += refine_.max_level;  // as the diagnostics' level columns
  const RestartSource src = read_restart<Dim>(comm_, checkpoint, out_ + "/checkpoints", cfg_.name, bounds,
                                              ps_, checkpoint_request());
  const std::string& path = src.path;
  const io::CheckpointState& st = src.state;
  // Even slabs as read; the block map from their cost, then every particle
  // moves to its owner (the all-ranks exchange of a new map).
  for (std::size_t i = 0; i < ps_.n_owned; ++i) ps_.p[i] = eos_.pressure(ps_.rho[i]);
  decomp_->rebalance(ps_, cfg_.decomposition.rebalance_trigger, true);
  restore_from(state_, st.scalars, comm_.root());  // the global counts of kRankSum members on rank 0
  state_.particles = decomp_->sum(static_cast<std::uint64_t>(ps_.n_owned));
  update_cell_size();
  state_.imbalance = decomp_->imbalance(ps_);
  outputs_->reopen(state_.steps, state_.simulated_time, state_.snapshot_index);
  if (comm_.root() && !opt_.quiet)
    std::printf("restarted from %s: step %llu, t = %.6g s, %llu particles on %d rank(s)\n", path.c_str(),
                static_cast<unsigned long long>(state_.steps), state_.simulated_time,
                static_cast<unsigned long long>(state_.particles), comm_.size());
}

template <int D>
void Runner<D>::write_summary(double wall) {
  if (!outputs_->enabled()) return;
  RunSummary s;
  s.totals = run_totals(state_, times_, *decomp_);
  s.phases = times_;
  // Phase times: max over ranks (the slowest rank sets the pace).
  for (double* x :
       {&s.phases.neighbour, &s.phases.pairs, &s.phases.integration, &s.phases.halo, &s.phases.migration,
        &s.phases.rebalance, &s.phases.refine, &s.phases.output, &s.phases.probes, &s.phases.merge})
    *x = decomp_->max(*x);
  s.wall = wall;
  s.max_rss = decomp_->max(max_rss_bytes());
  s.threads = opt_.threads;
  outputs_->summary(s);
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
