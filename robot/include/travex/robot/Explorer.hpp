#pragma once
// Exploration with simultaneous environment and traversability model learning (paper Algorithm 1)
// on a simulated clock: the modules run at the rates of the paper's Table 4 and the robot pursues
// the goals of every model, ordered by a GTSP (proposed), myopically (greedy), or only the spatial
// goals with reactive gaits (spatial-only).

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/core/Random.hpp"
#include "travex/learning/CostMeasurement.hpp"
#include "travex/learning/CostModelSet.hpp"
#include "travex/learning/DescriptorTable.hpp"
#include "travex/mapping/ColorOctree.hpp"
#include "travex/mapping/ElevationGrid.hpp"
#include "travex/mapping/SpatialGoals.hpp"
#include "travex/planning/CostMap.hpp"
#include "travex/planning/GoalSequencer.hpp"
#include "travex/robot/Controller.hpp"
#include "travex/robot/Simulator.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

enum class ExplorationMethod {
  Proposed,     ///< GTSP over spatial and cost-learning goals (Algorithm 1)
  Greedy,       ///< myopic: the cheapest goal next
  SpatialOnly,  ///< spatial goals only, reactive gaits; learns from what it walks over
};
/// @throws InvalidConfig for an unknown name.
[[nodiscard]] ExplorationMethod parseExplorationMethod(const std::string& name);
[[nodiscard]] const char* explorationMethodName(ExplorationMethod m);

/// Explorer settings (Explore.inc parameters) on top of the modules' own.
struct ExplorerOptions {
  ExplorationMethod method = ExplorationMethod::Proposed;
  Seconds max_time = 14400.0;           ///< [s] simulated-time bound (--max-time)
  double spatial_rate = 0.33;           ///< [Hz] spatial goal identification (Table 4)
  double learning_rate = 0.1;           ///< [Hz] cost learning and goal identification (Table 4)
  double planning_rate = 1.0;           ///< [Hz] goal sequencing and path planning (Table 4)
  double octree_rate = 1.0;             ///< [Hz] frames also inserted into the colour octree
  int max_sites_per_goal = 24;          ///< sites kept per cost goal for the GTSP
  Seconds no_progress_timeout = 900.0;  ///< [s] no goal reached and nothing walked → give up
  bool look_around_at_spatial_goals = true;  ///< turn in place once at every reached spatial goal
  /// After a goal-set change, keep the goal being pursued while the new set still holds it (a
  /// spatial goal within c_radius of its site, a cost or user goal with the same id and site)
  /// instead of sequencing afresh; the path to it is planned again on the new cost map.
  bool goal_commitment = true;
  Meters commitment_radius = 0.5;  ///< [m] c_radius: how far a kept spatial goal may move
  /// Before each plan, classify the cells mapped since the last learning round with the current
  /// terrain classes (GaitCostModel::classify) instead of leaving them at c_max until the next.
  bool classify_new_cells = true;
  /// With goal_commitment: keep a pursued spatial site whose representative moved beyond
  /// c_radius while the site itself still has information gain (and some spatial goal remains).
  bool keep_informative_site = true;
  /// Workers of the GTSP distance matrix (the spatial information gain takes the `threads`
  /// parameter through SpatialGoalOptions); 0 = one per hardware thread. The run does not
  /// depend on it.
  int threads = 1;
  /// [m] A goal counts as reached when the robot stands in its site's cell, or when its path
  /// follower has finished the path (not blocked) within this distance of the site's centre: a
  /// real robot's follower stops within its own tolerance of the last point.
  Meters goal_tolerance = 0.1;
  /// [s] 0: spatial goal identification runs inside step(). > 0: step() starts it on a
  /// background thread from a copy of the map and takes its goals up at the first step this long
  /// after (waiting then if it is not done), so an on-board step stays short; the run still
  /// depends only on the seed, not on the machine's speed.
  Seconds round_latency = 0.0;
  static ExplorerOptions fromParameters(const Parameters& p, ExplorationMethod method);
};

