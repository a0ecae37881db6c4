#pragma once
// The simulated world: the ground truth of a scenario, read from a world folder exactly as
// /work/shared/docs/world-format.md specifies (world.yaml + color.png, elevation.png,
// terrain.png), or built in memory by a generator and written back to such a folder.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/core/Types.hpp"

namespace travex::robot {

/// A world whose footprint fits nowhere (no valid robot position for a default start): bad
/// input, told apart so that WorldBuilder can say what it built instead.
class NoValidRobotPosition : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// One walking gait (paper Table 2). Only max_speed and turn_rate enter the simulation.
struct Gait {
  std::string name;                   ///< e.g. "fast"
  MetersPerSecond max_speed = 0.0;    ///< [m/s] maximum forward speed, > 0
  std::optional<Seconds> cycle;       ///< [s] gait cycle duration (descriptive, for reports)
  std::optional<Meters> step_height;  ///< [m] step height (descriptive, for reports)
  double turn_rate = 0.5;             ///< [rad/s] turning in place, > 0 (world-format default 0.5)
};

/// One terrain type: its id in terrain.png and the fraction of each gait's max_speed it allows.
struct TerrainType {
  int id = 0;  ///< value in terrain.png, 0..255
  std::string name;
  std::vector<double> speed;  ///< per gait (index = GaitId): fraction of max_speed in [0, 1]
};

enum class SensorType { Pinhole, Ring };

/// σ_z(d) = a + b (d − c)² [m] (RealSense-like depth noise model).
struct DepthNoise {
  double a = 0.0, b = 0.0, c = 0.0;
  [[nodiscard]] double sigma(double d) const { return a + b * (d - c) * (d - c); }
};

/// The robot's exteroceptive sensor (world.yaml `robot.sensor`).
struct SensorSpec {
  SensorType type = SensorType::Pinhole;
  Meters range = 2.5;          ///< [m] r_sensor, > 0
  double rate_hz = 5.0;        ///< [Hz] frame rate, > 0
  Meters mount_height = 0.30;  ///< [m] above the ground under the robot's centre
  // Pinhole only:
  double hfov_deg = 87.0;                 ///< [deg] horizontal field of view, in (0, 180)
  double vfov_deg = 58.0;                 ///< [deg] vertical field of view, in (0, 180)
  int width = 424;                        ///< [px] rays per row
  int height = 240;                       ///< [px] rows
  double pitch_deg = 25.0;                ///< [deg] downward tilt of the optical axis
  std::optional<DepthNoise> depth_noise;  ///< none = exact ranges
};

struct RobotSpec {
  Meters footprint_radius = 0.25;  ///< [m] r_robot
  SensorSpec sensor;
};

/// Axis-aligned rectangle in the map frame [m].
struct Bounds {
  double xmin = 0, ymin = 0, xmax = 0, ymax = 0;
  [[nodiscard]] bool contains(const Position2& p) const {
    return p.x() >= xmin && p.x() <= xmax && p.y() >= ymin && p.y() <= ymax;
  }
};

/// A named benchmark tour: the robot starts at the first point and visits the rest in order.
struct Tour {
  std::string name;
  std::vector<Position2> points;  ///< [m] map frame
};

/// Everything of world.yaml. Optional keys hold their world-format defaults after loading
/// (start, bounds, images); `has_start` / `has_bounds` say whether the file gave them.
struct WorldSpec {
  std::string name;
  double resolution = 0.05;              ///< [m] per pixel, d_ν
  Position2 origin = Position2::Zero();  ///< [m] lower-left image corner
  double elevation_scale = 0.001;        ///< [m] per elevation.png unit, > 0
  double elevation_offset = 0.0;         ///< [m]
  std::string color_image = "color.png";
  std::string elevation_image = "elevation.png";
  std::string terrain_image = "terrain.png";
  std::vector<Gait> gaits;  ///< first = default gait
  std::vector<TerrainType> terrains;
  double speed_noise = 0.0;  ///< relative std of the realised speed, in [0, 1/3)
  RobotSpec robot;
  bool has_start = false;
  Pose2 start;  ///< default: valid position nearest the image centre
  bool has_bounds = false;
  Bounds bounds;                  ///< default: the whole image
  std::string profile = "small";  ///< small | large | real
  YAML::Node parameters;          ///< overrides by cli.md names (may be null)
  std::vector<Tour> tours;        ///< in file order
  YAML::Node extra;               ///< free-form `extra:` (may be null)
};

/// The ground truth of a scenario.
///
/// Invariants: every layer has the size of geometry() (ix along +x, iy = 0 at the bottom; images
/// are flipped once when loading/saving); every terrain id in terrainIds() is declared; every
/// terrain has a speed per gait; start and every tour point are valid robot positions.
/// Geometric passability (Eq. 7–9): a cell whose step to any 8-neighbour exceeds
/// obstacle_roughness is an obstacle (0), else passable (1). A valid robot position is a cell whose
/// footprint disc (cells with centre within footprint_radius, planning::discOffsets) lies inside
/// the images and overlaps no obstacle cell. Outside the images everything is an obstacle.
/// Value type: copyable; loading is O(cells · footprint disc).
class World {
 public:
  World() = default;

