// CSV tables written by rank 0: diagnostics.csv, probes/*.csv.
#pragma once

#include <cstddef>
#include <cstdio>
#include <initializer_list>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mpi/comm.hpp"

namespace sph::io {

/// A CSV file with a header line and one line per row(), values as %.17g
/// (round-trips every double). Only rank 0 holds the file; on the other ranks
/// the object exists but writes nothing.
class CsvWriter {
 public:
  enum class Mode {
    kTruncate,  ///< start a new file
    kAppend,    ///< continue an existing file (a restart); its header must match
  };

  /// Collective: rank 0 opens `path` (creating parent folders) and writes the
  /// header; every rank throws io::Error if rank 0 cannot. Rows are flushed
  /// every `flush_every` rows (>= 1).
  CsvWriter(const mpi::Comm& comm, std::string path, std::vector<std::string> columns,
            Mode mode = Mode::kTruncate, std::size_t flush_every = 1);

  /// Any rank may call; rank 0 writes. Throws io::Error on every rank if the
  /// number of values differs from the number of columns, and on rank 0 if
  /// the write fails.
  void row(std::span<const double> values);
  void row(std::initializer_list<double> values) {
    row(std::span<const double>(values.begin(), values.size()));
  }
  void flush();

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::string path_;
  std::vector<std::string> columns_;
  std::size_t flush_every_ = 1;
  std::size_t unflushed_ = 0;
  std::unique_ptr<std::FILE, Closer> file_;  ///< null except on rank 0
};

}  // namespace sph::io
