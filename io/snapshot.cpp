#include "io/snapshot.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <system_error>
#include <type_traits>

namespace sph::io {

namespace {

/// What a field vector's element is stored as: Scalar values per particle.
template <class T>
struct FieldElement {
  using Scalar = T;
  static constexpr int components = 1;
};
template <int R, int Options, int MaxR>
struct FieldElement<Eigen::Matrix<double, R, 1, Options, MaxR, 1>> {
  using Scalar = double;
  static constexpr int components = R;
};

/// A field vector seen as its scalars, particle-major (Vec<Dim> is Dim
/// contiguous doubles without padding: checked below).
template <class T>
auto scalars(std::vector<T>& field) {
  using S = typename FieldElement<T>::Scalar;
  static_assert(sizeof(T) == sizeof(S) * FieldElement<T>::components);
  return std::span<S>(reinterpret_cast<S*>(field.data()), field.size() * FieldElement<T>::components);
}
template <class T>
auto scalars(const std::vector<T>& field) {
  using S = typename FieldElement<T>::Scalar;
  static_assert(sizeof(T) == sizeof(S) * FieldElement<T>::components);
  return std::span<const S>(reinterpret_cast<const S*>(field.data()),
                            field.size() * FieldElement<T>::components);
}

template <class T>
T zero() {
  if constexpr (std::is_arithmetic_v<T>)
    return T{0};
  else
    return T::Zero();
}

template <class T>
void check_components(const FieldInfo& info) {
  if (info.components != FieldElement<T>::components)
    throw Error("sph::io: field '" + std::string(info.name) + "' declares " +
                std::to_string(info.components) + " components, its element type has " +
                std::to_string(FieldElement<T>::components));
}

/// A field of an element type files do not hold (the float cost): it may
/// not be asked for by a snapshot or checkpoint use.
[[noreturn]] void no_file_type(const FieldInfo& info) {
  throw Error("sph::io: field '" + std::string(info.name) + "' has an element type files do not hold");
}

}  // namespace

template <int Dim>
std::vector<FieldDataset> particle_datasets(unsigned uses_mask) {
  std::vector<FieldDataset> r;
  ParticleSet<Dim> empty;
  ParticleSet<Dim>::visit(empty, [&]<class T>(const FieldInfo& info, const std::vector<T>&) {
    if ((info.uses & uses_mask) == 0) return;
    using S = typename FieldElement<T>::Scalar;
    if constexpr (!Element<S>)
      no_file_type(info);
    else
      r.push_back({std::string(info.name), FieldElement<T>::components, element_type_of<S>(),
                   (info.uses & kOptional) != 0});
  });
  return r;
}

template <int Dim>
void write_particle_fields(const Location& loc, const mpi::Comm& comm, const ParticleSet<Dim>& set,
                           unsigned uses_mask) {
  const Slab slab = exscan_slab(comm, set.n_owned);
  ParticleSet<Dim>::visit(set, [&]<class T>(const FieldInfo& info, const std::vector<T>& field) {
    if ((info.uses & uses_mask) == 0) return;
    if constexpr (!Element<typename FieldElement<T>::Scalar>) {
      no_file_type(info);
    } else {
      check_components<T>(info);
      constexpr std::size_t k = FieldElement<T>::components;
      // A field shorter than n_owned is a broken set: write_rows reports the
      // size mismatch on every rank.
      const auto values = scalars(field).first(std::min(field.size(), set.n_owned) * k);
      write_rows(loc, comm, info.name, slab, values, k);
    }
  });
}

template <int Dim>
void read_particle_fields(const Location& loc, const mpi::Comm& comm, ParticleSet<Dim>& set,
                          unsigned uses_mask, std::uint64_t begin, std::uint64_t end) {
  const std::size_t n = end >= begin ? end - begin : 0;
  set.resize(n);
  set.n_owned = n;
  set.n_halo = 0;
  std::optional<std::uint64_t> rows;
  std::string rows_from;
  ParticleSet<Dim>::visit(set, [&]<class T>(const FieldInfo& info, std::vector<T>& field) {
    if ((info.uses & uses_mask) == 0 || ((info.uses & kOptional) && !loc.exists(info.name))) {
      std::fill(field.begin(), field.end(), zero<T>());
      return;
    }
    if constexpr (!Element<typename FieldElement<T>::Scalar>) no_file_type(info);
    check_components<T>(info);
    std::uint64_t stored = 0;
    if constexpr (Element<typename FieldElement<T>::Scalar>)
      stored = read_rows(loc, comm, info.name, begin, end, scalars(field), FieldElement<T>::components);
    if (!rows) {
      rows = stored;
      rows_from = loc.child_path(info.name);
    } else if (*rows != stored) {
      throw Error("sph::io: '" + loc.child_path(info.name) + "' in file '" + loc.file_name() + "' has " +
                  std::to_string(stored) + " rows, '" + rows_from + "' has " + std::to_string(*rows));
    }
  });
}

template <int Dim>
std::uint64_t stored_particle_count(const Location& loc, unsigned uses_mask) {
  const auto datasets = particle_datasets<Dim>(uses_mask);
  if (datasets.empty()) throw Error("sph::io: stored_particle_count: no field in the uses mask");
  const DatasetInfo info = loc.dataset_info(datasets.front().name);
  if (info.shape.empty())
    throw Error("sph::io: '" + loc.child_path(datasets.front().name) + "' in file '" + loc.file_name() +
                "' is a scalar dataset, expected one row per particle");
  return info.shape.front();
}

template <int Dim>
std::uint64_t write_snapshot(const mpi::Comm& comm, const std::string& path, const ParticleSet<Dim>& set,
                             double time, std::uint64_t step) {
  const std::string tmp = path + ".tmp";
  create_parent_directories(comm, path);
  {
    File file = File::create(comm, tmp);
    file.write_attribute("time", time);
    file.write_attribute("step", step);
    file.write_attribute("dimension", Dim);
    {
      const Group particles = file.create_group(kParticlesGroup);
      write_particle_fields(particles, comm, set, kSnapshot);
    }
    file.close();
  }
  rename_on_root(comm, tmp, path);
  return comm.sum(static_cast<std::uint64_t>(set.n_owned));
}

// --- XDMF ----------------------------------------------------------------------

namespace {

std::string xml_escape(std::string_view s) {
  std::string r;
  for (const char c : s) {
    switch (c) {
      case '&':
        r += "&amp;";
        break;
      case '<':
        r += "&lt;";
        break;
      case '>':
        r += "&gt;";
        break;
      case '"':
        r += "&quot;";
        break;
      case '\'':
        r += "&apos;";
        break;
      default:
        r += c;
    }
  }
  return r;
}

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// XDMF NumberType and Precision of a dataset's element type. uint64 is
/// declared Int 8: ParaView's XDMF readers read "UInt" as 32 bits whatever the
/// Precision, which would cut ids. Ids of real particles stay below 2^59.
std::string number_type(ElementType t) {
  switch (t) {
    case ElementType::kFloat64:
      return R"(NumberType="Float" Precision="8")";
    case ElementType::kUInt64:
      return R"(NumberType="Int" Precision="8")";
    case ElementType::kUInt8:
      return R"(NumberType="UChar" Precision="1")";
    case ElementType::kOther:
      break;
  }
  throw Error("sph::io: XDMF: no number type for this element type");
}

std::string data_item(const XdmfWriter::Entry& e, const FieldDataset& d) {
  const std::string dims =
      std::to_string(e.particles) + (d.components == 1 ? "" : " " + std::to_string(d.components));
  return R"(<DataItem Dimensions=")" + dims + "\" " + number_type(d.type) + R"( Format="HDF">)" +
         xml_escape(e.file) + ":/" + std::string(kParticlesGroup) + "/" + d.name + "</DataItem>";
}

}  // namespace

