// io/: parallel HDF5 snapshots and particle-field datasets, XDMF index, CSV.
// Runs on any number of ranks. Every field is set from the particle id
// (AMReX-style), written from uneven per-rank counts (one rank with none,
// halo entries that must not be written), read back on other slabs and
// checked bit for bit.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"
#include "tests/id_fields.hpp"

namespace {

using sph::FieldInfo;
using sph::ParticleSet;
namespace io = sph::io;

const sph::mpi::Comm* g_comm = nullptr;
std::string g_dir;  // scratch folder shared by all ranks

const sph::mpi::Comm& comm() { return *g_comm; }
std::string scratch(const std::string& name) { return g_dir + "/" + name; }

using namespace sph::testing;  // splitmix64, make_id, value, expected, zero, same_bits

/// Sets every field of entry i except the id from s.id[i].
template <int Dim>
void set_from_id(ParticleSet<Dim>& s, std::size_t i) {
  int field = 0;
  ParticleSet<Dim>::visit(s, [&]<class T>(const FieldInfo& info, std::vector<T>& f) {
    if (info.name != "id") f[i] = expected<T>(s.id[i], field);
    ++field;
  });
}

/// Checks entry i: fields in `mask` hold their id-derived values, the others zero.
template <int Dim>
void check_from_id(ParticleSet<Dim>& s, std::size_t i, unsigned mask) {
  int field = 0;
  ParticleSet<Dim>::visit(s, [&]<class T>(const FieldInfo& info, std::vector<T>& f) {
    if (info.name != "id") {
      const T want = (info.uses & mask) ? expected<T>(s.id[i], field) : zero<T>();
      EXPECT_TRUE(same_bits(f[i], want)) << "field " << info.name << " of id " << s.id[i] << " (row " << i
                                         << ", rank " << comm().rank() << ")";
    }
    ++field;
  });
}

/// Global index of this rank's first particle and the local count: uneven,
/// rank 1 has none.
struct Local {
  std::uint64_t first = 0;
  std::uint64_t count = 0;
};
Local local_counts() {
  const int r = comm().rank();
  const std::uint64_t n = r == 1 ? 0 : 7 + 5 * static_cast<std::uint64_t>(r);
  return {comm().exscan(n), n};
}

/// Owned particles with ids of global indices [first, first + count), then 3
/// halo entries whose values must never reach a file.
ParticleSet<2> make_set() {
  const Local l = local_counts();
  ParticleSet<2> s;
  s.resize(l.count + 3);
  s.n_owned = l.count;
  s.n_halo = 3;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.id[i] = i < l.count ? make_id(l.first + i) : 0xDEADBEEFull + i;
    set_from_id(s, i);
  }
  return s;
}

std::uint64_t global_count() { return comm().sum(local_counts().count); }

