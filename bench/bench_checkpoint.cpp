// Checkpoint I/O bandwidth: write and read of a checkpoint of a
// ParticleSet<2> (1,000,000 particles by default, arbitrary values), median
// of the repeats, on however many ranks it is launched with; then dd to the
// same folder for comparison (rank 0, through std::system).
//   mpirun -np P bench_checkpoint [--particles N] [--repeat R] [--threads T] [--dir DIR] [--no-dd]
// Write: create + attributes + datasets + H5Fflush (MPI_File_sync, so the
// data is on disk) + close + rename, like `dd conv=fsync`. Read: the full
// read_checkpoint (rank 0's validation, collective open, even slabs), once
// from the page cache ("hot") and once after evicting the file from it with
// posix_fadvise(DONTNEED) ("cold", comparable with dd reading an evicted
// file). The reads refill an already allocated ParticleSet (after one
// untimed round). Both include the checksums (io/checksum.hpp): the write
// computes them, the read verifies them; "checksums" times that computation
// alone (every dataset's sum over this rank's particles, then the sum over
// the ranks), on --threads OpenMP threads per rank (default 1, as
// `splitsph run`). MB = 10^6 bytes of file. Not a test: never run by ctest.
#include <fcntl.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/checksum.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"

namespace {

namespace fs = std::filesystem;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Drops `path` from the page cache (its pages are clean after the fsync).
bool evict(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fdatasync(fd) == 0 && ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED) == 0;
  ::close(fd);
  return ok;
}

/// Wall seconds of f() on the slowest rank (barrier before, max after).
template <class F>
double timed(const sph::mpi::Comm& comm, F&& f) {
  comm.barrier();
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return comm.max(s);
}

