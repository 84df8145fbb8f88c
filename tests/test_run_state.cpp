// app/run_state: the one member list of the run's state. Its names are
// unique and spell one attribute each; every member goes through the
// checkpoint's scalars and back to the bit (the ranks' parts of a sum on
// rank 0); format_version 3's names are exactly the attributes that version
// wrote; the restart tests leave out exactly the members that are not
// physical; run.json (app/outputs) keeps every key it has ever had, with the
// state's values. Run under mpirun with 1 and 2 ranks (main: mpi_main.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "app/outputs.hpp"
#include "app/run_state.hpp"
#include "mpi/comm.hpp"
#include "src/config.hpp"
#include "tests/id_fields.hpp"

namespace {

namespace fs = std::filesystem;
using sph::app::RunState;
using sph::app::RunStateField;
using Scope = RunStateField::Scope;
using Basis = RunStateField::Basis;

/// A state whose every member has its own value (k-th member: 1000 + k, a
/// double's with a fraction; flags true).
RunState distinct_state() {
  RunState s;
  std::uint64_t k = 0;
  for (const RunStateField& f : sph::app::run_state_fields()) {
    ++k;
    if (std::holds_alternative<double>(sph::app::get(s, f)))
      sph::app::set(s, f, 1000.0 + static_cast<double>(k) + 1.0 / 3);
    else
      sph::app::set(s, f, std::uint64_t{1000} + k);
  }
  return s;
}

bool same_value(const RunState& a, const RunState& b, const RunStateField& f) {
  const auto x = sph::app::get(a, f), y = sph::app::get(b, f);
  return x.index() == y.index() &&
         std::visit([&](auto v) { return sph::testing::same_bits(v, std::get<decltype(v)>(y)); }, x);
}

TEST(RunState, NamesAreUniqueAndSpellOneAttributeEach) {
  std::set<std::string> names, attributes;
  // The checkpoint layout's own attributes (io/checkpoint.hpp).
  const std::set<std::string> layout = {"format",        "format_version", "code_version",
                                        "case_name",     "parameters",     "dimension",
                                        "ranks_written", "particles",      "attribute_checksums"};
  for (const RunStateField& f : sph::app::run_state_fields()) {
    EXPECT_TRUE(names.insert(f.name).second) << f.name;
    EXPECT_TRUE(attributes.insert(f.attribute()).second) << f.name << " -> " << f.attribute();
    EXPECT_FALSE(layout.count(f.attribute())) << f.name;
    EXPECT_TRUE(std::regex_match(std::string(f.name), std::regex("[a-z][a-z0-9_]*(\\.[a-z][a-z0-9_]*)?")))
        << f.name;
    EXPECT_TRUE(f.checkpoint || f.summary) << f.name << " is neither checkpointed nor reported";
    if (f.phase != nullptr) {
      EXPECT_EQ(f.basis, Basis::kWallClock) << f.name;
      EXPECT_TRUE(std::holds_alternative<double RunState::*>(f.member)) << f.name;
    }
    if (f.scope == Scope::kRankSum) {
      EXPECT_FALSE(std::holds_alternative<bool RunState::*>(f.member))
          << f.name << ": a flag cannot be summed";
    }
  }
  // Members of one run.json object follow each other (outputs writes them
  // as one object).
  std::vector<std::string> groups;
  for (const RunStateField& f : sph::app::run_state_fields()) {
    const std::string n = f.name;
    if (!f.summary || n.find('.') == std::string::npos) continue;
    const std::string g = n.substr(0, n.find('.'));
    if (groups.empty() || groups.back() != g) {
      EXPECT_EQ(std::count(groups.begin(), groups.end(), g), 0) << "the members of " << g << " are apart";
      groups.push_back(g);
    }
  }
}

TEST(RunState, EveryCheckpointedMemberRoundTripsToTheBit) {
  const RunState s = distinct_state();
  const auto scalars = sph::app::checkpoint_scalars(s);
  const auto request = sph::app::checkpoint_request();
  ASSERT_EQ(scalars.size(), request.size());
  for (std::size_t k = 0; k < scalars.size(); ++k) {
    EXPECT_EQ(scalars[k].name, request[k].name);
    EXPECT_EQ(scalars[k].value.index(), request[k].value.index()) << scalars[k].name;
  }
  RunState before;  // what a restoring run holds: defaults, and a count of its own
  before.particles = 77;
  for (const bool root : {true, false}) {
    RunState back = before;
    sph::app::restore_from(back, scalars, root);
    for (const RunStateField& f : sph::app::run_state_fields()) {
      if (!f.checkpoint) {
        EXPECT_TRUE(same_value(back, before, f)) << f.name << ": not checkpointed, so untouched";
        continue;
      }
      if (f.scope == Scope::kRankSum && !root) {
        EXPECT_TRUE(same_value(back, RunState{}, f)) << f.name << ": another rank's part is 0";
        continue;
      }
      EXPECT_TRUE(same_value(back, s, f)) << f.name << (root ? " (rank 0)" : " (other ranks)");
    }
  }
}

TEST(RunState, Format3NamesAreTheAttributesFormat3Wrote) {
  // The scalar attributes of a format_version 3 checkpoint (splitsph 0.1.0 up
  // to this change), every one of them.
  const std::set<std::string> format3 = {"time",
                                         "dt",
                                         "particle_steps",
                                         "next_snapshot",
                                         "last_snapshot_time",
                                         "next_checkpoint",
                                         "refine_seconds",
                                         "rebalance_seconds",
                                         "mass_left",
                                         "last_rebalance_imbalance_before",
                                         "last_rebalance_imbalance_after",
                                         "last_rebalance_seconds",
                                         "merge_seconds",
                                         "merge_energy_change",
                                         "merge_angular_momentum_change",
                                         "merge_energy_change_wave_max",
                                         "merge_angular_momentum_change_wave_max",
                                         "step",
                                         "wall_crossings",
                                         "snapshot_index",
                                         "checkpoint_index",
                                         "particles_split",
                                         "rebalances",
                                         "particles_moved",
                                         "waves",
                                         "splits_refused_near_wall",
                                         "rebalance_pending",
                                         "particles_left",
                                         "last_rebalance_moved",
                                         "particles_merged",
                                         "merge_waves",
                                         "merges_by_adoption",
                                         "next_origin"};
  std::set<std::string> read;
  for (const auto& sc : sph::app::checkpoint_request())
    read.insert(sc.format3_name.empty() ? sc.name : sc.format3_name);
  EXPECT_EQ(read, format3);
}

/// The words of `set(NAME a b c ...)` in a CMake file.
std::set<std::string> cmake_list(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::size_t at = s.find("set(" + name);
  if (at == std::string::npos) return {};
  std::istringstream words(s.substr(at + 4 + name.size(), s.find(')', at) - at - 4 - name.size()));
  std::set<std::string> out;
  for (std::string w; words >> w;) out.insert(w);
  return out;
}

TEST(RunState, RestartTestsIgnoreExactlyTheMembersThatAreNotPhysical) {
  // The layout's, not the state's: the rank count, and the attributes'
  // checksums, which cover it.
  std::set<std::string> want = {"ranks_written", "attribute_checksums"};
  for (const RunStateField& f : sph::app::run_state_fields())
    if (f.checkpoint && f.basis != Basis::kPhysical) want.insert(f.attribute());
  EXPECT_EQ(cmake_list(SPLITSPH_SOURCE_DIR "/tests/restart_fixtures.cmake", "SPLITSPH_RESTART_IGNORED_ATTRS"),
            want);
}

TEST(RunSummary, RunJsonKeepsEveryKeyWithTheStatesValues) {
  const sph::mpi::Comm comm;
  const sph::CaseConfig cfg = sph::load_case(SPLITSPH_SOURCE_DIR "/cases/dambreak.yaml", {});
  std::string dir;
  if (comm.root()) {
    std::string tmpl = (fs::temp_directory_path() / "splitsph_test_run_state_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir = tmpl;
  }
  dir = comm.broadcast(dir);
  sph::app::Outputs<2> out(comm, cfg, dir, true, 1);
  sph::app::RunSummary s;
  s.totals = distinct_state();
  s.totals.mass_left = 0.1 + 0.2;
  s.wall = 2;
  s.phases.refine = 0.5;
  out.summary(s);
  comm.barrier();
  if (!comm.root()) return;
  std::ifstream in(dir + "/run.json");
  std::stringstream text;
  text << in.rdbuf();
  const std::string j = text.str();
  fs::remove_all(dir);
  // Every key run.json had before the state had one list (scripts rely on
  // them: never rename one), at the top level and in its objects.
  for (const char* key : {"case",
                          "case_file",
                          "ranks",
                          "threads",
                          "steps",
                          "simulated_time",
                          "wall_seconds",
                          "particle_steps",
                          "particle_steps_per_second",
                          "final_particles",
                          "particles_split",
                          "splits_refused_near_wall",
                          "refinement_waves",
                          "particles_merged",
                          "merge_waves",
                          "merges_across_ranks",
                          "merges_by_adoption",
                          "merge_seconds",
                          "merge_energy_change",
                          "merge_energy_change_wave_max",
                          "merge_angular_momentum_change",
                          "merge_angular_momentum_change_wave_max",
                          "rebalances",
                          "particles_moved_by_rebalance",
                          "last_rebalance",
                          "refine_seconds",
                          "refine_fraction_of_wall",
                          "rebalance_seconds",
                          "imbalance",
                          "wall_crossings",
                          "particles_left",
                          "mass_left",
                          "max_rss_bytes_per_rank",
                          "phase_seconds",
                          "versions",
                          "parameters"})
    EXPECT_NE(j.find("\n  \"" + std::string(key) + "\": "), std::string::npos) << key << " in\n" << j;
  for (const char* key : {"\"last_rebalance\": {\"imbalance_before\": ", "\"imbalance_after\": ",
                          "\"moved\": ", "\"seconds\": ", "\"phase_seconds\": {\"neighbour_search\": ",
                          "\"pair_loops\": ", "\"integration\": ", "\"halo_and_ghosts\": ", "\"migration\": ",
                          "\"rebalance\": ", "\"refine\": ", "\"output\": ", "\"probes\": ", "\"merge\": ",
                          "\"versions\": {\"splitsph\": ", "\"hdf5\": ", "\"mpi\": ", "\"eigen\": "})
    EXPECT_NE(j.find(key), std::string::npos) << key;
  // The values: the state's, as 17 digits; the derived ones from them.
  EXPECT_NE(j.find("\"mass_left\": 0.30000000000000004,"), std::string::npos);
  EXPECT_NE(j.find("\"refinement_waves\": " + std::to_string(s.totals.refinement_waves) + ","),
            std::string::npos);
  EXPECT_NE(j.find("\"case\": \"" + cfg.name + "\","), std::string::npos);
  EXPECT_NE(j.find("\"refine_fraction_of_wall\": 0.25,"), std::string::npos);
  std::ostringstream rate;
  rate.precision(17);
  rate << "\"particle_steps_per_second\": " << s.totals.particle_steps / 2 << ",";
  EXPECT_NE(j.find(rate.str()), std::string::npos) << rate.str();
  // Checkpoint-only members stay out of run.json.
  EXPECT_EQ(j.find("\"next_origin\""), std::string::npos);
  EXPECT_EQ(j.find("\"rebalance_pending\""), std::string::npos);
}

}  // namespace
