#include "app/outputs.hpp"

#include <hdf5.h>
#include <mpi.h>

#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "io/csv.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"
#include "src/version.hpp"

namespace sph::app {

namespace fs = std::filesystem;

namespace {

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

std::string numbered(const char* stem, std::uint64_t k) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%06llu.h5", stem, static_cast<unsigned long long>(k));
  return name;
}

std::string json_string(std::string_view s) {
  std::string r = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      r += '\\';
      r += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", static_cast<unsigned>(c));
      r += esc;
    } else {
      r += c;
    }
  }
  return r + "\"";
}

/// A number as run.json has always written it (17 significant digits).
template <class T>
std::string json_number(T x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

/// run.json's object: keys in the order added; a key "a.b" goes into the
/// object "a" (written on one line), which must be added in one run.
class JsonObject {
 public:
  void add(std::string_view key, std::string json) {
    const std::size_t dot = key.find('.');
    if (dot == std::string_view::npos) {
      items_.push_back({std::string(key), std::move(json), {}});
      return;
    }
    const std::string group(key.substr(0, dot));
    if (items_.empty() || items_.back().key != group || items_.back().members.empty()) {
      for (const Item& it : items_)
        if (it.key == group)
          throw std::logic_error("run.json: the members of '" + group + "' are not together");
      items_.push_back({group, {}, {}});
    }
    items_.back().members.emplace_back(std::string(key.substr(dot + 1)), std::move(json));
  }
  std::string text() const {
    std::string j = "{\n";
    for (std::size_t i = 0; i < items_.size(); ++i) {
      const Item& it = items_[i];
      j += "  " + json_string(it.key) + ": ";
      if (it.members.empty()) {
        j += it.json;
      } else {
        j += "{";
        for (std::size_t m = 0; m < it.members.size(); ++m)
          j += (m ? ", " : "") + json_string(it.members[m].first) + ": " + it.members[m].second;
        j += "}";
      }
      j += i + 1 < items_.size() ? ",\n" : "\n";
    }
    return j + "}\n";
  }

 private:
  struct Item {
    std::string key, json;
    std::vector<std::pair<std::string, std::string>> members;
  };
  std::vector<Item> items_;
};

}  // namespace

template <int Dim>
struct Outputs<Dim>::Files {
  std::unique_ptr<io::CsvWriter> csv[4];  ///< by CsvFile
  std::unique_ptr<io::XdmfWriter> xdmf;
};

template <int Dim>
Outputs<Dim>::Outputs(const mpi::Comm& comm, const CaseConfig& cfg, std::string dir, bool enabled,
                      int level_columns)
    : comm_(comm),
      cfg_(cfg),
      dir_(std::move(dir)),
      enabled_(enabled),
      level_columns_(level_columns),
      files_(std::make_unique<Files>()) {}

template <int Dim>
Outputs<Dim>::~Outputs() = default;

template <int Dim>
std::vector<std::string> Outputs<Dim>::diagnostics_columns() const {
  std::vector<std::string> cols{
      "step", "time", "dt", "particles", "mass", "kinetic_energy", "potential_energy"};
  // Momentum and angular momentum after the potential energy: 2D px, py, L
  // (its z component); 3D px, py, pz, Lx, Ly, Lz.
  cols.insert(cols.end(), {"momentum_x", "momentum_y"});
  if constexpr (Dim == 3)
    cols.insert(cols.end(), {"momentum_z", "angular_momentum_x", "angular_momentum_y", "angular_momentum_z"});
  else
    cols.push_back("angular_momentum");
  cols.insert(cols.end(),
              {"max_speed", "imbalance", "wall_crossings", "particles_split", "rebalances", "particles_moved",
               "particles_left", "mass_left", "particles_merged", "merge_energy_change"});
  for (int k = 0; k < level_columns_; ++k) cols.push_back("particles_level_" + std::to_string(k));
  return cols;
}

template <int Dim>
void Outputs<Dim>::open_files(bool append) {
  const auto mode = append ? io::CsvWriter::Mode::kAppend : io::CsvWriter::Mode::kTruncate;
  if (comm_.root()) {
    fs::create_directories(dir_);
    fs::create_directories(dir_ + "/probes");
    std::ofstream(dir_ + "/parameters.yaml")
        << "# splitsph " << version() << ": resolved parameters of " << cfg_.file << "\n"
        << YAML::Dump(cfg_.resolved) << "\n";
  }
  auto& csv = files_->csv;
  const auto at = [](CsvFile c) { return static_cast<std::size_t>(c); };
  csv[at(CsvFile::kDiagnostics)] =
      std::make_unique<io::CsvWriter>(comm_, dir_ + "/diagnostics.csv", diagnostics_columns(), mode);
  const auto& O = cfg_.output;
  if (O.surge_front)
    csv[at(CsvFile::kSurgeFront)] = std::make_unique<io::CsvWriter>(
        comm_, dir_ + "/probes/surge_front.csv",
        std::vector<std::string>{"time", "t_sqrt_g_over_H0", "Z", "Z_over_Z0"}, mode, 100);
  if (!O.water_height.empty()) {
    std::vector<std::string> cols{"time"};
    for (const auto& at_x : O.water_height) {
      std::ostringstream s;
      s << "H_at_x=" << at_x[0];
      if constexpr (Dim == 3) s << "_y=" << at_x[1];
      cols.push_back(s.str());
    }
    csv[at(CsvFile::kWaterHeight)] =
        std::make_unique<io::CsvWriter>(comm_, dir_ + "/probes/water_height.csv", cols, mode, 100);
  }
  if (!O.points.empty()) {
    std::vector<std::string> cols{"time"};
    const char* axes[] = {"vx", "vy", "vz"};
    for (const auto& pr : O.points) {
      cols.push_back(pr.name + "_p");
      for (int d = 0; d < Dim; ++d) cols.push_back(pr.name + "_" + axes[d]);
      cols.push_back(pr.name + "_n");
    }
    csv[at(CsvFile::kPoints)] =
        std::make_unique<io::CsvWriter>(comm_, dir_ + "/probes/points.csv", cols, mode, 100);
  }
  if (O.snapshot_every > 0 && comm_.root())
    files_->xdmf = std::make_unique<io::XdmfWriter>(dir_ + "/snapshots.xdmf");
}