XdmfWriter::XdmfWriter(std::string path) : path_(std::move(path)) {
  const std::filesystem::path p(path_);
  index_file_ = p.stem().string() + "_vertex_index.h5";
  index_path_ = (p.parent_path() / index_file_).string();
}

void XdmfWriter::grow_index(std::uint64_t rows) {
  const std::uint64_t n = std::max({rows, 2 * index_rows_, std::uint64_t{1024}});
  const mpi::Comm self(MPI_COMM_SELF);
  const std::string tmp = index_path_ + ".tmp";
  {
    // 0 .. n-1, written in pieces of 64 Ki rows: the index grows with the
    // largest snapshot, its buffer need not (it would be 8 B per particle
    // on top of the run's peak memory).
    File file = File::create(self, tmp);
    const std::uint64_t shape[1] = {n};
    {
      const Dataset ds = file.create_dataset("index", element_type_of<std::uint64_t>(), shape);
      constexpr std::uint64_t kPiece = 65536;
      std::vector<std::uint64_t> piece(std::min(n, kPiece));
      for (std::uint64_t b = 0; b < n; b += kPiece) {
        const std::uint64_t c = std::min(kPiece, n - b);
        for (std::uint64_t i = 0; i < c; ++i) piece[i] = b + i;
        ds.write_rows<std::uint64_t>(b, std::span<const std::uint64_t>(piece.data(), c));
      }
    }
    file.close();
  }
  rename_on_root(self, tmp, index_path_);
  index_rows_ = n;
}

