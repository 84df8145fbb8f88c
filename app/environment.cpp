#include "app/environment.hpp"

#include <mpi.h>
#include <omp.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>

#include "app/exit_codes.hpp"
#include "src/scene.hpp"

namespace sph::app {

namespace {

/// Set by SIGTERM / SIGUSR1: the run checkpoints at the end of the current
/// step and stops.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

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
               "--cpu-bind=cores (docs/hpc.md, \"Threads and binding\")\n",
               static_cast<unsigned long long>(affected), comm.size(), threads, fewest, threads, threads,
               threads);
}

}  // namespace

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

void set_threads(const mpi::Comm& comm, int threads) {
  omp_set_num_threads(std::max(1, threads));
  warn_if_threads_share_cores(comm, std::max(1, threads));
}

double max_rss_bytes() {
  struct rusage ru {};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) * 1024.0;
}

void abort_on_local_io_failure(const io::Error& e) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::fprintf(stderr, "splitsph: rank %d: I/O error: %s\n", rank, e.what());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, kExitIo);
  std::abort();
}

StopRequest::StopRequest(std::string stop_file) : stop_file_(std::move(stop_file)) {
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGUSR1, on_stop_signal);
}

bool StopRequest::requested(const mpi::Comm& comm) const {
  // Signals arrive on any rank; the stop file is looked at by rank 0 (stat(2)
  // on a path made once: no allocation per step). All ranks agree, in one
  // reduction per step.
  bool stop = g_stop_signal != 0;
  struct stat st {};
  if (comm.root() && !stop_file_.empty() && ::stat(stop_file_.c_str(), &st) == 0) stop = true;
  return comm.any(stop);
}

const char* StopRequest::cause() const { return g_stop_signal ? "a signal" : "the stop file"; }

void StopRequest::clear(const mpi::Comm& comm) const {
  if (comm.root() && !stop_file_.empty()) std::filesystem::remove(stop_file_);
}

}  // namespace sph::app