/// What an exploration did (summary.json of `travex explore`).
struct ExplorationResult {
  bool finished = false;
  std::string reason;
  Seconds exploration_time = 0.0;  ///< [s] simulated
  Meters path_length = 0.0;        ///< [m]
  double explored_area_m2 = 0.0;   ///< known cells inside the bounds × d²
  int spatial_goals_reached = 0;
  std::vector<int> cost_goals_reached;  ///< per gait
  std::vector<Seconds> gait_time;       ///< [s] per gait
  int stuck_events = 0;
  int bumps = 0;  ///< paths given up because the footprint was blocked (cell marked, replanned)
  std::size_t retired_goals = 0;  ///< spatial goals retired as unobservable (method-notes §9)
  int replans = 0;                ///< goal sequencing + path planning runs
  int dropped_sites = 0;          ///< unreachable goal sites dropped (with a reason)
  int unsampleable_sites = 0;     ///< cost-goal sites set aside: no room for the sampling motion
  std::vector<std::string> drop_reasons;  ///< first few reasons, for the summary
  std::size_t frames = 0;                 ///< sensor frames fused into the grid
  std::size_t points_sensed = 0;   ///< points those frames returned (hits; no-returns are dropped)
  std::size_t points_in_grid = 0;  ///< of them, those inside the map's grid
  /// Localisation jumps (MotionSample::relocalised, or a pose that moved more than two cells,
  /// or 6·sqrt(2)·localization_noise when that is more, beyond the distance walked), each of
  /// which restarted the cost measurement.
  int relocalisations = 0;
};

/// What the explorer knows of a place before it has seen any of it: the area its map covers, the
/// bounds its goals must lie in, and the robot's sensor (its kind and depth-noise model). A world
/// gives all three (of()); on a real robot they come from the operator's configuration.
struct ExplorationSite {
  std::string name;     ///< for messages and summaries (the world's name)
  GridGeometry extent;  ///< the area the map covers (the map uses its own cell_size)
  Bounds bounds;        ///< goals are pursued only inside (Algorithm 1)
  SensorSpec sensor;    ///< kind (look-around or not), range, depth noise (map-cell variances)
  [[nodiscard]] static ExplorationSite of(const World& world);
};

/// The parameters a robot and its site fix, as World::impliedParameters does for a world:
/// robot_radius (the robot's footprintRadius()), sensor_range (the site's sensor range) and
/// v_max (the fastest gait's max_speed, the unit of every cost). Set them before building an
/// Explorer on a robot: its constructor refuses parameters that contradict them.
[[nodiscard]] std::vector<std::pair<std::string, double>> impliedParameters(
    const RobotInterface& robot, const ExplorationSite& site);

/// Most cells an exploration map may have (every layer of the grid, the cost maps and the
/// viewshed's padding scale with it; 2·10⁷ cells take about 1.4 GB), as `travex map --max-cells`.
inline constexpr double kMaxExplorationCells = 2e7;

/// The exploration map's grid: the site's extent at `cell_size` [m].
/// @throws InvalidConfig naming cell_size when the grid would exceed kMaxExplorationCells
[[nodiscard]] GridGeometry explorationGeometry(const ExplorationSite& site, double cell_size);
/// The same for a world's site.
[[nodiscard]] GridGeometry explorationGeometry(const World& world, double cell_size);

/// Algorithm 1 on a robot: the simulator of a world, or any RobotInterface. Owns the map and the
/// models (and, given a world, the simulated robot).
///
/// Schedule per 0.05 s control step (Table 4): a sensor frame is fused into the elevation grid
/// when the sensor is due (its rate_hz; 5 Hz in the shipped worlds) and into the octree at
/// octree_rate; the cost measurement runs every step (20 Hz) for the gait in use; spatial goals
/// at 0.33 Hz; cost learning and goal identification at 0.1 Hz; goal sequencing and path
/// planning at 1 Hz, only after the goal set changed or a goal was reached. Deterministic for a
/// seed: the GTSP runs on an iteration budget. Not thread-safe; independent explorers may run in
/// parallel threads. The `threads` parameter shares the spatial information gain and the GTSP
/// distance matrix out among worker threads of step(); the run does not depend on it.
class Explorer {
 public:
  /// Explores `world` with its simulated robot (a Simulator seeded with `seed`).
  /// @throws InvalidInput when the world's start is not a valid robot position.
  Explorer(std::shared_ptr<const World> world, const Parameters& params, ExplorerOptions options,
           std::uint64_t seed);
  /// Explores `site` with `robot`, which must outlive the explorer (a real robot's driver, or a
  /// simulator the caller owns). The explorer calls only RobotInterface; step() advances it by
  /// one control period. No world: world() throws, and the outputs skip the evaluation.
  /// @throws InvalidConfig naming the site when its extent has no area, its bounds are empty or
  ///         miss the extent, its sensor's range or depth noise is not a positive finite value,
  ///         the robot reports no gait or a gait without a positive speed and turn rate, or
  ///         `params` contradict impliedParameters(robot, site); InvalidInput when the robot
  ///         stands outside the extent.
  Explorer(RobotInterface& robot, ExplorationSite site, const Parameters& params,
           ExplorerOptions options, std::uint64_t seed);

