#pragma once
// Benchmark tours (paper Section 5, Table 5): the robot visits a world's waypoints in order with a
// navigator — the learned model (costs and gaits, Algorithm 4), the flat-cost baseline (Eq. 5,
// reactive gaits), gait selection (the baseline's route, the model's gaits) or the oracle (the
// world's true map and costs: what a perfect model would drive with the same planner, the
// reference for the others).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

enum class Navigator {
  Learned,        ///< plans with the learned costs, gait by Algorithm 4
  Baseline,       ///< flat cost (Eq. 5), reactive gaits
  GaitSelection,  ///< the baseline's flat-cost route, gaits from the learned model
  Oracle,         ///< the world's true geometry and per-gait costs, gait by Algorithm 4
};
/// @throws InvalidConfig for an unknown name.
[[nodiscard]] Navigator parseNavigator(const std::string& name);
[[nodiscard]] const char* navigatorName(Navigator n);

/// What a navigator needs of a learned model: the map's passability and the per-gait planning
/// costs ĉ_{C^g} (Algorithm 10) on the map's grid.
struct NavigationModel {
  GridGeometry geometry;
  Layer passability;               ///< π of the explored map (NaN unknown)
  std::vector<std::string> gaits;  ///< gait names, in the world's order
  std::vector<Layer> gait_costs;   ///< per gait, NaN where the model has no prediction
  std::string world;               ///< name of the world it was learned on (empty: not recorded)

  /// Writes DIR/navigation.yaml (geometry, gaits, files) and one float32 TIFF per layer
  /// (passability.tif, cost_<gait>.tif; row 0 at the top, NaN unknown), each atomically.
  void save(const std::filesystem::path& dir) const;
  /// @throws InvalidInput when DIR lacks a readable model.
  static NavigationModel load(const std::filesystem::path& dir);
};

/// The model a perfect learner would hold (Navigator::Oracle): the world's grid and geometric
/// passability, and per gait and cell the cost a measurement there would give on average, Eq. 20
/// of the relative cost v_max / v (v: the gait's speed on the cell's terrain, without the speed
/// noise), capped at cost_max (Algorithm 10); NaN where the gait cannot walk (obstacles).
[[nodiscard]] NavigationModel trueNavigationModel(const World& world, const Parameters& params);

struct TourResult {
  std::vector<Seconds> segments;  ///< [s] per reached segment
  Seconds total = 0.0;            ///< [s]
  Meters path_length = 0.0;       ///< [m]
  int stuck_events = 0;
  int bumps = 0;  ///< paths given up against an obstacle the model's map did not show
  bool reached = true;
  int failed_segment = -1;  ///< 0-based segment that could not be completed
  std::string reason;       ///< why, when not reached
  std::vector<std::pair<Position2, GaitId>> trajectory;  ///< every 0.5 s
};

struct TourOptions {
  Seconds segment_timeout = 3600.0;  ///< [s] a segment taking longer is not reached
  int replans = 5;                   ///< replans of a segment after its path ended elsewhere
  static TourOptions fromParameters(const Parameters& p);
};

/// What driveTour refuses before it drives: learned/gait-selection without a model or the oracle
/// with one (InvalidConfig); a model of other gaits than the world's, a tour of fewer than 2
/// points, or a model whose map does not hold every waypoint (InvalidInput). Cheap, so that a
/// command can refuse before it touches its output folder.
void checkTourInputs(const World& world, const Tour& tour, Navigator navigator,
                     const NavigationModel* model);

/// Drives `tour` on `world` with `navigator`. Without a model, plans on the world's true
/// geometric passability (a perfect spatial map with no cost knowledge). Deterministic for a seed.
/// @throws InvalidConfig / InvalidInput as checkTourInputs (the oracle plans on
///         trueNavigationModel()).
[[nodiscard]] TourResult driveTour(std::shared_ptr<const World> world, const Tour& tour,
                                   Navigator navigator, const NavigationModel* model,
                                   const Parameters& params, std::uint64_t seed);

}  // namespace travex::robot