void XdmfWriter::add(std::string file, double time, std::uint64_t particles, int dim) {
  if (dim != 2 && dim != 3)
    throw Error("sph::io: XdmfWriter::add: dimension " + std::to_string(dim) + " for '" + file +
                "', expected 2 or 3");
  if (particles > index_rows_) grow_index(particles);
  entries_.push_back({std::move(file), time, particles, dim});
  write();
}

std::string XdmfWriter::xml() const {
  std::string x = R"(<?xml version="1.0" ?>
<!DOCTYPE Xdmf SYSTEM "Xdmf.dtd" []>
<Xdmf Version="3.0" xmlns:xi="http://www.w3.org/2001/XInclude">
  <Domain>
    <Grid Name="particles" GridType="Collection" CollectionType="Temporal">
)";
  for (const Entry& e : entries_) {
    const auto datasets = e.dim == 2 ? particle_datasets<2>(kSnapshot) : particle_datasets<3>(kSnapshot);
    const std::string n = std::to_string(e.particles);
    x += "      <Grid Name=\"" + xml_escape(std::filesystem::path(e.file).stem().string()) +
         "\" GridType=\"Uniform\">\n";
    x += "        <Time Value=\"" + number(e.time) + "\"/>\n";
    x += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + n +
         "\" NodesPerElement=\"1\">\n";
    if (e.particles > 0) {
      x += "          <DataItem ItemType=\"HyperSlab\" Dimensions=\"" + n + "\">\n";
      x += "            <DataItem Dimensions=\"3 1\" Format=\"XML\">0 1 " + n + "</DataItem>\n";
      x += "            <DataItem Dimensions=\"" + std::to_string(index_rows_) + "\" " +
           number_type(ElementType::kUInt64) + " Format=\"HDF\">" + xml_escape(index_file_) +
           ":/index</DataItem>\n";
      x += "          </DataItem>\n";
    }
    x += "        </Topology>\n";
    for (const FieldDataset& d : datasets) {
      if (d.name == "position") {
        x += std::string("        <Geometry GeometryType=\"") + (e.dim == 2 ? "XY" : "XYZ") + "\">\n";
        x += "          " + data_item(e, d) + "\n";
        x += "        </Geometry>\n";
      }
    }
    for (const FieldDataset& d : datasets) {
      if (d.name == "position") continue;
      x += "        <Attribute Name=\"" + d.name + "\" AttributeType=\"" +
           (d.components == 1 ? "Scalar" : "Vector") + "\" Center=\"Node\">\n";
      x += "          " + data_item(e, d) + "\n";
      x += "        </Attribute>\n";
    }
    x += "      </Grid>\n";
  }
  x += "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return x;
}

void XdmfWriter::write() const {
  const std::string tmp = path_ + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("sph::io: cannot open '" + tmp + "' for writing the XDMF index");
    out << xml();
    out.close();
    if (!out) throw Error("sph::io: cannot write the XDMF index '" + tmp + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path_, ec);
  if (ec) throw Error("sph::io: cannot rename '" + tmp + "' to '" + path_ + "': " + ec.message());
}

#define SPH_IO_INSTANTIATE(D)                                                                           \
  template std::vector<FieldDataset> particle_datasets<D>(unsigned);                                    \
  template void write_particle_fields<D>(const Location&, const mpi::Comm&, const ParticleSet<D>&,      \
                                         unsigned);                                                     \
  template void read_particle_fields<D>(const Location&, const mpi::Comm&, ParticleSet<D>&, unsigned,   \
                                        std::uint64_t, std::uint64_t);                                  \
  template std::uint64_t stored_particle_count<D>(const Location&, unsigned);                           \
  template std::uint64_t write_snapshot<D>(const mpi::Comm&, const std::string&, const ParticleSet<D>&, \
                                           double, std::uint64_t);
SPH_IO_INSTANTIATE(2)
SPH_IO_INSTANTIATE(3)
#undef SPH_IO_INSTANTIATE

}  // namespace sph::io