  /// Loads a world folder (world-format.md).
  /// @param dir folder holding world.yaml and its images
  /// @param obstacle_roughness [m] ρ_obstacle for the geometric truth; default: the world's
  ///        `parameters: obstacle_roughness`, else the Table 3 value of its profile (as
  ///        validate_world.py does)
  /// @throws InvalidInput naming the file and the problem for every error world-format.md lists
  ///         (missing/unknown key, mismatched image sizes, undeclared terrain id, missing gait
  ///         speed, paletted/colour terrain.png, 8-bit elevation.png, invalid start or tour point,
  ///         a ring sensor with pinhole-only keys…); InvalidConfig for a bad `parameters:` entry.
  static World load(const std::filesystem::path& dir,
                    std::optional<double> obstacle_roughness = std::nullopt);

  /// Builds a world in memory (generators, tests) with the same validation as load().
  /// @param color     per cell (linear index iy·width + ix), width·height entries
  /// @param elevation [m] per cell
  /// @param terrain   terrain id per cell
  /// @param source    name used in error messages
  /// @throws InvalidInput as load().
  static World create(WorldSpec spec, std::vector<Rgb8> color, Layer elevation, IntLayer terrain,
                      const std::string& source = "<memory>",
                      std::optional<double> obstacle_roughness = std::nullopt);

  /// Writes world.yaml and the three images to `dir` (created if missing), each atomically.
  /// Elevation is quantised to elevation.png units. @throws InvalidInput when an elevation does
  /// not fit the 16-bit range or a file cannot be written.
  void save(const std::filesystem::path& dir) const;

  [[nodiscard]] const WorldSpec& spec() const { return spec_; }
  [[nodiscard]] const std::string& name() const { return spec_.name; }
  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const std::vector<Gait>& gaits() const { return spec_.gaits; }
  [[nodiscard]] const std::vector<TerrainType>& terrains() const { return spec_.terrains; }
  [[nodiscard]] const RobotSpec& robot() const { return spec_.robot; }
  [[nodiscard]] const SensorSpec& sensor() const { return spec_.robot.sensor; }
  [[nodiscard]] const Pose2& start() const { return spec_.start; }
  [[nodiscard]] const Bounds& bounds() const { return spec_.bounds; }
  [[nodiscard]] const std::vector<Tour>& tours() const { return spec_.tours; }
  /// @throws InvalidInput when the world has no tour of that name.
  [[nodiscard]] const Tour& tour(const std::string& name) const;
  [[nodiscard]] Profile profile() const { return parseProfile(spec_.profile); }
  /// The world's `parameters:` node (null when absent), for the CLI's precedence.
  [[nodiscard]] const YAML::Node& parameters() const { return spec_.parameters; }
  [[nodiscard]] double speedNoise() const { return spec_.speed_noise; }
  /// [m] ρ_obstacle the geometric truth was computed with.
  [[nodiscard]] double obstacleRoughness() const { return obstacle_roughness_; }
  /// Folder the world was loaded from (empty for an in-memory world).
  [[nodiscard]] const std::filesystem::path& folder() const { return folder_; }
  /// "crc32:" and 8 hex digits over the bytes of world.yaml and its three images, as load()
  /// read them: what `experiment --resume` compares besides the name, so that a run made before
  /// the world was edited (a terrain's speed, a tour) is not kept. Empty for a world built in
  /// memory (create()).
  [[nodiscard]] const std::string& digest() const { return digest_; }

