// Exit codes of `splitsph run` (docs/user-guide.md, "Exit codes and failures").
#pragma once

namespace sph::app {

/// A failure every rank sees alike (bad input, a blow-up, an agreed I/O
/// error) returns the code on every rank; a failure of one rank alone (its
/// write failed) prints its message from that rank and aborts the job with
/// the code (MPI_Abort; mpirun exits with it).
enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,      ///< an unexpected error (a bug, out of memory)
  kExitBadInput = 2,      ///< case file, --set, SPLITSPH_FAULT, checkpoint given, too big for the machine
  kExitCheckpointed = 3,  ///< stopped early (signal, STOP file) after writing a checkpoint
  kExitBlowUp = 4,        ///< non-finite or out-of-range state; snapshots/blowup_NNNNNN.h5 written
  kExitIo = 5,            ///< an output could not be written
};

}  // namespace sph::app
