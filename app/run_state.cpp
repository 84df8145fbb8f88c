#include "app/run_state.hpp"

#include <algorithm>
#include <stdexcept>

namespace sph::app {

namespace {

using F = RunStateField;
using S = RunStateField::Scope;
using B = RunStateField::Basis;
using R = RunState;
constexpr S kGlobal = S::kGlobal, kRankSum = S::kRankSum;
constexpr B kPhysical = B::kPhysical, kDecomposition = B::kDecomposition, kWallClock = B::kWallClock,
            kJobs = B::kJobs;
constexpr bool kCheckpoint = true, kSummary = true, kNo = false;

// clang-format off
/// name, member, scope, basis, checkpointed, in run.json[, phase seconds added][, format 3 name].
/// run.json's keys are relied on by scripts: never rename one (add freely).
const RunStateField kFields[] = {
    {"steps",                 &R::steps,                 kGlobal,  kPhysical, kCheckpoint, kSummary, nullptr, "step"},
    {"simulated_time",        &R::simulated_time,        kGlobal,  kPhysical, kCheckpoint, kSummary, nullptr, "time"},
    {"dt",                    &R::dt,                    kGlobal,  kPhysical, kCheckpoint, kNo},
    {"particle_steps",        &R::particle_steps,        kGlobal,  kPhysical, kCheckpoint, kSummary},
    // The current global count: recomputed every step, so not checkpointed.
    {"final_particles",       &R::particles,             kGlobal,  kPhysical, kNo,         kSummary},
    {"particles_split",       &R::particles_split,       kGlobal,  kPhysical, kCheckpoint, kSummary},
    {"splits_refused_near_wall", &R::splits_refused_near_wall, kGlobal, kPhysical, kCheckpoint, kSummary},
    {"refinement_waves",      &R::refinement_waves,      kGlobal,  kPhysical, kCheckpoint, kSummary, nullptr, "waves"},
    {"particles_merged",      &R::particles_merged,      kGlobal,  kPhysical, kCheckpoint, kSummary},
    {"merge_waves",           &R::merge_waves,           kGlobal,  kPhysical, kCheckpoint, kSummary},
    // Depends on the decomposition: counted since this job began.
    {"merges_across_ranks",   &R::merges_across_ranks,   kGlobal,  kDecomposition, kNo,    kSummary},
    {"merges_by_adoption",    &R::merges_by_adoption,    kGlobal,  kPhysical, kCheckpoint, kSummary},
    {"merge_seconds",         &R::merge_seconds,         kGlobal,  kWallClock, kCheckpoint, kSummary, &PhaseTimes::merge},
    {"merge_energy_change",   &R::merge_energy_change,   kGlobal,  kPhysical, kCheckpoint, kSummary},
    {"merge_energy_change_wave_max", &R::merge_energy_change_wave_max, kGlobal, kPhysical, kCheckpoint, kSummary},
    {"merge_angular_momentum_change", &R::merge_angular_momentum_change, kGlobal, kPhysical, kCheckpoint, kSummary},
    {"merge_angular_momentum_change_wave_max", &R::merge_angular_momentum_change_wave_max, kGlobal, kPhysical,
     kCheckpoint, kSummary},
    {"rebalances",            &R::rebalances,            kGlobal,  kDecomposition, kCheckpoint, kSummary},
    {"particles_moved_by_rebalance", &R::particles_moved_by_rebalance, kGlobal, kDecomposition, kCheckpoint, kSummary,
     nullptr, "particles_moved"},
    {"last_rebalance.imbalance_before", &R::last_rebalance_imbalance_before, kGlobal, kDecomposition, kCheckpoint,
     kSummary},
    {"last_rebalance.imbalance_after", &R::last_rebalance_imbalance_after, kGlobal, kDecomposition, kCheckpoint,
     kSummary},
    {"last_rebalance.moved",  &R::last_rebalance_moved,  kGlobal,  kDecomposition, kCheckpoint, kSummary},
    {"last_rebalance.seconds", &R::last_rebalance_seconds, kGlobal, kWallClock, kCheckpoint, kSummary},
    {"refine_seconds",        &R::refine_seconds,        kGlobal,  kWallClock, kCheckpoint, kSummary, &PhaseTimes::refine},
    {"rebalance_seconds",     &R::rebalance_seconds,     kGlobal,  kWallClock, kCheckpoint, kSummary,
     &PhaseTimes::rebalance},
    // Recomputed at every diagnostics row and after a restore.
    {"imbalance",             &R::imbalance,             kGlobal,  kDecomposition, kNo,    kSummary},
    {"wall_crossings",        &R::wall_crossings,        kRankSum, kPhysical, kCheckpoint, kSummary},
    {"particles_left",        &R::particles_left,        kRankSum, kPhysical, kCheckpoint, kSummary},
    {"mass_left",             &R::mass_left,             kRankSum, kPhysical, kCheckpoint, kSummary},
    // The output schedule and the state of the waves: checkpointed only.
    {"snapshot_index",        &R::snapshot_index,        kGlobal,  kPhysical, kCheckpoint, kNo},
    {"next_snapshot",         &R::next_snapshot,         kGlobal,  kPhysical, kCheckpoint, kNo},
    {"last_snapshot_time",    &R::last_snapshot_time,    kGlobal,  kPhysical, kCheckpoint, kNo},
    // Differs between a run and its chain of restarts (each job writes its own).
    {"checkpoint_index",      &R::checkpoint_index,      kGlobal,  kJobs,     kCheckpoint, kNo},
    {"next_checkpoint",       &R::next_checkpoint,       kGlobal,  kPhysical, kCheckpoint, kNo},
    {"rebalance_pending",     &R::rebalance_pending,     kGlobal,  kPhysical, kCheckpoint, kNo},
    {"next_origin",           &R::next_origin,           kGlobal,  kPhysical, kCheckpoint, kNo},
};
// clang-format on

}  // namespace

void RunState::set_last_rebalance(const RebalanceStats& st) {
  last_rebalance_imbalance_before = st.imbalance_before;
  last_rebalance_imbalance_after = st.imbalance_after;
  last_rebalance_moved = st.moved;
  last_rebalance_seconds = st.seconds;
}

std::string RunStateField::attribute() const {
  std::string a = name;
  std::replace(a.begin(), a.end(), '.', '_');
  return a;
}

std::span<const RunStateField> run_state_fields() { return kFields; }

std::variant<double, std::uint64_t> get(const RunState& s, const RunStateField& f) {
  return std::visit(
      [&](auto m) -> std::variant<double, std::uint64_t> {
        using T = std::remove_cvref_t<decltype(s.*m)>;
        if constexpr (std::is_same_v<T, bool>)
          return std::uint64_t{s.*m ? 1u : 0u};
        else
          return s.*m;
      },
      f.member);
}

void set(RunState& s, const RunStateField& f, std::variant<double, std::uint64_t> v) {
  std::visit(
      [&](auto m) {
        using T = std::remove_cvref_t<decltype(s.*m)>;
        if constexpr (std::is_same_v<T, bool>)
          s.*m = std::get<std::uint64_t>(v) != 0;
        else
          s.*m = std::get<T>(v);
      },
      f.member);
}

template <int Dim>
RunState run_totals(const RunState& local, const PhaseTimes& times, const Decomposition<Dim>& decomp) {
  RunState t = local;
  for (const RunStateField& f : kFields) {
    if (f.scope == S::kRankSum) {
      std::visit(
          [&](auto m) {
            using T = std::remove_cvref_t<decltype(t.*m)>;
            if constexpr (std::is_same_v<T, double>)
              decomp.sum(std::span<double>(&(t.*m), 1));
            else if constexpr (std::is_same_v<T, std::uint64_t>)
              t.*m = decomp.sum(t.*m);
            else
              throw std::logic_error(std::string("run_totals: ") + f.name + ": a flag cannot be summed");
          },
          f.member);
    }
    if (f.phase != nullptr) t.*std::get<double RunState::*>(f.member) += decomp.max(times.*f.phase);
  }
  return t;
}

std::vector<io::CheckpointScalar> checkpoint_scalars(const RunState& totals) {
  std::vector<io::CheckpointScalar> out;
  for (const RunStateField& f : kFields)
    if (f.checkpoint) out.push_back({f.attribute(), get(totals, f), {}});
  return out;
}

std::vector<io::CheckpointScalar> checkpoint_request() {
  std::vector<io::CheckpointScalar> out;
  for (const RunStateField& f : kFields)
    if (f.checkpoint)
      out.push_back({f.attribute(), get(RunState{}, f), f.format3_name != nullptr ? f.format3_name : ""});
  return out;
}

void restore_from(RunState& s, const std::vector<io::CheckpointScalar>& scalars, bool root) {
  std::size_t k = 0;
  for (const RunStateField& f : kFields) {
    if (!f.checkpoint) continue;
    if (k >= scalars.size() || scalars[k].name != f.attribute())
      throw std::logic_error(std::string("restore_from: expected the scalar ") + f.attribute() +
                             " at position " + std::to_string(k));
    std::variant<double, std::uint64_t> v = scalars[k++].value;
    if (f.scope == S::kRankSum && !root)
      v = std::visit([](auto x) -> decltype(v) { return decltype(x){0}; }, v);
    set(s, f, v);
  }
}

template RunState run_totals<2>(const RunState&, const PhaseTimes&, const Decomposition<2>&);
template RunState run_totals<3>(const RunState&, const PhaseTimes&, const Decomposition<3>&);

}  // namespace sph::app