/// Runs `cmd` and returns the last line of its output (dd's rate line).
std::string last_line(const std::string& cmd) {
  std::string out, line;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p) != nullptr) {
      line = buf;
      if (!line.empty() && line.back() == '\n') line.pop_back();
      if (!line.empty()) out = line;
    }
    ::pclose(p);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  sph::mpi::Environment env(argc, argv);
  sph::mpi::Comm comm;
  std::uint64_t n = 1'000'000;
  int repeat = 5;
  std::string dir = ".";
  bool dd = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--particles" && has_value)
      n = std::strtoull(argv[++i], nullptr, 10);
    else if (a == "--repeat" && has_value)
      repeat = std::max(1, std::atoi(argv[++i]));
    else if (a == "--threads" && has_value)
      omp_set_num_threads(std::max(1, std::atoi(argv[++i])));
    else if (a == "--dir" && has_value)
      dir = argv[++i];
    else if (a == "--no-dd")
      dd = false;
    else {
      if (comm.root())
        std::fprintf(
            stderr,
            "usage: bench_checkpoint [--particles N] [--repeat R] [--threads T] [--dir DIR] [--no-dd]\n");
      return 2;
    }
  }
  const std::string path = (fs::path(dir) / "bench_checkpoint.h5").string();

  // Arbitrary values: this rank's even share of ids 0..n-1.
  const auto p = static_cast<std::uint64_t>(comm.size()), r = static_cast<std::uint64_t>(comm.rank());
  const std::uint64_t first = r * (n / p) + std::min(r, n % p), count = n / p + (r < n % p ? 1 : 0);
  sph::ParticleSet<2> ps;
  ps.resize(count);
  ps.n_owned = count;
  for (std::size_t i = 0; i < count; ++i) {
    const double k = static_cast<double>(first + i);
    ps.id[i] = first + i;
    ps.x[i] = sph::Vec<2>(k * 1e-3, 0.5 + k * 1e-7);
    ps.v[i] = sph::Vec<2>(0.25 * k, -0.125 * k);
    ps.a[i] = sph::Vec<2>(1e-3 * k, -9.81);
    ps.rho[i] = 1000 + 1e-6 * k;
    ps.drho[i] = 1e-9 * k;
    ps.m[i] = 0.1;
    ps.h[i] = 0.013;
    ps.level[i] = static_cast<std::uint8_t>(i % 3);
    ps.kind[i] = 0;
  }
  sph::io::CheckpointState st;
  st.case_name = "bench";
  st.parameters = "case: bench\n";
  // A few scalars of a run's state (the run writes about 35).
  st.scalars = {{"simulated_time", 0.5, {}}, {"dt", 1e-5, {}}, {"steps", std::uint64_t{1000}, {}}};

  // One untimed round first: the reads then refill an allocated set (the
  // first touch of ~140 MB of fresh ParticleSet memory costs more than the
  // read itself here, and is not I/O).
  sph::ParticleSet<2> in;
  sph::io::write_checkpoint(comm, path, ps, st);
  (void)sph::io::read_checkpoint(comm, path, "bench", in, st.scalars);
  std::vector<double> write_s, hot_s, cold_s, sum_s;
  bool evicted = true;
  for (int rep = 0; rep < repeat; ++rep) {
    write_s.push_back(timed(comm, [&] { sph::io::write_checkpoint(comm, path, ps, st); }));
    hot_s.push_back(
        timed(comm, [&] { (void)sph::io::read_checkpoint(comm, path, "bench", in, st.scalars); }));
    if (comm.root()) evicted = evict(path) && evicted;
    cold_s.push_back(
        timed(comm, [&] { (void)sph::io::read_checkpoint(comm, path, "bench", in, st.scalars); }));
    if (comm.sum(static_cast<std::uint64_t>(in.n_owned)) != n)
      comm.abort("bench_checkpoint: wrong particle count read");
    sum_s.push_back(timed(comm, [&] {
      auto sums = sph::io::checksum::particle_checksums(ps, sph::kCheckpoint);
      std::vector<std::uint64_t> v;
      for (const auto& c : sums) v.push_back(c.value);
      sph::io::checksum::sum_over_ranks(comm, v);
    }));
  }
  const double mb = static_cast<double>(fs::file_size(path)) / 1e6;
  if (comm.root()) {
    std::printf("checkpoint %s: %llu particles (ParticleSet<2>), %.1f MB, %d rank(s), median of %d\n",
                path.c_str(), static_cast<unsigned long long>(n), mb, comm.size(), repeat);
    std::printf("  write           %8.1f MB/s  (%.3f s; min %.3f s, max %.3f s)\n", mb / median(write_s),
                median(write_s), *std::min_element(write_s.begin(), write_s.end()),
                *std::max_element(write_s.begin(), write_s.end()));
    std::printf("  read, hot cache %8.1f MB/s  (%.3f s)\n", mb / median(hot_s), median(hot_s));
    std::printf("  read, evicted   %8.1f MB/s  (%.3f s)%s\n", mb / median(cold_s), median(cold_s),
                evicted ? "" : "  [posix_fadvise failed: still cached]");
    std::printf("  checksums       %8.1f MB/s  (%.3f s, %d thread(s) per rank)\n", mb / median(sum_s),
                median(sum_s), omp_get_max_threads());
    const auto size_mib = static_cast<long long>(mb * 1e6 / (1 << 20)) + 1;
    const std::string dd_file = (fs::path(dir) / "bench_checkpoint.dd").string();
    const std::string dd_write =
        "dd if=/dev/zero of=" + dd_file + " bs=1M count=" + std::to_string(size_mib) + " conv=fsync 2>&1";
    const std::string dd_read = "dd if=" + dd_file + " of=/dev/null bs=1M 2>&1";
    std::printf("compare: %s\n         (evict it) && %s\n", dd_write.c_str(), dd_read.c_str());
    if (dd) {
      std::printf("  dd write        %s\n", last_line(dd_write).c_str());
      evict(dd_file);
      std::printf("  dd read evicted %s\n", last_line(dd_read).c_str());
      std::error_code ec;
      fs::remove(dd_file, ec);
    }
    std::error_code ec;
    fs::remove(path, ec);
  }
  comm.barrier();
  return 0;
}
