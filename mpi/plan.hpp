// One communication plan for every particle movement: who sends which local
// indices to whom (with a position shift for periodic images). Halo exchange
// (copies, refreshed each evaluation) and migration (moves) are two uses of
// the same plan and the same pack/unpack code (after Cabana's Halo and
// Distributor over CommunicationPlan).
#pragma once

#include <cstdint>
#include <vector>

#include "mpi/comm.hpp"
#include "src/particles.hpp"

namespace sph::mpi {

template <int Dim>
struct CommPlan {
  using V = Vec<Dim>;
  std::vector<int> peers;                              ///< ranks exchanged with (symmetric)
  std::vector<std::vector<std::uint32_t>> send_index;  ///< per peer: local indices to send
  std::vector<std::vector<V>> send_shift;              ///< per peer: position shifts (empty = none)
  std::vector<std::uint32_t> self_index;               ///< copies to this rank itself
  std::vector<V> self_shift;
  // Filled by execute():
  std::vector<std::uint64_t> recv_count;  ///< per peer
  std::size_t received = 0;               ///< total entries appended (peers + self)

  // execute()'s buffers, kept with the plan so that a plan reused every
  // step (the halo's) allocates nothing once they have grown.
  std::vector<std::uint64_t> send_count;
  std::vector<std::vector<char>> sbuf, rbuf;
  std::vector<char> self_buf;

  /// A new plan for `new_peers`; the capacity of the per-peer lists and of
  /// the buffers is kept when the peers are the same.
  void reset(const std::vector<int>& new_peers) {
    if (new_peers != peers) {
      peers = new_peers;
      send_index.assign(peers.size(), {});
      send_shift.assign(peers.size(), {});
    }
    for (auto& v : send_index) v.clear();
    for (auto& v : send_shift) v.clear();
    self_index.clear();
    self_shift.clear();
    recv_count.assign(peers.size(), 0);
    received = 0;
  }
};

/// Bytes per entry of the fields selected by `uses` in a message (every
/// active field of a default ParticleSet).
template <int Dim>
std::size_t entry_bytes(unsigned uses);

/// Sends the fields with `uses` of the planned entries of `ps` and writes the
/// received ones at [dst_begin, dst_begin + received) of `ps` (resizing it to
/// dst_begin + received when `append`), in peer order, then self copies.
/// When `exchange_counts` is false the counts of the previous execution are
/// reused (halo refresh).
template <int Dim>
void execute(const Comm& comm, CommPlan<Dim>& plan, ParticleSet<Dim>& ps, unsigned uses,
             std::size_t dst_begin, bool exchange_counts, int tag);

}  // namespace sph::mpi
