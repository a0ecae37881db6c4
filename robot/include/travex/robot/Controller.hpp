#pragma once
// Navigation on the robot (paper Algorithm 4 and Section 5): follow a path, choose the gait by the
// learned per-gait costs (argmin_g of the footprint max of ĉ_{C^g}, Eq. 12–13) or reactively, the
// stuck reflex, and the forward sampling motion of Algorithm 1 (lines 12–15).

#include <deque>
#include <functional>
#include <optional>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/robot/RobotInterface.hpp"

namespace travex::robot {

/// The stuck condition (world-format.md "Stuck"): the mean walking speed over the last Δt of
/// walking is below `threshold` (v_max / c_max). Turning and standing pause the window; being
/// blocked by an obstacle counts as walking at speed 0. The window holds whole control steps and
/// is full once they cover Δt.
class StuckDetector {
 public:
  StuckDetector(Seconds window, MetersPerSecond threshold)
      : window_(window), threshold_(threshold) {}
  /// Adds the walking part of a control step.
  void add(const MotionSample& s);
  void reset();
  /// Whether the samples cover the whole window.
  [[nodiscard]] bool full() const { return time_ + 1e-9 >= window_; }
  /// [m/s] distance / time over the window (0 when empty).
  [[nodiscard]] MetersPerSecond meanSpeed() const { return time_ > 0 ? dist_ / time_ : 0.0; }
  [[nodiscard]] bool stuck() const { return full() && meanSpeed() < threshold_; }
  [[nodiscard]] MetersPerSecond threshold() const { return threshold_; }

 private:
  Seconds window_;
  MetersPerSecond threshold_;
  std::deque<std::pair<Seconds, Meters>> steps_;
  Seconds time_ = 0.0;
  Meters dist_ = 0.0;
};

/// Drives a RobotInterface along a path, choosing gaits.
///
/// Gait each control step, in priority order:
///  1. an enforced gait (forward sampling, or enforceGait()): held, no reflex;
///  2. the stuck reflex: when stuck (StuckDetector with Δt = cost_window, threshold v_max/c_max),
///     switch to the next gait ((g + 1) mod |G|: fast → tall with the paper's gaits) for
///     fallback_duration, then back to the policy — repeatedly ("fast by default, tall when stuck
///     for Δt_fallback, then fast again"); the window restarts at every gait change, so the next
///     detection needs a full Δt with the new gait;
///  3. the policy: Reactive = the default gait 0 (the baseline); CostModel = Algorithm 4 line 6,
///     argmin_g max_{ν' ∈ δ(r_robot, ν_robot)} ĉ_{C^g}(ν') on the cost grid (NaN ignored; ties
///     and a robot with no known cost under its footprint take the lower / default gait).
/// Call update() once per control step, before the robot advances. Statistics count the motion
/// samples the robot reports (stuck events, time per gait while not idle, walked length).
class Controller {
 public:
  struct Options {
    Seconds cost_window = 5.0;         ///< Δt [s], the stuck window
    double cost_max = 20.0;            ///< c_max
    MetersPerSecond v_max = 0.05;      ///< v_max [m/s]; stuck below v_max / c_max
    Seconds fallback_duration = 30.0;  ///< Δt_fallback [s]
    Seconds sample_duration = 30.0;    ///< Δt_sample [s]
    Meters robot_radius = 0.25;        ///< r_robot [m], the footprint of the gait choice (Eq. 12)
    bool stuck_reflex = true;          ///< off only for experiments
    /// Reads cost_window, cost_max, v_max, fallback_duration, sample_duration, robot_radius.
    static Options fromParameters(const Parameters& p);
  };

  enum class Policy { Reactive, CostModel };

  /// @param robot borrowed; must outlive the controller
  Controller(RobotInterface& robot, Options options);

  /// Follows `path` (cell centres, map frame) from the next control step on.
  void follow(const std::vector<Position2>& path);
  /// Stops the robot and any forward sampling.
  void stop();