/// Runs f, expects an io::Error whose message contains every needle.
template <class F>
void expect_io_error(F&& f, std::initializer_list<std::string_view> needles) {
  try {
    f();
    ADD_FAILURE() << "no io::Error thrown on rank " << comm().rank();
  } catch (const io::Error& e) {
    const std::string_view what = e.what();
    for (std::string_view n : needles)
      EXPECT_NE(what.find(n), std::string_view::npos) << "'" << n << "' not in: " << what;
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Snapshot, RoundTripOnEvenSlabsBitForBit) {
  const ParticleSet<2> set = make_set();
  const std::string path = scratch("snapshots/snapshot_000042.h5");
  const double time = 0.1 + 0.2;
  const std::uint64_t n = io::write_snapshot(comm(), path, set, time, 42);
  EXPECT_EQ(n, global_count());
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  const io::File file = io::File::open(comm(), path);
  EXPECT_TRUE(same_bits(file.read_attribute<double>("time"), time));
  EXPECT_EQ(file.read_attribute<std::uint64_t>("step"), 42u);
  EXPECT_EQ(file.read_attribute<int>("dimension"), 2);

  const io::Group g = file.open_group(io::kParticlesGroup);
  EXPECT_EQ(g.path(), "/particles");
  EXPECT_EQ(io::stored_particle_count<2>(g, sph::kSnapshot), n);
  EXPECT_EQ(g.dataset_info("id").describe(), "uint64 (" + std::to_string(n) + ",)");
  EXPECT_EQ(g.dataset_info("position").describe(), "float64 (" + std::to_string(n) + ", 2)");
  EXPECT_EQ(g.dataset_info("velocity").type, io::ElementType::kFloat64);
  EXPECT_EQ(g.dataset_info("level").describe(), "uint8 (" + std::to_string(n) + ",)");
  EXPECT_EQ(g.dataset_info("kind").type, io::ElementType::kUInt8);
  for (const char* name : {"density", "pressure", "mass", "smoothing_length"})
    EXPECT_EQ(g.dataset_info(name).describe(), "float64 (" + std::to_string(n) + ",)") << name;
  for (const char* name : {"acceleration", "density_rate", "half_step_velocity", "half_step_density"})
    EXPECT_FALSE(g.exists(name)) << name << " is not a snapshot field";

  const io::Slab slab = io::even_slab(comm(), n);
  EXPECT_EQ(comm().sum(slab.count), n);
  ParticleSet<2> in;
  io::read_particle_fields(g, comm(), in, sph::kSnapshot, slab.begin, slab.end());
  ASSERT_EQ(in.n_owned, slab.count);
  EXPECT_EQ(in.n_halo, 0u);
  ASSERT_EQ(in.size(), slab.count);
  for (std::size_t j = 0; j < in.size(); ++j) {
    EXPECT_EQ(in.id[j], make_id(slab.begin + j)) << "row " << slab.begin + j;
    check_from_id(in, j, sph::kSnapshot);
  }
}

TEST(Snapshot, CheckpointFieldsRoundTripOnOtherSlabs) {
  const ParticleSet<2> set = make_set();
  const std::string path = scratch("state.h5");
  {
    io::File file = io::File::create(comm(), path);
    {
      const io::Group g = file.create_group("state");
      io::write_particle_fields(g, comm(), set, sph::kCheckpoint);
    }
    file.close();
  }
  const io::File file = io::File::open(comm(), path);
  const io::Group g = file.open_group("state");
  const std::uint64_t n = io::stored_particle_count<2>(g, sph::kCheckpoint);
  EXPECT_EQ(n, global_count());
  // Rank r reads the slab that rank P-1-r would read in an even split.
  const int p = comm().size(), r = comm().rank();
  const std::uint64_t q = n / static_cast<std::uint64_t>(p), extra = n % static_cast<std::uint64_t>(p);
  const auto rr = static_cast<std::uint64_t>(p - 1 - r);
  const std::uint64_t begin = rr * q + std::min(rr, extra), end = begin + q + (rr < extra ? 1 : 0);
  ParticleSet<2> in;
  io::read_particle_fields(g, comm(), in, sph::kCheckpoint, begin, end);
  ASSERT_EQ(in.size(), end - begin);
  for (std::size_t j = 0; j < in.size(); ++j) {
    EXPECT_EQ(in.id[j], make_id(begin + j));
    check_from_id(in, j, sph::kCheckpoint);  // pressure is not checkpointed: zero
  }
}

TEST(Snapshot, MissingDatasetIsNamed) {
  const ParticleSet<2> set = make_set();
  const std::string path = scratch("missing.h5");
  io::write_snapshot(comm(), path, set, 0.0, 0);
  const io::File file = io::File::open(comm(), path);
  const io::Group g = file.open_group("particles");
  ParticleSet<2> in;
  // acceleration is a checkpoint field that snapshots do not hold.
  expect_io_error([&] { io::read_particle_fields(g, comm(), in, sph::kCheckpoint, 0, 0); },
                  {"/particles/acceleration", "not found", path});
  expect_io_error([&] { (void)file.open_group("state"); }, {"'/state'", "not found"});
  expect_io_error([&] { (void)io::File::open(comm(), scratch("no_such_file.h5")); },
                  {"open file", "no_such_file.h5"});
}

/// Writes the snapshot fields into `path`:/particles, then replaces dataset
/// `name` by `rows` rows of `components` values of type T.
template <io::Element T>
void write_corrupted(const std::string& path, const char* name, std::uint64_t rows, std::size_t components) {
  const ParticleSet<2> set = make_set();
  io::File file = io::File::create(comm(), path);
  {
    const io::Group g = file.create_group("particles");
    io::write_particle_fields(g, comm(), set, sph::kSnapshot);
    ASSERT_GE(H5Ldelete(g.hid(), name, H5P_DEFAULT), 0);
    const io::Slab slab = io::even_slab(comm(), rows);
    std::vector<T> data(slab.count * components, T{1});
    io::write_rows<T>(g, comm(), name, slab, data, components);
  }
  file.close();
}

TEST(Snapshot, CorruptedDatasetIsNamed) {
  const std::uint64_t n = global_count();
  const std::string path = scratch("corrupt.h5");
  const auto read_all = [&] {
    const io::File file = io::File::open(comm(), path);
    const io::Group g = file.open_group("particles");
    const io::Slab slab = io::even_slab(comm(), n);
    ParticleSet<2> in;
    io::read_particle_fields(g, comm(), in, sph::kSnapshot, slab.begin, slab.end());
  };

  write_corrupted<double>(path, "position", n, 3);
  expect_io_error(
      read_all, {"/particles/position", "float64 (" + std::to_string(n) + ", 3)", "expected float64 (N, 2)"});

  write_corrupted<std::uint64_t>(path, "density", n, 1);
  expect_io_error(read_all, {"/particles/density", "uint64", "expected float64 (N,)"});

  write_corrupted<double>(path, "mass", n + 1, 1);
  expect_io_error(read_all, {"/particles/mass", std::to_string(n + 1) + " rows", "/particles/id"});
}

TEST(Snapshot, BadRowRangeOnOneRankFailsOnAll) {
  const ParticleSet<2> set = make_set();
  const std::string path = scratch("range.h5");
  const std::uint64_t n = io::write_snapshot(comm(), path, set, 0.0, 0);
  const io::File file = io::File::open(comm(), path);
  const io::Group g = file.open_group("particles");
  const bool last = comm().rank() == comm().size() - 1;
  ParticleSet<2> in;
  expect_io_error([&] { io::read_particle_fields(g, comm(), in, sph::kSnapshot, 0, last ? n + 1 : 0); },
                  {"/particles/id", last ? "rows [0, " + std::to_string(n + 1) + ")" : "another rank"});
}

TEST(Hdf5File, Attributes) {
  const std::string path = scratch("attributes.h5");
  {
    io::File file = io::File::create(comm(), path);
    file.write_attribute("x", 0.1);
    file.write_attribute("big", std::numeric_limits<std::uint64_t>::max());
    file.write_attribute("neg", -7);
    file.write_attribute("text", "case: dam_break\nresolution: {dx: 0.01}\n");
    file.write_attribute("neg", 9);  // replaces
    {
      const io::Group g = file.create_group("meta");
      g.write_attribute("empty", std::string_view{});
    }
    file.close();
  }
  const io::File file = io::File::open(comm(), path);
  EXPECT_TRUE(same_bits(file.read_attribute<double>("x"), 0.1));
  EXPECT_EQ(file.read_attribute<std::uint64_t>("big"), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(file.read_attribute<int>("neg"), 9);
  EXPECT_EQ(file.read_attribute<std::uint64_t>("neg"), 9u);
  EXPECT_EQ(file.read_attribute<std::string>("text"), "case: dam_break\nresolution: {dx: 0.01}\n");
  EXPECT_EQ(file.open_group("meta").read_attribute<std::string>("empty"), "");
  EXPECT_TRUE(file.has_attribute("x"));
  EXPECT_FALSE(file.has_attribute("y"));
  expect_io_error([&] { (void)file.read_attribute<double>("y"); }, {"attribute 'y'", "not found", path});
  expect_io_error([&] { (void)file.read_attribute<double>("neg"); },
                  {"attribute 'neg'", "int32", "expected a float"});
  expect_io_error([&] { (void)file.read_attribute<int>("big"); }, {"attribute 'big'", "out of range"});
  expect_io_error([&] { (void)file.read_attribute<std::string>("x"); },
                  {"attribute 'x'", "expected a string"});
}

TEST(Hdf5File, CloseWithOpenGroupIsAnError) {
  const std::string path = scratch("open_group.h5");
  io::File file = io::File::create(comm(), path);
  const io::Group g = file.create_group("g");
  expect_io_error([&] { file.close(); }, {path, "still open"});
}

TEST(Hdf5File, GlobalRowsWithEmptyRanks) {
  const std::string path = scratch("rows.h5");
  const Local l = local_counts();
  std::vector<std::uint8_t> bytes(l.count * 3);
  for (std::size_t i = 0; i < bytes.size(); ++i)
    bytes[i] = static_cast<std::uint8_t>((l.first * 3 + i) % 251);
  {
    io::File file = io::File::create(comm(), path);
    io::write_rows<std::uint8_t>(file, comm(), "bytes", bytes, 3);
    file.close();
  }
  const io::File file = io::File::open(comm(), path);
  const std::uint64_t n = global_count();
  EXPECT_EQ(file.dataset_info("bytes").describe(), "uint8 (" + std::to_string(n) + ", 3)");
  // Everything on the last rank, nothing elsewhere.
  const bool last = comm().rank() == comm().size() - 1;
  const std::vector<std::uint8_t> all =
      io::read_rows<std::uint8_t>(file, comm(), "bytes", 0, last ? n : 0, 3);
  ASSERT_EQ(all.size(), last ? 3 * n : 0);
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i], i % 251) << i;
  expect_io_error([&] { (void)io::read_rows<double>(file, comm(), "bytes", 0, 0, 3); },
                  {"'/bytes'", "has uint8", "expected float64 (N, 3)"});
}

