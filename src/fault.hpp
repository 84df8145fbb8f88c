// Fault injection for tests (docs/user-guide.md, "Environment variables"): the
// environment variable SPLITSPH_FAULT holds a comma-separated list of
//   nan:STEP:RANK    before step STEP (steps count from 1), rank RANK sets
//                    the velocity of its first owned particle to NaN: the
//                    blow-up check then stops the run (exit code 4);
//   io:RANK[:NAME]   the next HDF5 dataset write on RANK (of MPI_COMM_WORLD)
//                    into a file whose path contains NAME (any file when
//                    NAME is omitted) fails: exit code 5.
// Unset or empty: no fault. Anything else is a ConfigError.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "src/config.hpp"

namespace sph {

inline constexpr const char* kFaultVariable = "SPLITSPH_FAULT";

struct FaultSpec {
  bool nan = false;
  std::uint64_t nan_step = 0;
  int nan_rank = -1;
  bool io = false;
  int io_rank = -1;
  std::string io_file;  ///< substring of the file path; empty = any
};

/// Parses a SPLITSPH_FAULT value; throws ConfigError naming it.
inline FaultSpec parse_fault(const std::string& text) {
  FaultSpec f;
  const auto bad = [&](const std::string& item) {
    return ConfigError(std::string(kFaultVariable) + "=" + text + ": '" + item +
                       "' is not nan:STEP:RANK or io:RANK[:NAME]");
  };
  const auto number = [&](const std::string& s, const std::string& item) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) throw bad(item);
    return std::stoull(s);
  };
  std::stringstream list(text);
  std::string item;
  while (std::getline(list, item, ',')) {
    if (item.empty()) continue;
    std::stringstream parts(item);
    std::string kind, a, b;
    std::getline(parts, kind, ':');
    std::getline(parts, a, ':');
    std::getline(parts, b);
    if (kind == "nan") {
      f.nan = true;
      f.nan_step = number(a, item);
      f.nan_rank = static_cast<int>(number(b, item));
      if (f.nan_step == 0) throw bad(item);
    } else if (kind == "io") {
      f.io = true;
      f.io_rank = static_cast<int>(number(a, item));
      f.io_file = b;
    } else {
      throw bad(item);
    }
  }
  return f;
}

/// The process's fault specification, parsed once from the environment.
inline const FaultSpec& fault_spec() {
  static const FaultSpec f = [] {
    const char* t = std::getenv(kFaultVariable);
    return t == nullptr ? FaultSpec{} : parse_fault(t);
  }();
  return f;
}

}  // namespace sph