  /// Runs until finished, max_time, no reachable goal or no progress.
  /// @param progress called every simulated second with the simulated time [s] (the caller
  ///        throttles its printing: core's Progress prints at most four times a wall second)
  ExplorationResult run(const std::function<void(Seconds)>& progress = {});

  /// One control step. @return false once the exploration has ended (see result()).
  bool step();

  /// What the run did; filled in when it ends (step() returned false, or stop()).
  [[nodiscard]] const ExplorationResult& result() const { return result_; }
  /// Ends the run now with finished: false and `reason` (an operator's stop, a driver's fault),
  /// filling result() as an ending run does; step() then returns false. No effect once ended.
  void stop(const std::string& reason);
  /// [s] time since the explorer was built, on the robot's clock (whatever its origin: an epoch
  /// or uptime clock works). max_time, the summaries and path.csv count from here.
  [[nodiscard]] Seconds now() const { return robot_.now() - start_time_; }
  /// Whether the explorer has a world (its ground truth): the world constructor's.
  [[nodiscard]] bool hasWorld() const { return world_ != nullptr; }
  /// @throws Error when the explorer runs on a robot without a world (see hasWorld()).
  [[nodiscard]] const World& world() const;
  [[nodiscard]] const ExplorationSite& site() const { return site_; }
  [[nodiscard]] const Parameters& parameters() const { return params_; }
  [[nodiscard]] const ExplorerOptions& options() const { return options_; }
  [[nodiscard]] const mapping::ElevationGrid& grid() const { return grid_; }

  [[nodiscard]] const mapping::ColorOctree& octree() const { return octree_; }
  [[nodiscard]] const mapping::SpatialGoals& spatialGoals() const { return spatial_; }
  [[nodiscard]] const learning::CostModelSet& models() const { return models_; }
  [[nodiscard]] learning::CostModelSet& models() { return models_; }
  [[nodiscard]] RobotInterface& robot() { return robot_; }
  [[nodiscard]] const RobotInterface& robot() const { return robot_; }
  [[nodiscard]] const Controller& controller() const { return controller_; }
  /// The cost map of the last plan (the merged learned cost, Eqs. 12–13; for spatial-only,
  /// gait 0's learned cost alone).
  [[nodiscard]] const planning::CostMap& costMap() const { return cost_map_; }
  /// Valid robot positions of the last spatial update (1/0).
  [[nodiscard]] const Layer& validPositions() const { return valid_; }
  /// The robot's trajectory, one pose every 0.5 s, with its gait.
  [[nodiscard]] const std::vector<std::pair<Position2, GaitId>>& trajectory() const {
    return trajectory_;
  }
  /// [s] when each trajectory() pose was taken, on now()'s clock (0.5 s apart on the simulator;
  /// a real robot's late control period shows here).
  [[nodiscard]] const std::vector<Seconds>& trajectoryTimes() const { return trajectory_times_; }
  /// The goal the robot currently pursues (cell), if any.
  [[nodiscard]] std::optional<CellIndex> currentGoal() const;
  /// Whether the current goal is a cost goal, and of which gait.
  [[nodiscard]] std::optional<GaitId> currentGoalGait() const;
  /// Spatial goals Γ_P and cost goals Γ_C^g of the last updates.
  [[nodiscard]] const std::vector<CellIndex>& spatialGoalCells() const { return spatial_goals_; }
  /// The spatial information gain (Eq. 11) of the last update in which some cell still gained
  /// anything, and the time of the map it was computed on (a background round's start); empty
  /// and NaN before the first. At the end of a finished
  /// run the last update's gain is zero everywhere, so the figures show this one.
  [[nodiscard]] const Layer& lastInformativeGain() const { return last_informative_gain_; }
  [[nodiscard]] Seconds lastInformativeGainTime() const { return last_informative_gain_time_; }
  /// The same for gait `g`'s cost information gain (Eq. 23, per class): the layer of the last
  /// learning round after which some cell still gained anything, and its time; empty and NaN
  /// before the first.
  [[nodiscard]] const Layer& lastInformativeCostGain(GaitId g) const;
  [[nodiscard]] Seconds lastInformativeCostGainTime(GaitId g) const;
  [[nodiscard]] std::size_t costGoalCount() const;