template <int Dim>
void Outputs<Dim>::open() {
  if (enabled_) open_files(false);
}

template <int Dim>
void Outputs<Dim>::reopen(std::uint64_t step, double time, std::uint64_t snapshots) {
  if (!enabled_) return;
  if (comm_.root()) {
    truncate_csv_after(dir_ + "/diagnostics.csv", static_cast<double>(step));
    truncate_csv_after(dir_ + "/probes/surge_front.csv", time);
    truncate_csv_after(dir_ + "/probes/water_height.csv", time);
    truncate_csv_after(dir_ + "/probes/points.csv", time);
  }
  comm_.barrier();
  open_files(true);
  // The XDMF index again lists the snapshots written before the checkpoint.
  if (cfg_.output.snapshot_every <= 0) return;
  for (std::uint64_t k = 0; k < snapshots; ++k) {
    const std::string name = "snapshots/" + numbered("snapshot", k);
    if (!fs::exists(dir_ + "/" + name)) continue;
    const auto f = io::File::open(comm_, dir_ + "/" + name);
    const double t = f.read_attribute<double>("time");
    const auto n = f.dataset_info("particles/id").shape.at(0);
    if (files_->xdmf) files_->xdmf->add(name, t, n, Dim);
  }
}

template <int Dim>
void Outputs<Dim>::row(CsvFile which, std::span<const double> values) {
  const auto& w = files_->csv[static_cast<std::size_t>(which)];
  if (w) w->row(values);
}

template <int Dim>
std::uint64_t Outputs<Dim>::snapshot(const ParticleSet<Dim>& ps, double time, std::uint64_t step,
                                     std::uint64_t index) {
  if (!enabled_) return 0;
  const std::string name = "snapshots/" + numbered("snapshot", index);
  const std::uint64_t n = io::write_snapshot<Dim>(comm_, dir_ + "/" + name, ps, time, step);
  if (files_->xdmf) files_->xdmf->add(name, time, n, Dim);
  return n;
}

template <int Dim>
std::string Outputs<Dim>::blowup_snapshot(const ParticleSet<Dim>& ps, double time, std::uint64_t step) {
  if (!enabled_) return {};
  const std::string path = dir_ + "/snapshots/" + numbered("blowup", step);
  io::write_snapshot<Dim>(comm_, path, ps, time, step);
  return path;
}

template <int Dim>
void Outputs<Dim>::checkpoint(const ParticleSet<Dim>& ps, std::uint64_t index,
                              const io::CheckpointState& st) {
  if (!enabled_) return;
  const std::string dir = dir_ + "/checkpoints";
  if (comm_.root()) fs::create_directories(dir);
  for (const auto& w : files_->csv)
    if (w) w->flush();
  io::write_checkpoint<Dim>(comm_, dir + "/" + io::checkpoint_name(index), ps, st);
  if (comm_.root()) io::prune_checkpoints(dir, cfg_.output.checkpoint_keep);
}

template <int Dim>
void Outputs<Dim>::summary(const RunSummary& s) const {
  if (!enabled_ || !comm_.root()) return;
  const PhaseTimes& ph = s.phases;
  const double wall = s.wall;
  JsonObject j;
  j.add("case", json_string(cfg_.name));
  j.add("case_file", json_string(cfg_.file));
  j.add("ranks", json_number(comm_.size()));
  j.add("threads", json_number(s.threads));
  for (const RunStateField& f : run_state_fields())
    if (f.summary) j.add(f.name, std::visit([](auto v) { return json_number(v); }, get(s.totals, f)));
  j.add("wall_seconds", json_number(wall));
  j.add("particle_steps_per_second", json_number(wall > 0 ? s.totals.particle_steps / wall : 0));
  j.add("refine_fraction_of_wall", json_number(wall > 0 ? ph.refine / wall : 0));
  j.add("max_rss_bytes_per_rank", json_number(s.max_rss));
  const std::pair<const char*, double> phases[] = {{"neighbour_search", ph.neighbour},
                                                   {"pair_loops", ph.pairs},
                                                   {"integration", ph.integration},
                                                   {"halo_and_ghosts", ph.halo},
                                                   {"migration", ph.migration},
                                                   {"rebalance", ph.rebalance},
                                                   {"refine", ph.refine},
                                                   {"output", ph.output},
                                                   {"probes", ph.probes},
                                                   {"merge", ph.merge}};
  for (const auto& [name, seconds] : phases)
    j.add(std::string("phase_seconds.") + name, json_number(seconds));
  j.add("versions.splitsph", json_string(version()));
  j.add("versions.hdf5", json_string(std::to_string(H5_VERS_MAJOR) + "." + std::to_string(H5_VERS_MINOR) +
                                     "." + std::to_string(H5_VERS_RELEASE)));
  j.add("versions.mpi", json_string(std::to_string(MPI_VERSION) + "." + std::to_string(MPI_SUBVERSION)));
  j.add("versions.eigen",
        json_string(std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                    std::to_string(EIGEN_MINOR_VERSION)));
  j.add("parameters", yaml_to_json(cfg_.resolved, 2));
  std::ofstream(dir_ + "/run.json") << j.text();
}

template class Outputs<2>;
template class Outputs<3>;

}  // namespace sph::app
