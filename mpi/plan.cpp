#include "mpi/plan.hpp"

#include <cstring>
#include <string>
#include <type_traits>

namespace sph::mpi {

template <int Dim>
std::size_t entry_bytes(unsigned uses) {
  std::size_t b = 0;
  ParticleSet<Dim> dummy;
  dummy.for_each_field([&](const FieldInfo& info, auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if (info.uses & uses) b += sizeof(T);
  });
  return b;
}
template std::size_t entry_bytes<2>(unsigned);
template std::size_t entry_bytes<3>(unsigned);

namespace {

/// Field-major packing of entries idx (with shifts added to positions).
template <int Dim>
void pack(const ParticleSet<Dim>& ps, const std::vector<std::uint32_t>& idx,
          const std::vector<Vec<Dim>>& shift, unsigned uses, std::vector<char>& buf) {
  buf.resize(idx.size() * entry_bytes<Dim>(uses));
  char* out = buf.data();
  ps.for_each_field([&](const FieldInfo& info, const auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if (!(info.uses & uses)) return;
    const bool is_pos = info.name == "position";
    for (std::size_t k = 0; k < idx.size(); ++k) {
      T v = f[idx[k]];
      if constexpr (std::is_same_v<T, Vec<Dim>>) {
        if (is_pos && !shift.empty()) v += shift[k];
      }
      std::memcpy(out, &v, sizeof(T));
      out += sizeof(T);
    }
  });
}

template <int Dim>
void unpack(ParticleSet<Dim>& ps, const char* in, std::size_t n, std::size_t dst, unsigned uses) {
  ps.for_each_field([&](const FieldInfo& info, auto& f) {
    using T = typename std::decay_t<decltype(f)>::value_type;
    if (!(info.uses & uses)) return;
    for (std::size_t k = 0; k < n; ++k) {
      std::memcpy(static_cast<void*>(&f[dst + k]), in, sizeof(T));
      in += sizeof(T);
    }
  });
}

}  // namespace

template <int Dim>
void execute(const Comm& comm, CommPlan<Dim>& plan, ParticleSet<Dim>& ps, unsigned uses,
             std::size_t dst_begin, bool exchange_counts, int tag) {
  const std::size_t P = plan.peers.size();
  thread_local std::vector<MPI_Request> req;  // grows when messages are split
  req.clear();
  if (exchange_counts) {
    plan.recv_count.assign(P, 0);
    std::vector<std::uint64_t>& scount = plan.send_count;
    scount.resize(P);
    for (std::size_t p = 0; p < P; ++p) scount[p] = plan.send_index[p].size();
    for (std::size_t p = 0; p < P; ++p) {
      req.emplace_back();
      MPI_Irecv(&plan.recv_count[p], 1, MPI_UINT64_T, plan.peers[p], tag, comm.raw(), &req.back());
    }
    for (std::size_t p = 0; p < P; ++p) {
      req.emplace_back();
      MPI_Isend(&scount[p], 1, MPI_UINT64_T, plan.peers[p], tag, comm.raw(), &req.back());
    }
    MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);
    req.clear();
  }
  const std::size_t eb = entry_bytes<Dim>(uses);
  // A peer's message goes in pieces of at most max_message_bytes() (MPI
  // counts are int): same source, tag and communicator, so MPI's
  // non-overtaking rule delivers the pieces in order.
  const std::size_t piece = max_message_bytes();
  auto& sbuf = plan.sbuf;
  auto& rbuf = plan.rbuf;
  sbuf.resize(P);
  rbuf.resize(P);
  for (std::size_t p = 0; p < P; ++p) {
    rbuf[p].resize(plan.recv_count[p] * eb);
    for_each_piece(rbuf[p].size(), piece, [&](std::size_t at, std::size_t n) {
      req.emplace_back();
      MPI_Irecv(rbuf[p].data() + at, static_cast<int>(n), MPI_BYTE, plan.peers[p], tag + 1, comm.raw(),
                &req.back());
    });
  }
  for (std::size_t p = 0; p < P; ++p) {
    if (plan.send_index[p].empty()) continue;
    pack(ps, plan.send_index[p], plan.send_shift[p], uses, sbuf[p]);
    for_each_piece(sbuf[p].size(), piece, [&](std::size_t at, std::size_t n) {
      req.emplace_back();
      MPI_Isend(sbuf[p].data() + at, static_cast<int>(n), MPI_BYTE, plan.peers[p], tag + 1, comm.raw(),
                &req.back());
    });
  }
  std::vector<char>& self = plan.self_buf;
  pack(ps, plan.self_index, plan.self_shift, uses, self);
  MPI_Waitall(static_cast<int>(req.size()), req.data(), MPI_STATUSES_IGNORE);

  std::size_t total = plan.self_index.size();
  for (std::size_t p = 0; p < P; ++p) total += plan.recv_count[p];
  if (ps.size() < dst_begin + total) ps.resize(dst_begin + total);
  std::size_t at = dst_begin;
  for (std::size_t p = 0; p < P; ++p) {
    unpack(ps, rbuf[p].data(), plan.recv_count[p], at, uses);
    at += plan.recv_count[p];
  }
  unpack(ps, self.data(), plan.self_index.size(), at, uses);
  plan.received = total;
}

template void execute<2>(const Comm&, CommPlan<2>&, ParticleSet<2>&, unsigned, std::size_t, bool, int);
template void execute<3>(const Comm&, CommPlan<3>&, ParticleSet<3>&, unsigned, std::size_t, bool, int);

}  // namespace sph::mpi