TEST(Xdmf, IndexesEverySnapshotDataset) {
  if (!comm().root()) return;
  io::XdmfWriter x(scratch("snapshots.xdmf"));
  x.add("snapshots/snapshot_000000.h5", 0.0, 10, 2);
  x.add("snapshots/snapshot_000001.h5", 0.5, 12, 2);
  const std::string text = read_text(scratch("snapshots.xdmf"));
  EXPECT_EQ(text, x.xml());
  EXPECT_FALSE(std::filesystem::exists(scratch("snapshots.xdmf.tmp")));
  for (
      const char* s :
      {R"(<Xdmf Version="3.0")", R"(CollectionType="Temporal")", R"(<Time Value="0.5"/>)",
       R"(GeometryType="XY")", R"(TopologyType="Polyvertex" NumberOfElements="12")",
       R"(Dimensions="12 2" NumberType="Float" Precision="8" Format="HDF">snapshots/snapshot_000001.h5:/particles/position<)",
       R"(Dimensions="12" NumberType="UChar" Precision="1" Format="HDF">snapshots/snapshot_000001.h5:/particles/level<)"})
    EXPECT_NE(text.find(s), std::string::npos) << s;
  for (const auto& d : io::particle_datasets<2>(sph::kSnapshot)) {
    if (d.name == "position") continue;
    EXPECT_NE(text.find("<Attribute Name=\"" + d.name + "\""), std::string::npos) << d.name;
  }
  // Vertex cells come from rows [0, N) of the shared index file.
  EXPECT_EQ(x.index_path(), scratch("snapshots_vertex_index.h5"));
  EXPECT_NE(text.find(R"(<DataItem Dimensions="3 1" Format="XML">0 1 12</DataItem>)"), std::string::npos);
  EXPECT_NE(text.find(R"(Format="HDF">snapshots_vertex_index.h5:/index</DataItem>)"), std::string::npos);
  {
    const sph::mpi::Comm self(MPI_COMM_SELF);
    const io::File index = io::File::open(self, x.index_path());
    const io::DatasetInfo info = index.dataset_info("index");
    ASSERT_EQ(info.shape.size(), 1u);
    EXPECT_GE(info.shape[0], 12u);
    const auto rows = io::read_rows<std::uint64_t>(index, self, "index", 0, info.shape[0]);
    for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i], i);
  }
  io::XdmfWriter x3(scratch("snapshots3.xdmf"));
  x3.add("s.h5", 1.0, 5, 3);
  EXPECT_NE(x3.xml().find(R"(GeometryType="XYZ")"), std::string::npos);
  EXPECT_NE(x3.xml().find(R"(Dimensions="5 3")"), std::string::npos);
  EXPECT_THROW(x3.add("s.h5", 1.0, 5, 4), io::Error);
}

