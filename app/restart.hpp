// Where a restart reads its state from: the checkpoint that --restart names,
// or, with "latest", the newest checkpoint of the output folder that passes
// its checks, falling back past the ones refused and saying so on stderr
// (docs/hpc.md, "Checkpoints and restart"). The checks: io::read_checkpoint's
// (the checksums, the layout, the case), then the state's
// (src/state_check.hpp), each agreed on every rank.
#pragma once

#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"
#include "src/state_check.hpp"

namespace sph::app {

/// The checkpoint a restart continues from and what it holds besides the
/// particles.
struct RestartSource {
  std::string path;
  io::CheckpointState state;
};

/// Collective. Reads the checkpoint `which` (a file, or "latest": the
/// checkpoint_NNNNNN.h5 of `dir`, newest first, until one passes) into the
/// owned entries of `ps` (even slabs, in the file's order), and checks the
/// state against `bounds`. A checkpoint without checksums (an older format)
/// is read with a warning. With "latest", each refused checkpoint is named
/// on stderr with the reason, and so is the one used. Throws ConfigError
/// (exit 2), the same on every rank: a named file's problem, or for
/// "latest" the list of the refused files and why (or that there is none).
template <int Dim>
RestartSource read_restart(const mpi::Comm& comm, const std::string& which, const std::string& dir,
                           const std::string& case_name, const StateBounds<Dim>& bounds, ParticleSet<Dim>& ps,
                           const std::vector<io::CheckpointScalar>& request);

/// Collective. The first unphysical particle of the file's rows held in
/// `ps` (even slabs as read: rank order is row order), or two particles with
/// one id within a rank's slab, as a message naming `path`, the particle's id,
/// its row, the field and the value; "" when the state is sound. The same on
/// every rank.
template <int Dim>
std::string unphysical_state(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& ps,
                             const StateBounds<Dim>& bounds);

}  // namespace sph::app