  /// [m] surface elevation per cell.
  [[nodiscard]] const Layer& elevation() const { return elevation_; }
  /// Terrain id (terrain.png value) per cell.
  [[nodiscard]] const IntLayer& terrainIds() const { return terrain_ids_; }
  /// Index into terrains() per cell.
  [[nodiscard]] const IntLayer& terrainIndex() const { return terrain_index_; }
  /// Colour per cell, linear index iy·width + ix.
  [[nodiscard]] const std::vector<Rgb8>& colors() const { return color_; }
  [[nodiscard]] Rgb8 color(int ix, int iy) const { return color_[geometry_.linear(ix, iy)]; }
  /// Geometric passability π: 1 passable, 0 obstacle (Eq. 9 on the true elevation).
  [[nodiscard]] const Layer& passability() const { return passability_; }
  /// Valid robot positions: 1 valid, 0 not.
  [[nodiscard]] const Layer& validPositions() const { return valid_; }

  /// Whether p lies in the images and its cell is a valid robot position.
  [[nodiscard]] bool isValidRobotPosition(const Position2& p) const;
  /// [m] elevation of the cell containing p, or nullopt outside the images.
  [[nodiscard]] std::optional<double> elevationAt(const Position2& p) const;
  /// [m/s] gait.max_speed × terrains[id].speed[gait] of a cell (0 outside the images).
  [[nodiscard]] MetersPerSecond speed(GaitId gait, int ix, int iy) const;
  [[nodiscard]] MetersPerSecond speedAt(GaitId gait, const Position2& p) const;
  /// [m/s] the largest gait max_speed (v_max).
  [[nodiscard]] MetersPerSecond maxSpeed() const;
  /// Index of the gait called `name`, or nullopt.
  [[nodiscard]] std::optional<GaitId> gaitIndex(const std::string& name) const;

  /// Parameters the world implies (cli.md precedence): cell_size = resolution, robot_radius =
  /// footprint_radius, sensor_range = sensor range, v_max = the fastest gait's max_speed.
  [[nodiscard]] std::vector<std::pair<std::string, double>> impliedParameters() const;

  /// Relative traversability per cell: max over gaits of speed / v_max in [0, 1]; 0 on obstacles.
  [[nodiscard]] Layer relativeTraversability() const;

  /// Writes the colour image (as color.png) to `file`, atomically.
  void writeColorPreview(const std::filesystem::path& file) const;
  /// Writes relative traversability as gray (light = easier), obstacles black, and the bounds
  /// outlined in red, to `file`, atomically.
  void writeTraversabilityPreview(const std::filesystem::path& file) const;

 private:
  void finish(const std::string& source, std::optional<double> obstacle_roughness);

  WorldSpec spec_;
  GridGeometry geometry_;
  std::filesystem::path folder_;
  std::string digest_;
  std::vector<Rgb8> color_;
  Layer elevation_;
  IntLayer terrain_ids_, terrain_index_;
  Layer passability_, valid_;
  double obstacle_roughness_ = 0.25;
};

/// Geometric passability of an elevation layer (Eq. 7–9): 0 where the step to any 8-neighbour
/// inside the grid exceeds `obstacle_roughness`, else 1.
[[nodiscard]] Layer geometricPassability(const Layer& elevation, double obstacle_roughness);

}  // namespace travex::robot