TEST(Csv, RowsRoundTripOnRankZero) {
  const std::string path = scratch("probes/diagnostics.csv");
  const std::vector<double> row = {0.1, -0.0, 1e-310, 12, std::nextafter(1.0, 2.0)};
  {
    io::CsvWriter csv(comm(), path, {"time", "a", "b", "step", "c"});
    csv.row(row);
    csv.row({1, 2, 3, 4, 5});
    expect_io_error([&] { csv.row({1, 2}); }, {"diagnostics.csv", "row of 2 values, 5 columns"});
  }
  {
    io::CsvWriter csv(comm(), path, {"time", "a", "b", "step", "c"}, io::CsvWriter::Mode::kAppend);
    csv.row({6, 7, 8, 9, 10});
  }
  comm().barrier();
  if (comm().root()) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "time,a,b,step,c");
    std::getline(in, line);
    std::stringstream ss(line);
    for (double want : row) {
      std::string cell;
      std::getline(ss, cell, ',');
      EXPECT_TRUE(same_bits(std::strtod(cell.c_str(), nullptr), want)) << cell;
    }
    std::getline(in, line);
    EXPECT_EQ(line, "1,2,3,4,5");
    std::getline(in, line);
    EXPECT_EQ(line, "6,7,8,9,10");
    EXPECT_FALSE(std::getline(in, line));
  }
  expect_io_error(
      [&] {
        io::CsvWriter csv(comm(), path, {"time", "x"}, io::CsvWriter::Mode::kAppend);
      },
      {"diagnostics.csv", "header"});
  expect_io_error([&] { io::CsvWriter csv(comm(), g_dir, {"time"}); }, {"cannot open CSV file", g_dir});
}

