#include "app/restart.hpp"

#include <cstdio>
#include <sstream>

#include "src/config.hpp"

namespace sph::app {

namespace {

/// Rank 0's list on every rank.
std::vector<std::string> broadcast_list(const mpi::Comm& comm, const std::vector<std::string>& list) {
  std::string joined;
  for (const std::string& s : list) joined += s + '\n';
  joined = comm.broadcast(joined);
  std::vector<std::string> r;
  for (std::size_t at = 0; at < joined.size();) {
    const std::size_t end = joined.find('\n', at);
    r.push_back(joined.substr(at, end - at));
    at = end + 1;
  }
  return r;
}

template <int Dim>
std::string describe(const std::string& path, const ParticleSet<Dim>& ps, const Unphysical& bad,
                     std::uint64_t row) {
  std::ostringstream s;
  s.precision(9);
  s << "checkpoint '" << path << "': unphysical state: particle " << ps.id[bad.index] << " (row " << row
    << " of the file) has " << bad.field;
  if (bad.component >= 0)
    s << "_"
      << "xyz"[bad.component];
  s << " = " << bad.value << ", which " << bad.reason;
  return s.str();
}

}  // namespace

template <int Dim>
std::string unphysical_state(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& ps,
                             const StateBounds<Dim>& bounds) {
  const std::uint64_t row0 =
      comm.exscan(static_cast<std::uint64_t>(ps.n_owned));  // even slabs: rows in rank order
  std::string msg;
  if (const auto bad = find_unphysical(ps, bounds)) {
    msg = describe(path, ps, *bad, row0 + bad->index);
  } else if (const auto dup = find_duplicate_id(ps)) {
    msg = "checkpoint '" + path + "': unphysical state: the particles in rows " +
          std::to_string(row0 + dup->first) + " and " + std::to_string(row0 + dup->second) +
          " of the file have the same id " + std::to_string(ps.id[dup->first]);
  }
  // The lowest rank with a problem reports it: the first in the file's order.
  const int first = static_cast<int>(comm.min(static_cast<double>(msg.empty() ? comm.size() : comm.rank())));
  if (first >= comm.size()) return {};
  return comm.broadcast(msg, first);
}

template <int Dim>
RestartSource read_restart(const mpi::Comm& comm, const std::string& which, const std::string& dir,
                           const std::string& case_name, const StateBounds<Dim>& bounds, ParticleSet<Dim>& ps,
                           const std::vector<io::CheckpointScalar>& request) {
  const bool latest = which == "latest";
  // Rank 0 looks, every rank uses its answer.
  const std::vector<std::string> candidates =
      latest ? broadcast_list(comm, comm.root() ? io::checkpoint_files(dir) : std::vector<std::string>())
             : std::vector<std::string>{which};
  if (candidates.empty()) throw ConfigError(dir + ": --restart latest: no complete checkpoint there");
  std::vector<std::string> refused;
  for (const std::string& path : candidates) {
    RestartSource r{path, {}};
    std::string why;
    try {
      r.state = io::read_checkpoint<Dim>(comm, path, case_name, ps, request);
      if (comm.root() && !r.state.verified)
        std::fprintf(stderr,
                     "splitsph: warning: checkpoint '%s' is format_version %d, written before checkpoints "
                     "carried checksums: its data cannot be verified (its state is checked)\n",
                     path.c_str(), r.state.format_version);
      why = unphysical_state(comm, path, ps, bounds);
    } catch (const io::Error& e) {
      if (!e.agreed()) throw;  // one rank's own failure: not a verdict on the file
      why = e.what();          // read_checkpoint agrees on every failure: a bad checkpoint is bad input
    }
    if (why.empty()) {
      if (comm.root() && !refused.empty())
        std::fprintf(stderr,
                     "splitsph: warning: --restart latest: continuing from '%s', the newest checkpoint that "
                     "passes its checks (%zu newer refused)\n",
                     path.c_str(), refused.size());
      return r;
    }
    if (!latest) throw ConfigError(why);
    refused.push_back(why);
    if (comm.root()) std::fprintf(stderr, "splitsph: warning: --restart latest: refused: %s\n", why.c_str());
  }
  std::string list;
  for (const std::string& why : refused) list += "\n  " + why;
  throw ConfigError(dir + ": --restart latest: none of its " + std::to_string(refused.size()) +
                    " checkpoints passes its checks:" + list);
}

#define SPH_APP_INSTANTIATE(D)                                                                          \
  template RestartSource read_restart<D>(const mpi::Comm&, const std::string&, const std::string&,      \
                                         const std::string&, const StateBounds<D>&, ParticleSet<D>&,    \
                                         const std::vector<io::CheckpointScalar>&);                     \
  template std::string unphysical_state<D>(const mpi::Comm&, const std::string&, const ParticleSet<D>&, \
                                           const StateBounds<D>&);
SPH_APP_INSTANTIATE(2)
SPH_APP_INSTANTIATE(3)
#undef SPH_APP_INSTANTIATE

}  // namespace sph::app
