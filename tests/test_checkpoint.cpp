// io/checkpoint: write on P ranks, read back on the same P ranks in even
// slabs, bit for bit (every kCheckpoint field set from the particle id, and
// every scalar of the state); format_version 3 files read under the former
// names, other versions refused; every kind of bad checkpoint is an io::Error
// naming the file and the problem, on every rank; latest_checkpoint() skips
// .tmp and incomplete files; prune_checkpoints() keeps the newest K; the
// fault-injection delay holds the write between the datasets and the rename.
// Run under mpirun with 1, 2 and 3 ranks (main: mpi_main.cpp).
#include <gtest/gtest.h>
#include <hdf5.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/checksum.hpp"
#include "io/hdf5_file.hpp"
#include "io/snapshot.hpp"
#include "mpi/comm.hpp"
#include "src/particles.hpp"
#include "tests/id_fields.hpp"

namespace {

namespace fs = std::filesystem;
namespace io = sph::io;
using sph::FieldInfo;
using sph::ParticleSet;

const sph::mpi::Comm* g_comm = nullptr;
std::string g_dir;  // scratch folder shared by all ranks

const sph::mpi::Comm& comm() { return *g_comm; }
std::string scratch(const std::string& name) { return g_dir + "/" + name; }

/// Creates the communicator and the scratch folder before the tests and
/// removes them after (before mpi_main's MPI_Finalize).
class ScratchEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    g_comm = new sph::mpi::Comm;
    std::string dir;
    if (g_comm->root()) {
      std::string tmpl = (fs::temp_directory_path() / "splitsph_test_checkpoint_XXXXXX").string();
      if (mkdtemp(tmpl.data()) == nullptr) g_comm->abort("test_checkpoint: cannot create a scratch folder");
      dir = tmpl;
    }
    g_dir = g_comm->broadcast(dir);
  }
  void TearDown() override {
    g_comm->barrier();
    if (g_comm->root()) {
      if (std::getenv("SPLITSPH_KEEP_TEST_FILES") != nullptr)
        std::printf("test files kept in %s\n", g_dir.c_str());
      else
        fs::remove_all(g_dir);
    }
    delete g_comm;
    g_comm = nullptr;
  }
};

/// Prints failures of non-root ranks (mpi_main removes their printer).
class FailurePrinter : public ::testing::EmptyTestEventListener {
  void OnTestPartResult(const ::testing::TestPartResult& r) override {
    if (!r.failed() || g_comm == nullptr || g_comm->root()) return;
    std::fprintf(stderr, "rank %d: %s:%d: failure\n%s\n", g_comm->rank(), r.file_name() ? r.file_name() : "?",
                 r.line_number(), r.summary());
  }
};

[[maybe_unused]] ::testing::Environment* const g_env =
    ::testing::AddGlobalTestEnvironment(new ScratchEnvironment);
[[maybe_unused]] const bool g_printer = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new FailurePrinter);
  return true;
}();

// --- particles and state derived from ids ------------------------------------

using namespace sph::testing;  // splitmix64, make_id, value, expected, zero, same_bits

/// Rank r owns 7 + 5 r particles, rank 1 none; then 3 halo entries whose
/// values must never reach a file. Every field but the id set from the id.
template <int Dim>
ParticleSet<Dim> make_set() {
  const int r = comm().rank();
  const std::uint64_t count = r == 1 ? 0 : 7 + 5 * static_cast<std::uint64_t>(r);
  const std::uint64_t first = comm().exscan(count);
  ParticleSet<Dim> s;
  s.resize(count + 3);
  s.n_owned = count;
  s.n_halo = 3;
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.id[i] = i < count ? make_id(first + i) : 0xDEADBEEFull + i;
    int field = 0;
    ParticleSet<Dim>::visit(s, [&]<class T>(const FieldInfo& info, std::vector<T>& f) {
      if (info.name != "id") f[i] = expected<T>(s.id[i], field);
      ++field;
    });
  }
  return s;
}

template <int Dim>
std::uint64_t global_count() {
  return comm().sum(static_cast<std::uint64_t>(make_set<Dim>().n_owned));
}

/// Checks entry i: kCheckpoint fields hold their id-derived values, the others zero.
template <int Dim>
void check_from_id(const ParticleSet<Dim>& s, std::size_t i) {
  int field = 0;
  ParticleSet<Dim>::visit(s, [&]<class T>(const FieldInfo& info, const std::vector<T>& f) {
    if (info.name != "id") {
      const T want = (info.uses & sph::kCheckpoint) ? expected<T>(s.id[i], field) : zero<T>();
      EXPECT_TRUE(same_bits(f[i], want)) << "field " << info.name << " of id " << s.id[i] << " (row " << i
                                         << ", rank " << comm().rank() << ")";
    }
    ++field;
  });
}

