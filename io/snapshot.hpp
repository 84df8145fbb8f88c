// Particle fields to and from HDF5, snapshots, and the XDMF index ParaView
// opens. Snapshots and checkpoints share write/read_particle_fields: which
// fields go into a file is the FieldUse mask, the field list is
// ParticleSet<Dim>::fields().
//
// Layout of a particle group: one global dataset per field, named as the
// field, rows in rank order (rank r's owned particles at the exscan offset):
// shape {N} for a scalar field, {N, Dim} for a vector field; element type
// uint64 (id), uint8 (level, kind), float64 otherwise.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "io/hdf5_file.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"

namespace sph::io {

/// Group of the particle datasets in snapshots (docs/user-guide.md, "Output files": /particles/...).
inline constexpr std::string_view kParticlesGroup = "particles";

/// One field's dataset: name, components (1 or Dim), element type.
struct FieldDataset {
  std::string name;
  int components = 1;
  ElementType type = ElementType::kFloat64;
  bool optional = false;  ///< kOptional: may be absent (reads as zeros)
};
/// The datasets write_particle_fields writes for `uses_mask`, in list order.
template <int Dim>
std::vector<FieldDataset> particle_datasets(unsigned uses_mask);

/// Collective. Writes the owned entries [0, n_owned) of every field with
/// (uses & uses_mask) != 0 as a dataset below `loc`.
template <int Dim>
void write_particle_fields(const Location& loc, const mpi::Comm& comm, const ParticleSet<Dim>& set,
                           unsigned uses_mask);

/// Collective. Reads rows [begin, end) of every field in `uses_mask` into the
/// owned entries of `set` (resized to end - begin, n_owned = end - begin,
/// n_halo = 0); fields outside the mask are set to zero. Throws io::Error if
/// a dataset is missing, has the wrong shape or type, the datasets disagree on
/// the row count, or any rank's range is outside it.
template <int Dim>
void read_particle_fields(const Location& loc, const mpi::Comm& comm, ParticleSet<Dim>& set,
                          unsigned uses_mask, std::uint64_t begin, std::uint64_t end);

/// Number of rows stored below `loc` for the first field in `uses_mask` (the
/// particle count, to split with even_slab before read_particle_fields).
template <int Dim>
std::uint64_t stored_particle_count(const Location& loc, unsigned uses_mask);

/// Collective. Writes a snapshot of the owned particles: root attributes
/// `time` [s], `step`, `dimension`, and the kSnapshot fields under
/// /particles/. Written to `path + ".tmp"` and renamed to `path` once closed;
/// creates missing parent folders. Returns the global particle count.
template <int Dim>
std::uint64_t write_snapshot(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& set,
                             double time, std::uint64_t step);

/// The XDMF 3 index of a snapshot series: a temporal collection of Polyvertex
/// grids, geometry from /particles/position, one attribute per other
/// snapshot dataset. ParaView's XDMF 3 readers make no vertex cells from a
/// Polyvertex topology without connectivity, so every grid takes rows [0, N)
/// of one shared index file 0, 1, 2, ... beside the .xdmf file
/// (`<stem>_vertex_index.h5`, grown by doubling), not a dataset per snapshot.
/// Use it on one rank (rank 0); MPI must be initialised (the index file is
/// written through MPI_COMM_SELF).
class XdmfWriter {
 public:
  struct Entry {
    std::string file;  ///< snapshot file, relative to the .xdmf file's folder
    double time = 0;   ///< [s]
    std::uint64_t particles = 0;
    int dim = 2;
  };

  /// `path`: the .xdmf file to (re)write, e.g. "out/case/snapshots.xdmf".
  explicit XdmfWriter(std::string path);

  /// Appends a snapshot and rewrites the file (temporary name, then rename),
  /// first growing the index file if the snapshot has more particles.
  void add(std::string file, double time, std::uint64_t particles, int dim);
  void write() const;
  /// The document write() writes.
  std::string xml() const;

  const std::vector<Entry>& entries() const { return entries_; }
  const std::string& path() const { return path_; }
  /// The vertex index file, as a path and relative to the .xdmf file's folder.
  const std::string& index_path() const { return index_path_; }
  const std::string& index_file() const { return index_file_; }

 private:
  void grow_index(std::uint64_t rows);
  std::string path_;
  std::string index_file_;
  std::string index_path_;
  std::uint64_t index_rows_ = 0;
  std::vector<Entry> entries_;
};

}  // namespace sph::io