  /// Adds a goal of the user's (an operator's point of interest): any one of `sites` is to be
  /// visited, like a spatial goal. Unreachable user goals are dropped with a reason.
  void addUserGoal(std::vector<CellIndex> sites);
  /// User goals still held (added, not yet reached or dropped).
  [[nodiscard]] std::size_t userGoalCount() const { return user_goals_.size(); }

  /// Background spatial rounds (round_latency > 0) that were not done when their goals were due,
  /// so that step() waited for them: on a real robot, a sign that round_latency is too short for
  /// its CPU. It depends on the machine's speed (a simulated clock runs faster than the wall's),
  /// so it is not part of result().
  [[nodiscard]] int lateRounds() const { return late_rounds_; }

  /// Forces the goal-set-changed flag (tests: a goal change must trigger a replan).
  void markGoalsChanged() { goals_changed_ = true; }

 private:
  struct Goal {
    std::int64_t id = 0;  ///< stable across replanning (warm start)
    bool spatial = true;  ///< spatial or user goal (no gait to sample)
    bool user = false;
    GaitId gait = 0;    ///< for cost goals
    int class_id = -1;  ///< for cost goals
    std::vector<CellIndex> sites;
  };

  Explorer(std::shared_ptr<const World> world, RobotInterface* robot, ExplorationSite site,
           const Parameters& params, ExplorerOptions options, std::uint64_t seed);

  void lookAroundAtStart();
  void mapFrame();
  void measureCost();
  struct Reached {
    CellIndex cell;
    float gain;
  };
  /// A spatial identification under way on a background thread (round_latency > 0).
  struct SpatialRound;
  void updateSpatialGoals();
  /// Valid robot positions reachable from the robot, inside the bounds: the candidates of a
  /// spatial identification (refreshes valid_).
  [[nodiscard]] Layer spatialCandidates();
  /// Identifies the spatial goals on `grid` with `spatial` and retires the `reached` goals whose
  /// gain did not fall (marking cells of `grid`). Touches no member: it runs on a background
  /// thread for round_latency > 0.
  static std::vector<CellIndex> identifySpatialGoals(mapping::SpatialGoals& spatial,
                                                     mapping::ElevationGrid& grid,
                                                     const Layer& candidates,
                                                     const std::array<double, 4>& bounds,
                                                     const std::vector<Reached>& reached);
  /// Takes up an identification's goals and candidates, made on the map of `mapped_at` [s];
  /// goals other than the held ones are a goal-set change.
  void adoptSpatialGoals(std::vector<CellIndex> goals, Layer candidates, Seconds mapped_at);
  /// Starts a background round, or takes up the pending one once its time has come.
  void runSpatialRound(Seconds t);
  /// The grid's descriptors, brought up to date (the 9-bin colour-histogram descriptors
  /// ta(ν), Section 4.2).
  [[nodiscard]] learning::DescriptorTable currentDescriptors();
  void updateCostModels();
  /// Descriptors and class assignment of the cells mapped since the last one (classify_new_cells).
  void classifyNewCells();
  void plan();
  /// Sends the controller along `cells` (their centres).
  void followCells(const std::vector<CellIndex>& cells);
  /// The goal of `goals` that continues `previous` (goal_commitment), or -1.
  [[nodiscard]] int continuedGoal(const Goal& previous, const CellIndex& previous_site,
                                  const std::vector<Goal>& goals, CellIndex& site) const;
  void checkGoalReached();
  bool checkTermination();
  void end(bool finished, const std::string& reason);
  [[nodiscard]] CellIndex robotCell() const;
  [[nodiscard]] std::vector<Goal> currentGoals() const;
  [[nodiscard]] std::vector<Layer> gaitCosts();
  void refreshValid();
  void checkBlocked();