/// A run's state as the runner stores it: doubles and counts, some with
/// their format_version 3 names, with values whose bits are easy to lose
/// (-0.0, the double after 0.5, a count above 2^32).
io::CheckpointState make_state() {
  io::CheckpointState st;
  st.case_name = "dam_break";
  st.parameters = "case: dam_break\nresolution: {dx: 0.01, h_over_dx: 1.3}\ntime: {end: 1.5}\n";
  st.code_version = "0.1.0-test";
  using U = std::uint64_t;
  st.scalars = {
      {"simulated_time", 0.1 + 0.2, "time"},
      {"dt", 1e-5 / 3, {}},
      {"steps", U{123456789012ull}, "step"},
      {"particle_steps", 1.5e12 + 0.25, {}},
      {"wall_crossings", U{7}, {}},
      {"snapshot_index", U{42}, {}},
      {"next_snapshot", 0.35, {}},
      {"last_snapshot_time", -0.0, {}},
      {"checkpoint_index", U{4}, {}},
      {"next_checkpoint", std::nextafter(0.5, 1.0), {}},
      {"particles_split", U{99}, {}},
      {"rebalances", U{3}, {}},
      {"particles_moved_by_rebalance", (U{1} << 40) + 1, "particles_moved"},
      {"refine_seconds", 12.5, {}},
      {"rebalance_seconds", 1.0 / 7, {}},
  };
  return st;
}

void expect_same_state(const io::CheckpointState& a, const io::CheckpointState& b) {
  EXPECT_EQ(a.case_name, b.case_name);
  EXPECT_EQ(a.parameters, b.parameters);
  EXPECT_EQ(a.code_version, b.code_version);
  ASSERT_EQ(a.scalars.size(), b.scalars.size());
  for (std::size_t k = 0; k < a.scalars.size(); ++k) {
    const auto &x = a.scalars[k], &y = b.scalars[k];
    EXPECT_EQ(x.name, y.name);
    ASSERT_EQ(x.value.index(), y.value.index()) << x.name << ": one is a double, the other a count";
    std::visit(
        [&](auto v) {
          const auto w = std::get<decltype(v)>(y.value);
          EXPECT_TRUE(same_bits(v, w)) << x.name << ": " << v << " vs " << w;
        },
        x.value);
  }
}

/// Runs f, expects an io::Error whose message contains every needle.
template <class F>
void expect_io_error(F&& f, std::initializer_list<std::string> needles) {
  try {
    f();
    ADD_FAILURE() << "no io::Error thrown on rank " << comm().rank();
  } catch (const io::Error& e) {
    const std::string_view what = e.what();
    for (const std::string& n : needles)
      EXPECT_NE(what.find(n), std::string_view::npos) << "'" << n << "' not in: " << what;
  }
}

template <int Dim>
void write_good(const std::string& path) {
  io::write_checkpoint(comm(), path, make_set<Dim>(), make_state());
}

/// Rank 0 only, between barriers (the other ranks have finished looking at
/// the files before, and see the change after).
void on_root(const std::function<void()>& f) {
  comm().barrier();
  if (comm().root()) f();
  comm().barrier();
}

/// Rewrites attribute_checksums for the root attributes as they are now
/// (what a writer of the changed file would have written; the format of
/// io/checkpoint.hpp), so that a test reaches the check behind the checksums.
void reseal(const io::File& f) {
  if (!f.has_attribute("attribute_checksums")) return;
  std::string body;
  for (const std::string& name : f.attribute_names())
    if (name != "attribute_checksums")
      body += name + " " +
              io::checksum::hex(io::checksum::attribute_hash(name, f.read_attribute_value(name))) + "\n";
  f.write_attribute("attribute_checksums",
                    body + "attribute_checksums " +
                        io::checksum::hex(io::checksum::attribute_hash("attribute_checksums", body)) + "\n");
}

/// Opens `path` read-write on all ranks, applies f, closes; `sealed`: then
/// rewrites attribute_checksums (reseal), else the change stays visible to
/// the checksums.
void modify(const std::string& path, const std::function<void(io::File&)>& f, bool sealed = true) {
  io::File file = io::File::open(comm(), path, io::Access::kReadWrite);
  f(file);
  if (sealed) reseal(file);
  file.close();
}

/// Removes every checksum (attribute_checksums, each dataset's checksum) and
/// sets format_version: what a writer of an older format wrote.
template <int Dim = 2>
void to_unchecksummed(const std::string& path, int version) {
  modify(
      path,
      [&](io::File& f) {
        ASSERT_GE(H5Adelete(f.hid(), "attribute_checksums"), 0);
        const io::Group g = f.open_group("particles");
        for (const auto& d : io::particle_datasets<Dim>(sph::kCheckpoint))
          if (g.exists(d.name)) {
            ASSERT_GE(H5Adelete_by_name(g.hid(), d.name.c_str(), "checksum", H5P_DEFAULT), 0) << d.name;
          }
        f.write_attribute("format_version", version);
      },
      false);
}