/// Prints failures of non-root ranks, which run without the default printer.
class FailurePrinter : public ::testing::EmptyTestEventListener {
 public:
  explicit FailurePrinter(int rank) : rank_(rank) {}
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (r.failed())
      std::fprintf(stderr, "rank %d: %s:%d: failure\n%s\n", rank_, r.file_name() ? r.file_name() : "?",
                   r.line_number(), r.summary());
  }

 private:
  int rank_;
};

}  // namespace

int main(int argc, char** argv) {
  sph::mpi::Environment env(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  int failed = 0;
  {
    const sph::mpi::Comm comm;
    g_comm = &comm;
    std::string dir;
    if (comm.root()) {
      std::string tmpl = (std::filesystem::temp_directory_path() / "splitsph_test_snapshot_XXXXXX").string();
      if (mkdtemp(tmpl.data()) == nullptr) comm.abort("test_snapshot: cannot create a scratch folder");
      dir = tmpl;
    }
    g_dir = comm.broadcast(dir);
    if (!comm.root()) {
      auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
      delete listeners.Release(listeners.default_result_printer());
      listeners.Append(new FailurePrinter(comm.rank()));
    }
    const bool failed_here = RUN_ALL_TESTS() != 0;
    failed = comm.any(failed_here) ? 1 : 0;
    if (failed && !failed_here && comm.root())
      std::printf("test_snapshot: tests failed on other ranks (lines 'rank N: ...' above)\n");
    comm.barrier();
    if (comm.root()) {
      if (std::getenv("SPLITSPH_KEEP_TEST_FILES") != nullptr)
        std::printf("test files kept in %s\n", g_dir.c_str());
      else
        std::filesystem::remove_all(g_dir);
    }
  }
  return failed;
}