  std::shared_ptr<const World> world_;  ///< null on a robot without a world
  ExplorationSite site_;
  Parameters params_;
  ExplorerOptions options_;
  std::uint64_t seed_;
  GridGeometry geometry_;
  std::array<double, 4> bounds_{};
  std::unique_ptr<Simulator> owned_sim_;  ///< the world's simulated robot, if the explorer owns it
  RobotInterface& robot_;
  Seconds start_time_ = 0.0;  ///< [s] robot_.now() when the explorer was built
  Seconds last_motion_stamp_ = -std::numeric_limits<double>::infinity();
  Controller controller_;
  mapping::ElevationGrid grid_;

  mapping::ColorOctree octree_;
  mapping::SpatialGoals spatial_;
  learning::CostModelSet models_;
  learning::CostMeasurement measurement_;
  planning::GoalSequence previous_plan_;
  planning::CostMap cost_map_;
  Rng learning_rng_;
  Ticker spatial_tick_, learning_tick_, planning_tick_, octree_tick_, trajectory_tick_;

  Layer valid_;
  Layer last_site_mask_;  ///< reachable valid positions of the last spatial update
  std::vector<CellIndex> known_centers_;
  std::vector<CellIndex> spatial_goals_;
  Layer last_informative_gain_;
  Seconds last_informative_gain_time_ = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<Layer, Seconds>> last_informative_cost_gain_;  ///< per gait
  std::vector<std::pair<std::int64_t, std::vector<CellIndex>>> user_goals_;
  std::int64_t next_user_goal_ = 0;
  std::vector<std::vector<CellIndex>> last_goal_signature_;
  bool goals_changed_ = true;
  bool goal_reached_ = false;
  bool spatial_ready_ = false, models_ready_ = false;
  bool descriptors_stale_ = false;  ///< a frame was mapped since the descriptors were computed
  std::optional<Goal> current_;
  CellIndex current_site_ = CellIndex::Zero();
  bool sampling_ = false;
  bool looking_around_ = false;
  bool spatial_stale_ = false;  ///< a spatial goal was reached since the last identification
  std::vector<Reached> reached_spatial_;
  std::shared_ptr<SpatialRound> spatial_round_;  ///< the pending background round, if any
  int late_rounds_ = 0;
  /// Per gait, the linear indices of cost-goal sites whose forward sampling had no room to walk:
  /// they are no longer offered as sites of that gait's goals.
  std::vector<std::set<std::int64_t>> unsampleable_;
  Seconds last_progress_ = 0.0;
  Meters last_length_ = 0.0;
  int failed_plans_ = 0;
  Seconds blocked_since_ = -1.0;   ///< when the robot began pushing against an obstacle, or < 0
  std::vector<CellIndex> bumped_;  ///< cells found blocked by the footprint: obstacles for planning
  bool goalless_plan_ = false;     ///< the last failed plan had no goal at all (not unreachable)
  bool ended_ = false;
  ExplorationResult result_;
  std::vector<std::pair<Position2, GaitId>> trajectory_;
  std::vector<Seconds> trajectory_times_;
  Position2 last_motion_position_ = Position2::Constant(std::numeric_limits<double>::quiet_NaN());
  /// [m] how far a pose may move beyond the distance walked before it counts as a localisation
  /// jump: two cells, or 6·sqrt(2)·localization_noise when that is more.
  Meters jump_slack_ = 0.0;
  std::vector<int> prev_cost_goals_;
};

}  // namespace travex::robot