/// XORs byte `k` of dataset /particles/<name>'s data in the file with `mask`
/// (rank 0, through the file system: damage after the file was written).
void damage_data(const std::string& path, const std::string& name, std::uint64_t k, unsigned char mask) {
  std::uint64_t at = 0;
  {
    const io::File file = io::File::open(comm(), path);
    const io::Dataset ds = file.open_group("particles").open_dataset(name);
    ASSERT_TRUE(ds.file_offset().has_value());
    ASSERT_LT(k, ds.storage_bytes());
    at = *ds.file_offset() + k;
  }
  on_root([&] {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(at));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(static_cast<unsigned char>(c) ^ mask);
    f.seekp(static_cast<std::streamoff>(at));
    f.write(&c, 1);
    ASSERT_TRUE(f.good());
  });
}

/// Replaces /particles/<name> by `rows` rows of `components` values of type T.
template <io::Element T>
void replace_dataset(const std::string& path, const char* name, std::uint64_t rows, std::size_t components) {
  modify(path, [&](io::File& file) {
    const io::Group g = file.open_group("particles");
    ASSERT_GE(H5Ldelete(g.hid(), name, H5P_DEFAULT), 0);
    const io::Slab slab = io::even_slab(comm(), rows);
    std::vector<T> data(slab.count * components, T{1});
    io::write_rows<T>(g, comm(), name, slab, data, components);
  });
}

template <int Dim = 2>
io::CheckpointState read(const std::string& path, const std::string& expected_case = "dam_break") {
  ParticleSet<Dim> ps;
  return io::read_checkpoint(comm(), path, expected_case, ps, make_state().scalars);
}

// --- round trip ------------------------------------------------------------------

template <int Dim>
void round_trip(const std::string& path) {
  const ParticleSet<Dim> set = make_set<Dim>();
  const io::CheckpointState st = make_state();
  io::write_checkpoint(comm(), path, set, st);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const std::uint64_t n = global_count<Dim>();
  {
    const io::File file = io::File::open(comm(), path);
    EXPECT_EQ(file.read_attribute<std::string>("format"), "splitsph-checkpoint");
    EXPECT_EQ(file.read_attribute<int>("format_version"), io::kCheckpointFormatVersion);
    EXPECT_EQ(file.read_attribute<int>("dimension"), Dim);
    EXPECT_EQ(file.read_attribute<int>("ranks_written"), comm().size());
    EXPECT_EQ(file.read_attribute<std::uint64_t>("particles"), n);
    const io::Group g = file.open_group("particles");
    for (const auto& d : io::particle_datasets<Dim>(sph::kCheckpoint))
      EXPECT_TRUE(g.exists(d.name)) << d.name;
    for (const char* name : {"pressure", "half_step_velocity", "half_step_density", "viscous_velocity"})
      EXPECT_FALSE(g.exists(name)) << name << " is not a checkpoint field";
  }
  ParticleSet<Dim> in;
  in.resize(5);  // whatever was there goes
  const io::CheckpointState back = io::read_checkpoint(comm(), path, "dam_break", in, st.scalars);
  expect_same_state(back, st);
  EXPECT_EQ(back.format_version, io::kCheckpointFormatVersion);
  const io::Slab slab = io::even_slab(comm(), n);
  ASSERT_EQ(in.n_owned, slab.count);
  EXPECT_EQ(in.n_halo, 0u);
  ASSERT_EQ(in.size(), slab.count);
  for (std::size_t j = 0; j < in.size(); ++j) {
    EXPECT_EQ(in.id[j], make_id(slab.begin + j)) << "row " << slab.begin + j;
    check_from_id(in, j);
  }
}

TEST(Checkpoint, RoundTrip2DBitForBit) { round_trip<2>(scratch("rt2/checkpoints/checkpoint_000003.h5")); }

TEST(Checkpoint, RoundTrip3DBitForBit) { round_trip<3>(scratch("rt3/checkpoint_000000.h5")); }

TEST(Checkpoint, EmptyCodeVersionWritesThisVersion) {
  const std::string path = scratch("version.h5");
  io::CheckpointState st = make_state();
  st.code_version.clear();
  io::write_checkpoint(comm(), path, make_set<2>(), st);
  EXPECT_EQ(read(path).code_version, SPLITSPH_VERSION);
}

TEST(Checkpoint, EmptyExpectedCaseAcceptsAnyCase) {
  const std::string path = scratch("any_case.h5");
  write_good<2>(path);
  EXPECT_EQ(read(path, "").case_name, "dam_break");
}

