// A case: one YAML file with command-line overrides (--set key.path=value).
// Every key is declared once, in src/config/case_schema.cpp: its type, unit,
// default or derived default, range, enum words, whether length_scale scales
// it, and its doc text. That schema drives the parsing (type, range, unknown
// keys, the checks across keys; errors name the file, the line and the key
// path), the resolved parameters (defaults filled in, derived values such as
// the sound speed; written next to the run's output), cases/reference.yaml
// and docs/case_keys.md (`splitsph keys`). The members below hold the parsed
// values in SI units (lengths multiplied by length_scale); their defaults are
// the schema's, not the zeros they start with here.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "src/boundary_type.hpp"
#include "src/pair/params.hpp"

namespace sph {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The case's choices (their words: src/config/case_schema.cpp). Mapped to
/// the physics' own types in src/case_params.hpp; the pair terms' choices
/// are their own enums (src/pair/).
enum class RefinementMode { None, Dynamic };          ///< refinement.mode
enum class RefinementCriterion { Velocity, Zone };    ///< refinement.criterion
enum class SplitPattern { Aligned, RandomRotation };  ///< refinement.pattern
enum class DaughterDensity { Shepard, Linear };       ///< refinement.density
enum class NegativePressure { Allow, Clamp };         ///< fluid.negative_pressure
enum class InitialPressure { Hydrostatic, Zero };     ///< fluid.initial_pressure
enum class PartitionerChoice { Metis, Hilbert };      ///< decomposition.partitioner

/// A fluid block (blocks.N).
struct BlockSpec {
  enum class Shape { Rectangle, Circle } shape{};  ///< 3D: box, sphere
  enum class Layout { Lattice, Rings } layout{};
  std::vector<double> lower, upper;  ///< rectangle corners [m]
  std::vector<double> center;        ///< circle centre [m]
  double radius{};                   ///< circle radius [m]
  double dx{};                       ///< spacing [m]
  std::vector<double> velocity;      ///< initial velocity [m/s]
  int split{};                       ///< static splits: each quarters a particle (square, side dx/2), h/2
  int level{};                       ///< refinement level of the block's particles
};

/// A box of the zone criterion (refinement.zones.N).
struct ZoneSpec {
  std::vector<double> lower, upper;
};

/// A point probe (output.probes.points.N): pressure and velocity at a point.
struct PointProbeSpec {
  std::string name;              ///< [A-Za-z0-9_]+, unique: the CSV columns <name>_p, ...
  std::vector<double> position;  ///< [m], inside the tank (wall planes included)
};

struct CaseConfig {
  std::string name;
  std::string file;
  int dimension{};
  double length_scale{};  ///< metres per length unit of the case file (every length key is scaled)

  // tank: the box that holds the fluid; one boundary type per side
  std::vector<double> lower, upper;
  std::vector<std::array<BoundaryType, 2>> boundary;  ///< [axis][0 = min, 1 = max]

  // fluid and equation of state (Tait)
  double rho0{};
  double gamma{};
  double mach{};
  double reference_speed{};  ///< given or sqrt(2 g H) [m/s]
  double c0{};               ///< sound speed [m/s]
  InitialPressure initial_pressure{};
  NegativePressure negative_pressure{};
  double density_min{}, density_max{};  ///< blow-up bounds [kg/m^3]
  std::vector<double> gravity;

  double dx{};
  double h_over_dx{};

  /// The pair terms' parameters as the case gives them (viscosity,
  /// density_diffusion, wall_repulsion, particle_shifting, kernel_correction);
  /// src/case_params.hpp adds the wall planes and h/dx.
  PhysicsParams physics;

  double t_end{};
  double cfl{};
  std::uint64_t max_steps{};  ///< 0 = no limit

  std::vector<BlockSpec> blocks;

  struct Refinement {
    RefinementMode mode{};
    RefinementCriterion criterion{};
    double velocity_threshold{};
    std::vector<ZoneSpec> zones;
    double epsilon{}, alpha{};
    SplitPattern pattern{};
    DaughterDensity density{};
    std::uint64_t seed{};
    int max_level{};
    int every{};  ///< steps between refinement waves
    /// Coarsening (refinement.merge): siblings merged back into their parent.
    struct Merge {
      bool enabled{};
      double velocity_threshold{};  ///< merge below this |v| [m/s]
      int min_steps{};              ///< steps a whole group must have been calm
      int every{};                  ///< steps between merge waves
    } merge;
  } refinement;

  struct Output {
    double snapshot_every{};            ///< simulated seconds, 0 = off
    double checkpoint_every{};          ///< simulated seconds, 0 = off
    double checkpoint_wall_interval{};  ///< wall seconds between checkpoints, 0 = off
    int checkpoint_keep{};              ///< newest checkpoints kept
    bool checkpoint_at_end{};
    int diagnostics_every{};     ///< steps
    double progress_interval{};  ///< wall seconds between progress lines
    bool surge_front{};
    double surge_origin{}, surge_Z0{}, surge_H0{};
    std::vector<std::vector<double>> water_height;  ///< probe positions [m]: {x} in 2D, {x, y} in 3D
    std::vector<PointProbeSpec> points;             ///< point probes, in the order of the case
    int probes_every{};                             ///< steps between rows of the probes/*.csv files
  } output;

  struct Decomposition {
    double rebalance_trigger{};
    int block_cells{};      ///< neighbour cells per block edge
    int rebalance_every{};  ///< steps between imbalance checks, 0 = only after refinement waves
    PartitionerChoice partitioner{};
  } decomposition;

  /// run.max_memory_per_rank [bytes]: the memory a rank may use; 0 = the
  /// node's MemAvailable divided among the ranks on the node.
  double max_memory_per_rank{};

  YAML::Node resolved;  ///< every parameter as used (in the file's units), defaults included
};

/// Parses `path` with overrides "key.path=value" applied before validation.
/// Throws ConfigError naming the file, line and key.
CaseConfig load_case(const std::string& path, const std::vector<std::string>& overrides);
/// Same from a YAML text (tests); `name_for_errors` stands in for the file.
CaseConfig parse_case(const std::string& text, const std::string& name_for_errors,
                      const std::vector<std::string>& overrides);

/// YAML node to JSON text (for run.json).
std::string yaml_to_json(const YAML::Node& n, int indent = 0);

/// cases/reference.yaml as generated from the schema: every key with its
/// doc text, type, unit, default and range, and example values that make it
/// a valid case. Throws ConfigError when the schema lacks an example.
std::string case_reference_yaml();
/// docs/case_keys.md as generated from the schema: a table of every key.
std::string case_keys_markdown();

}  // namespace sph