  /// Baseline gait policy: the default gait plus the stuck reflex.
  void useReactiveGaits();
  /// Learned gait policy from per-gait cost predictions ĉ_{C^g} (index = GaitId) on `geometry`,
  /// which may differ from the world grid. The footprint max (Eq. 12) is precomputed here.
  /// @throws InvalidInput when the number of layers differs from the robot's gaits or a layer's
  ///         size differs from geometry.
  void useCostModel(const std::vector<Layer>& gait_costs, const GridGeometry& geometry);
  /// Learned gait policy from a ready per-cell walking-gait layer (e.g. planning::CostMap::
  /// walkingGait(); -1 = no preference → default gait).
  void useWalkingGaitLayer(const IntLayer& gait, const GridGeometry& geometry);
  [[nodiscard]] Policy policy() const { return policy_; }

  /// Enforces a gait (Algorithm 4 lines 3–4) or releases it (nullopt).
  void enforceGait(std::optional<GaitId> gait);
  [[nodiscard]] std::optional<GaitId> enforcedGait() const { return enforced_; }

  /// Forward sampling motion (Algorithm 1 lines 13–15): walk straight ahead along the current
  /// heading with `gait` enforced for `duration` (default sample_duration), stopping early at
  /// the exploration `bounds` (the robot's centre stays inside), where `allowed` (e.g. the map's
  /// valid robot positions) turns false, or when blocked by an obstacle. When it ends the robot
  /// stops and the gait is released. When the way ahead has no room for one cost observation
  /// (2·cost_window at the gait's max_speed, or the whole motion if shorter), the robot first
  /// turns in place to the nearest of 16 headings with that room (or the most room). Returns the
  /// length [m] of the straight path commanded (0: nothing to sample).
  Meters startForwardSampling(GaitId gait, const Bounds& bounds,
                              const std::function<bool(const Position2&)>& allowed = {},
                              std::optional<Seconds> duration = std::nullopt);
  [[nodiscard]] bool samplingActive() const { return sampling_; }

  /// One control step of decisions: accounts the robot's last motion, ends sampling / fallback,
  /// runs the reflex and sets the gait.
  void update();

  /// The gait the policy (3.) would pick at the robot's current pose.
  [[nodiscard]] GaitId policyGait() const;
  [[nodiscard]] bool inFallback() const { return fallback_; }
  [[nodiscard]] bool pathFinished() const { return robot_.remainingPathPoints() == 0; }
  [[nodiscard]] int stuckEvents() const { return stuck_events_; }
  /// [s] time with each gait while the robot was not idle (turning included).
  [[nodiscard]] const std::vector<Seconds>& gaitTimes() const { return gait_time_; }
  /// [m] distance walked.
  [[nodiscard]] Meters pathLength() const { return path_length_; }
  [[nodiscard]] const StuckDetector& stuckDetector() const { return stuck_; }
  [[nodiscard]] const Options& options() const { return options_; }

 private:
  void setRobotGait(GaitId g);
  void endSampling();

  RobotInterface& robot_;
  Options options_;
  StuckDetector stuck_;
  Policy policy_ = Policy::Reactive;
  GridGeometry cost_geometry_;
  IntLayer walking_gait_;  // per cell of cost_geometry_, -1 = none
  std::optional<GaitId> enforced_;
  bool fallback_ = false;
  GaitId fallback_gait_ = 0;
  Seconds fallback_until_ = 0.0;
  bool sampling_ = false;
  Seconds sampling_until_ = 0.0;
  Seconds sampling_start_ = 0.0;     ///< when the sampling motion was commanded
  Seconds sampling_duration_ = 0.0;  ///< Δt_sample of the current motion
  bool sampling_walking_ = false;    ///< the robot has walked since the motion was commanded
  Seconds last_stamp_ = -1.0;
  int stuck_events_ = 0;
  std::vector<Seconds> gait_time_;
  Meters path_length_ = 0.0;
};

/// Cell centres of `g` along the straight segment from → to, 8-connected (one cell per step of
/// the larger axis), ending at the cell of `to` (its centre).
[[nodiscard]] std::vector<Position2> straightLinePath(const GridGeometry& g, const Position2& from,
                                                      const Position2& to);

}  // namespace travex::robot
