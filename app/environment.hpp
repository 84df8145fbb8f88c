// The process's surroundings, apart from the physics and the files: whether
// the case fits the memory, OpenMP threads and the cores they may use, the
// stop requests (SIGTERM / SIGUSR1 and the STOP file), the peak memory, and
// the handler for a rank's own I/O failure.
#pragma once

#include <string>

#include "io/hdf5_file.hpp"
#include "mpi/comm.hpp"
#include "src/config.hpp"

namespace sph::app {

/// Refuses (ConfigError, exit 2) a case whose estimated memory per rank
/// exceeds run.max_memory_per_rank or the node's MemAvailable divided among
/// its ranks, before anything big is allocated (the estimates read only the
/// parsed case: src/scene.hpp). Collective: the ranks agree on the smallest
/// memory available.
void check_memory(const mpi::Comm& comm, const CaseConfig& cfg);

/// Sets the OpenMP threads per rank; warns (rank 0, once) when a rank's
/// affinity mask has fewer cores than threads. Collective.
void set_threads(const mpi::Comm& comm, int threads);

/// Peak resident memory of this process [bytes] (getrusage).
double max_rss_bytes();

/// io::LocalFailureHandler: this rank's write failed while the others wait
/// in the collective call; prints the message from this rank and ends the
/// job with the I/O exit code (MPI_Abort).
[[noreturn]] void abort_on_local_io_failure(const io::Error& e);

/// A request to stop early: SIGTERM or SIGUSR1 (what schedulers send before
/// the wall-time limit) on any rank, or a file OUT/STOP that rank 0 sees.
class StopRequest {
 public:
  /// Installs the signal handlers. `stop_file`: empty for none.
  explicit StopRequest(std::string stop_file);
  /// Collective (one reduction): whether any rank has a request.
  bool requested(const mpi::Comm& comm) const;
  /// "a signal" or "the stop file", for the message after stopping.
  const char* cause() const;
  /// Rank 0: removes the stop file (after the checkpoint it asked for).
  void clear(const mpi::Comm& comm) const;

 private:
  std::string stop_file_;
};

}  // namespace sph::app