TEST(Checkpoint, LongParametersText) {
  // Compact attribute storage holds at most 64 KiB: a resolved case is far
  // smaller, this checks the limit is not hit by a generous one.
  const std::string path = scratch("long_parameters.h5");
  io::CheckpointState st = make_state();
  st.parameters.clear();
  while (st.parameters.size() < 40000) st.parameters += "probes: {x: [0.1, 0.2, 0.3, 0.4, 0.5]}\n";
  io::write_checkpoint(comm(), path, make_set<2>(), st);
  EXPECT_EQ(read(path).parameters, st.parameters);
}

TEST(Checkpoint, CompatibleWhenOnlyCodeVersionDiffers) {
  const std::string path = scratch("other_code_version.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { f.write_attribute("code_version", "9.9.9"); });
  EXPECT_EQ(read(path).code_version, "9.9.9");
}

// --- bad checkpoints: io::Error naming the file and the problem, every rank -----

TEST(BadCheckpoint, NoSuchFile) {
  const std::string path = scratch("no_such_checkpoint.h5");
  expect_io_error([&] { read(path); }, {path, "no such file"});
}

TEST(BadCheckpoint, NotAnHdf5File) {
  const std::string path = scratch("text.h5");
  on_root([&] { std::ofstream(path) << "this is not an HDF5 file, just text\n"; });
  expect_io_error([&] { read(path); }, {path, "not an HDF5 file"});
}

TEST(BadCheckpoint, TruncatedFile) {
  const std::string path = scratch("truncated.h5");
  write_good<2>(path);
  on_root([&] { fs::resize_file(path, fs::file_size(path) / 2); });
  expect_io_error([&] { read(path); }, {path, "truncated"});
}

TEST(BadCheckpoint, MissingAttribute) {
  const std::string path = scratch("missing_dt.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { ASSERT_GE(H5Adelete(f.hid(), "dt"), 0); });
  expect_io_error([&] { read(path); }, {path, "missing attribute 'dt'"});
}

TEST(BadCheckpoint, MissingFormatAttribute) {
  const std::string path = scratch("no_format.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { ASSERT_GE(H5Adelete(f.hid(), "format"), 0); });
  expect_io_error([&] { read(path); }, {path, "missing attribute 'format'", "not a splitsph checkpoint"});
}

TEST(BadCheckpoint, WrongFormat) {
  const std::string path = scratch("snapshot_format.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { f.write_attribute("format", "splitsph-snapshot"); });
  expect_io_error([&] { read(path); }, {path, "not a splitsph checkpoint", "'splitsph-snapshot'"});
}

TEST(BadCheckpoint, OtherFormatVersion) {
  // A newer format and one older than the oldest still read: refused, naming
  // the version found, its writer, and the versions this code reads.
  for (const int v : {io::kCheckpointFormatVersion + 1, io::kOldestCheckpointFormatVersion - 1}) {
    const std::string path = scratch("format_version_" + std::to_string(v) + ".h5");
    write_good<2>(path);
    modify(path, [&](io::File& f) {
      f.write_attribute("format_version", v);
      f.write_attribute("code_version", "7.0.0");
    });
    expect_io_error([&] { read(path); },
                    {path, "format_version " + std::to_string(v) + " written by splitsph 7.0.0",
                     "reads format_version " + std::to_string(io::kCheckpointFormatVersion) +
                         " (and the older " + std::to_string(io::kOldestCheckpointFormatVersion) + " to " +
                         std::to_string(io::kCheckpointFormatVersion - 1) + ") only"});
  }
}

/// Makes a checkpoint written now look like one of format_version 3: the
/// scalars that had other names get them back.
void to_format_3(const std::string& path) {
  to_unchecksummed(path, 3);
  modify(path, [](io::File& f) {
    for (const auto& sc : make_state().scalars) {
      if (!sc.format3_name.empty()) {
        ASSERT_GE(H5Arename(f.hid(), sc.name.c_str(), sc.format3_name.c_str()), 0) << sc.name;
      }
    }
  });
}

TEST(Checkpoint, ReadsFormat3UnderTheFormerNames) {
  static_assert(io::kOldestCheckpointFormatVersion == 3);
  const std::string path = scratch("format_3.h5");
  write_good<2>(path);
  to_format_3(path);
  const io::CheckpointState back = read(path);
  EXPECT_EQ(back.format_version, 3);
  EXPECT_FALSE(back.verified);            // no checksums to verify
  expect_same_state(back, make_state());  // under today's names
}

TEST(Checkpoint, ReadsFormat4Unverified) {
  static_assert(io::kCheckpointFormatVersion == 5 && io::kFirstChecksummedFormatVersion == 5);
  const std::string path = scratch("format_4.h5");
  write_good<2>(path);
  EXPECT_TRUE(read(path).verified);
  to_unchecksummed(path, 4);
  const io::CheckpointState back = read(path);
  EXPECT_EQ(back.format_version, 4);
  EXPECT_FALSE(back.verified);
  expect_same_state(back, make_state());
}

TEST(BadCheckpoint, Format3NeedsTheFormerNames) {
  // format_version 3 with today's names is not what a version 3 wrote.
  const std::string path = scratch("format_3_new_names.h5");
  write_good<2>(path);
  to_unchecksummed(path, 3);
  expect_io_error([&] { read(path); }, {path, "missing attribute 'time'"});
}

TEST(BadCheckpoint, ScalarOfWrongType) {
  const std::string path = scratch("steps_double.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) {
    ASSERT_GE(H5Adelete(f.hid(), "steps"), 0);
    f.write_attribute("steps", 1.0);
  });
  expect_io_error([&] { read(path); }, {path, "'steps'", "expected an integer"});
}

TEST(Checkpoint, ScalarNamesMustBeUniqueAndNotTheLayouts) {
  // The same list on every rank: every rank throws before writing anything.
  const std::string path = scratch("bad_names.h5");
  for (const char* name : {"dt", "particles", "format_version", ""}) {
    io::CheckpointState st = make_state();
    st.scalars.push_back({name, 1.0, {}});
    EXPECT_THROW(io::write_checkpoint(comm(), path, make_set<2>(), st), std::invalid_argument) << name;
  }
  comm().barrier();
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST(BadCheckpoint, AttributeOfWrongType) {
  const std::string path = scratch("format_version_double.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { f.write_attribute("format_version", 1.0); });
  expect_io_error([&] { read(path); }, {path, "'format_version'", "expected an integer"});
}

TEST(BadCheckpoint, OtherCase) {
  const std::string path = scratch("other_case.h5");
  write_good<2>(path);
  expect_io_error([&] { read(path, "drop_splash"); }, {path, "case 'dam_break'", "case 'drop_splash'"});
}

TEST(BadCheckpoint, OtherDimension) {
  const std::string path2 = scratch("dim2.h5"), path3 = scratch("dim3.h5");
  write_good<2>(path2);
  write_good<3>(path3);
  expect_io_error([&] { read<2>(path3); }, {path3, "dimension 3", "this run is 2D"});
  expect_io_error([&] { read<3>(path2); }, {path2, "dimension 2", "this run is 3D"});
  // The attribute alone, over 2D datasets.
  modify(path2, [](io::File& f) { f.write_attribute("dimension", 3); });
  expect_io_error([&] { read<2>(path2); }, {path2, "dimension 3"});
}

TEST(BadCheckpoint, MissingGroup) {
  const std::string path = scratch("no_particles.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { ASSERT_GE(H5Ldelete(f.hid(), "particles", H5P_DEFAULT), 0); });
  expect_io_error([&] { read(path); }, {path, "missing group '/particles'"});
}

TEST(BadCheckpoint, MissingDataset) {
  const std::string path = scratch("no_acceleration.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) {
    const io::Group g = f.open_group("particles");
    ASSERT_GE(H5Ldelete(g.hid(), "acceleration", H5P_DEFAULT), 0);
  });
  expect_io_error([&] { read(path); }, {path, "missing dataset '/particles/acceleration'"});
}

TEST(BadCheckpoint, DatasetsDisagreeOnRows) {
  const std::string path = scratch("rows.h5");
  const std::uint64_t n = global_count<2>();
  write_good<2>(path);
  replace_dataset<double>(path, "mass", n + 1, 1);
  expect_io_error([&] { read(path); },
                  {path, "disagree on the particle count", "'/particles/mass' has " + std::to_string(n + 1)});
}

TEST(BadCheckpoint, WrongComponentCount) {
  const std::string path = scratch("position3.h5");
  const std::uint64_t n = global_count<2>();
  write_good<2>(path);
  replace_dataset<double>(path, "position", n, 3);
  expect_io_error(
      [&] { read(path); },
      {path, "'/particles/position' is float64 (" + std::to_string(n) + ", 3)", "expected float64 (N, 2)"});
}

TEST(BadCheckpoint, WrongElementType) {
  const std::string path = scratch("density_uint64.h5");
  const std::uint64_t n = global_count<2>();
  write_good<2>(path);
  replace_dataset<std::uint64_t>(path, "density", n, 1);
  expect_io_error([&] { read(path); }, {path, "'/particles/density' is uint64", "expected float64 (N,)"});
}

TEST(BadCheckpoint, ParticlesAttributeDisagrees) {
  const std::string path = scratch("particles_attr.h5");
  const std::uint64_t n = global_count<2>();
  write_good<2>(path);
  modify(path, [&](io::File& f) { f.write_attribute("particles", n + 5); });
  expect_io_error([&] { read(path); },
                  {path, "attribute 'particles' = " + std::to_string(n + 5), std::to_string(n) + " rows"});
}

TEST(BadCheckpoint, ErrorIsTheSameOnEveryRank) {
  const std::string path = scratch("same_everywhere.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) { ASSERT_GE(H5Adelete(f.hid(), "rebalances"), 0); });
  std::string what;
  try {
    read(path);
  } catch (const io::Error& e) {
    what = e.what();
  }
  EXPECT_EQ(comm().broadcast(what), what);
  EXPECT_NE(what.find("missing attribute 'rebalances'"), std::string::npos) << what;
}

// --- checksums: damage after the file was written ---------------------------------

TEST(Checksum, StoredSumIsThatOfTheParticlesInAnyOrderOnOneProcess) {
  // The file's checksum of each dataset, written on this many ranks, equals
  // the checksum of the same particles held by one process in reverse order:
  // neither the rank count nor the order of the rows enters it.
  const std::string path = scratch("checksum_any_order.h5");
  write_good<2>(path);
  const std::uint64_t n = global_count<2>();
  ParticleSet<2> all;
  all.resize(n);
  all.n_owned = n;
  for (std::size_t i = 0; i < n; ++i) {
    all.id[i] = make_id(n - 1 - i);
    int field = 0;
    ParticleSet<2>::visit(all, [&]<class T>(const FieldInfo& info, std::vector<T>& f) {
      if (info.name != "id") f[i] = expected<T>(all.id[i], field);
      ++field;
    });
  }
  const auto sums = io::checksum::particle_checksums(all, sph::kCheckpoint);
  const io::File file = io::File::open(comm(), path);
  const io::Group g = file.open_group("particles");
  ASSERT_EQ(sums.size(), io::particle_datasets<2>(sph::kCheckpoint).size());
  for (const auto& c : sums)
    EXPECT_EQ(g.open_dataset(c.name).read_attribute<std::uint64_t>("checksum"), c.value) << c.name;
}

TEST(Checksum, SumOverRanksIsExactModulo2To64) {
  // Each rank contributes a value near 2^64: the sum wraps as unsigned
  // arithmetic does, with no MPI sum overflowing on the way.
  const auto r = static_cast<std::uint64_t>(comm().rank());
  std::uint64_t x[2] = {~std::uint64_t{0} - r, (std::uint64_t{1} << 63) + 3 * r};
  io::checksum::sum_over_ranks(comm(), x);
  std::uint64_t want0 = 0, want1 = 0;
  for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(comm().size()); ++k) {
    want0 += ~std::uint64_t{0} - k;
    want1 += (std::uint64_t{1} << 63) + 3 * k;
  }
  EXPECT_EQ(x[0], want0);
  EXPECT_EQ(x[1], want1);
}

TEST(Checksum, EveryBitOfARowChangesItsDatasetsSum) {
  // A change confined to one row changes the sum with certainty: every bit
  // of one particle's position, density and level, one at a time.
  ParticleSet<2> s = make_set<2>();
  s.resize(s.n_owned);
  if (s.n_owned == 0) return;
  const auto base = io::checksum::particle_checksums(s, sph::kCheckpoint);
  auto changed = [&](const char* name) {
    const auto now = io::checksum::particle_checksums(s, sph::kCheckpoint);
    for (std::size_t f = 0; f < now.size(); ++f)
      if (now[f].name == name) return now[f].value != base[f].value;
    ADD_FAILURE() << "no dataset " << name;
    return false;
  };
  for (int bit = 0; bit < 64; ++bit) {
    for (int c = 0; c < 2; ++c) {
      s.x[0][c] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(s.x[0][c]) ^ (std::uint64_t{1} << bit));
      EXPECT_TRUE(changed("position")) << "bit " << bit << " of component " << c;
      s.x[0][c] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(s.x[0][c]) ^ (std::uint64_t{1} << bit));
    }
    s.rho[0] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(s.rho[0]) ^ (std::uint64_t{1} << bit));
    EXPECT_TRUE(changed("density")) << "bit " << bit;
    s.rho[0] = std::bit_cast<double>(std::bit_cast<std::uint64_t>(s.rho[0]) ^ (std::uint64_t{1} << bit));
  }
  for (int bit = 0; bit < 8; ++bit) {
    s.level[0] ^= static_cast<std::uint8_t>(1u << bit);
    EXPECT_TRUE(changed("level")) << "bit " << bit;
    s.level[0] ^= static_cast<std::uint8_t>(1u << bit);
  }
  // Both signs of a position flipped at once (x -> -x, y -> -y) is a change too.
  s.x[0] = -s.x[0];
  EXPECT_TRUE(changed("position"));
  s.x[0] = -s.x[0];
  // A changed id changes every dataset's sum.
  s.id[0] ^= 1;
  const auto now = io::checksum::particle_checksums(s, sph::kCheckpoint);
  for (std::size_t f = 0; f < now.size(); ++f) EXPECT_NE(now[f].value, base[f].value) << now[f].name;
}

TEST(BadCheckpoint, DamagedDataFailsItsDatasetsChecksum) {
  // One byte of one row changed in the file: the read names that dataset,
  // on every rank, whichever rank's slab holds the row.
  const std::uint64_t n = global_count<2>();
  struct Case {
    const char* dataset;
    std::uint64_t byte;
  };
  for (const Case c : {Case{"position", 8 * (2 * n - 1) + 7}, Case{"density", 3}, Case{"level", n / 2},
                       Case{"smoothing_length", 8 * (n / 2) + 6}, Case{"acceleration", 0}}) {
    const std::string path = scratch(std::string("damaged_") + c.dataset + ".h5");
    write_good<2>(path);
    damage_data(path, c.dataset, c.byte, 0x10);
    expect_io_error([&] { read(path); },
                    {path, std::string("dataset '/particles/") + c.dataset + "' fails its checksum",
                     "changed after the file was written"});
  }
  // A damaged id: the id dataset is named (it is checked first).
  const std::string path = scratch("damaged_id.h5");
  write_good<2>(path);
  damage_data(path, "id", 8 * (n - 1), 0x01);
  expect_io_error([&] { read(path); }, {path, "dataset '/particles/id' fails its checksum"});
}

TEST(BadCheckpoint, DatasetWithoutChecksum) {
  const std::string path = scratch("no_dataset_checksum.h5");
  write_good<2>(path);
  modify(path, [](io::File& f) {
    const io::Group g = f.open_group("particles");
    ASSERT_GE(H5Adelete_by_name(g.hid(), "velocity", "checksum", H5P_DEFAULT), 0);
  });
  expect_io_error([&] { read(path); }, {path, "dataset '/particles/velocity' has no attribute 'checksum'"});
}

TEST(BadCheckpoint, ChangedAttributeFailsItsChecksum) {
  // A root attribute changed, removed or added after the write, without the
  // checksums being rewritten: named, before any other check sees it.
  const auto check = [&](const std::string& name, const std::function<void(io::File&)>& change,
                         const std::string& needle) {
    const std::string path = scratch("changed_" + name + ".h5");
    write_good<2>(path);
    modify(path, change, false);
    expect_io_error([&] { read(path); }, {path, needle});
  };
  check(
      "dt", [](io::File& f) { f.write_attribute("dt", 1e-5 / 3 + 1e-20); },
      "attribute 'dt' fails its checksum (stored 0x");
  check(
      "parameters", [](io::File& f) { f.write_attribute("parameters", "case: dam_break\n"); },
      "attribute 'parameters' fails its checksum");
  check(
      "format_version", [](io::File& f) { f.write_attribute("format_version", 4); },
      "attribute 'format_version' fails its checksum");
  check(
      "case_name", [](io::File& f) { f.write_attribute("case_name", "dam_brake"); },
      "attribute 'case_name' fails its checksum");
  check(
      "removed", [](io::File& f) { ASSERT_GE(H5Adelete(f.hid(), "steps"), 0); },
      "attribute 'steps' is missing (attribute_checksums lists it");
  check(
      "added", [](io::File& f) { f.write_attribute("extra", 1.0); },
      "attribute 'extra' is not in 'attribute_checksums'");
  check(
      "list",
      [](io::File& f) {
        auto text = f.read_attribute<std::string>("attribute_checksums");
        text[text.find(" 0x") + 5] ^= 1;
        f.write_attribute("attribute_checksums", text);
      },
      "attribute 'attribute_checksums' fails its own checksum");
  check(
      "list_missing", [](io::File& f) { ASSERT_GE(H5Adelete(f.hid(), "attribute_checksums"), 0); },
      "missing attribute 'attribute_checksums' (format_version 5 always has it)");
}

// --- fault injection -------------------------------------------------------------

TEST(Checkpoint, InjectedDelayHoldsTheWriteBeforeTheRename) {
  const std::string prev = scratch("delay/checkpoint_000001.h5"),
                    path = scratch("delay/checkpoint_000002.h5");
  write_good<2>(prev);
  ASSERT_EQ(setenv(io::kCheckpointDelayVariable, "0.5", 1), 0);
  // Rank 0 watches the folder while the write sleeps: the .tmp is there, the
  // new name is not, the previous checkpoint is untouched.
  std::atomic<bool> tmp_seen{false}, early_rename{false};
  std::thread watcher;
  if (comm().root())
    watcher = std::thread([&] {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
      while (std::chrono::steady_clock::now() < deadline) {
        if (fs::exists(path + ".tmp")) {
          tmp_seen = true;
          early_rename = fs::exists(path) || !fs::exists(prev);
          return;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  const auto t0 = std::chrono::steady_clock::now();
  write_good<2>(path);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (watcher.joinable()) watcher.join();
  ASSERT_EQ(unsetenv(io::kCheckpointDelayVariable), 0);
  EXPECT_GE(seconds, 0.5);
  if (comm().root()) {
    EXPECT_TRUE(tmp_seen);
    EXPECT_FALSE(early_rename);
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  EXPECT_EQ(io::latest_checkpoint(scratch("delay")), path);
  expect_same_state(read(path), make_state());
}

TEST(Checkpoint, InvalidInjectedDelayIsAnError) {
  for (const char* bad : {"abc", "-1", "1s", "inf"}) {
    ASSERT_EQ(setenv(io::kCheckpointDelayVariable, bad, 1), 0);
    expect_io_error([&] { write_good<2>(scratch("bad_delay.h5")); },
                    {io::kCheckpointDelayVariable, std::string("'") + bad + "'"});
  }
  ASSERT_EQ(unsetenv(io::kCheckpointDelayVariable), 0);
  EXPECT_FALSE(fs::exists(scratch("bad_delay.h5.tmp")));
  EXPECT_FALSE(fs::exists(scratch("bad_delay.h5")));
}

// --- latest and prune ------------------------------------------------------------

TEST(Checkpoint, Names) {
  EXPECT_EQ(io::checkpoint_name(0), "checkpoint_000000.h5");
  EXPECT_EQ(io::checkpoint_name(42), "checkpoint_000042.h5");
  EXPECT_EQ(io::checkpoint_name(1234567), "checkpoint_1234567.h5");
}

TEST(Checkpoint, LatestSkipsTmpAndIncompleteFiles) {
  const std::string dir = scratch("latest");
  const auto at = [&](const std::string& name) { return dir + "/" + name; };
  EXPECT_EQ(io::latest_checkpoint(dir), "");  // no folder yet
  write_good<2>(at("checkpoint_000001.h5"));
  write_good<2>(at("checkpoint_9.h5"));
  write_good<2>(at("checkpoint_000010.h5"));
  io::write_snapshot(comm(), at("checkpoint_000014.h5"), make_set<2>(), 0.0, 0);  // HDF5, no format
  on_root([&] {
    fs::copy_file(at("checkpoint_000010.h5"), at("checkpoint_000011.h5.tmp"));  // complete, but a .tmp
    std::ofstream(at("checkpoint_000012.h5")) << "garbage\n";
    fs::copy_file(at("checkpoint_000010.h5"), at("checkpoint_000013.h5"));
    fs::resize_file(at("checkpoint_000013.h5"), fs::file_size(at("checkpoint_000013.h5")) / 2);
    fs::copy_file(at("checkpoint_000010.h5"), at("checkpoint_abc.h5"));
    fs::copy_file(at("checkpoint_000010.h5"), at("checkpoint_000020.h5.bak"));
    fs::copy_file(at("checkpoint_000010.h5"), at("checkpoint_.h5"));
    fs::create_directory(at("checkpoint_000030.h5"));
  });
  EXPECT_EQ(io::latest_checkpoint(dir), at("checkpoint_000010.h5"));  // on every rank
  const std::string empty = scratch("latest_empty");
  on_root([&] { fs::create_directory(empty); });
  EXPECT_EQ(io::latest_checkpoint(empty), "");
}

TEST(Checkpoint, PruneKeepsTheNewestComplete) {
  const std::string dir = scratch("prune");
  const auto at = [&](int k) { return dir + "/" + io::checkpoint_name(static_cast<std::uint64_t>(k)); };
  for (int k = 1; k <= 5; ++k) write_good<2>(at(k));
  on_root([&] {
    fs::copy_file(at(5), at(6) + ".tmp");
    std::ofstream(at(7)) << "damaged\n";
    fs::copy_file(at(5), dir + "/notes.h5");
  });
  on_root([&] { io::prune_checkpoints(dir, 0); });  // keep <= 0: nothing goes
  for (int k = 1; k <= 5; ++k) EXPECT_TRUE(fs::exists(at(k))) << k;
  on_root([&] { io::prune_checkpoints(dir, 2); });
  for (int k = 1; k <= 3; ++k) EXPECT_FALSE(fs::exists(at(k))) << k;
  for (int k = 4; k <= 5; ++k) EXPECT_TRUE(fs::exists(at(k))) << k;
  EXPECT_TRUE(fs::exists(at(7)));  // damaged but newer than the kept ones: left for a person
  EXPECT_TRUE(fs::exists(at(6) + ".tmp"));
  EXPECT_TRUE(fs::exists(dir + "/notes.h5"));
  EXPECT_EQ(io::latest_checkpoint(dir), at(5));
  on_root([&] { io::prune_checkpoints(dir, 1); });
  EXPECT_FALSE(fs::exists(at(4)));
  EXPECT_TRUE(fs::exists(at(5)));
  on_root([&] { io::prune_checkpoints(dir, 10); });  // more than there are
  EXPECT_TRUE(fs::exists(at(5)));
}

}  // namespace
