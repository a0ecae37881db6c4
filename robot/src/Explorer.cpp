#include "travex/robot/Explorer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <system_error>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/learning/DescriptorTable.hpp"
#include "travex/perception/NoiseModel.hpp"
#include "travex/planning/Footprint.hpp"
#include "travex/planning/GridPlanner.hpp"
#include "travex/robot/Bump.hpp"

namespace travex::robot {

ExplorationMethod parseExplorationMethod(const std::string& name) {
  if (name == "proposed") return ExplorationMethod::Proposed;
  if (name == "greedy") return ExplorationMethod::Greedy;
  if (name == "spatial-only") return ExplorationMethod::SpatialOnly;
  throw InvalidConfig("--method: '" + name + "' is not one of proposed|greedy|spatial-only");
}

const char* explorationMethodName(ExplorationMethod m) {
  switch (m) {
    case ExplorationMethod::Proposed:
      return "proposed";
    case ExplorationMethod::Greedy:
      return "greedy";
    case ExplorationMethod::SpatialOnly:
      return "spatial-only";
  }
  return "?";
}

ExplorerOptions ExplorerOptions::fromParameters(const Parameters& p, ExplorationMethod method) {
  ExplorerOptions o;
  o.method = method;
  o.max_time = p.get("max_time");
  o.spatial_rate = p.get("spatial_goal_rate");
  o.learning_rate = p.get("learning_rate");
  o.planning_rate = p.get("planning_rate");
  o.octree_rate = p.get("octree_rate");
  o.max_sites_per_goal = p.getInt("max_sites_per_goal");
  o.no_progress_timeout = p.get("no_progress_timeout");
  o.look_around_at_spatial_goals = p.getInt("look_around_at_goals") != 0;
  o.goal_commitment = p.getInt("goal_commitment") != 0;
  o.commitment_radius = p.get("cluster_radius");
  o.classify_new_cells = p.getInt("classify_new_cells") != 0;
  o.keep_informative_site = p.getInt("keep_informative_site") != 0;
  o.threads = p.getInt("threads");
  o.goal_tolerance = p.get("goal_tolerance");
  o.round_latency = p.get("round_latency");
  return o;
}

ExplorationSite ExplorationSite::of(const World& world) {
  return {world.name(), world.geometry(), world.bounds(), world.sensor()};
}

GridGeometry explorationGeometry(const ExplorationSite& site, double cell_size) {
  // The map covers the world's images at the map's own resolution (everything outside the
  // images is an obstacle that is never observed, world-format.md).
  const GridGeometry& w = site.extent;
  const double width = std::ceil(w.sizeX() / cell_size - 1e-9);
  const double height = std::ceil(w.sizeY() / cell_size - 1e-9);
  if (!(width * height <= kMaxExplorationCells))
    throw InvalidConfig("parameter 'cell_size' = " + formatNumber(cell_size) +
                        " m gives a map of " + formatNumber(width) + " x " + formatNumber(height) +
                        " cells over world '" + site.name + "', more than " +
                        formatNumber(kMaxExplorationCells) + "; use a larger cell_size");
  GridGeometry g;
  g.resolution = cell_size;
  g.origin = w.origin;
  g.width = static_cast<int>(width);
  g.height = static_cast<int>(height);
  return g;
}

GridGeometry explorationGeometry(const World& world, double cell_size) {
  return explorationGeometry(ExplorationSite::of(world), cell_size);
}

namespace {

/// True when some cell of `gain` is positive (NaN = unknown is not).
bool anyGain(const Layer& gain) {
  return std::any_of(gain.data(), gain.data() + gain.size(), [](float v) { return v > 0.0f; });
}

/// Height variance of each simulated return (method-notes §1): σ_p² = Σ_k R_zk² σ_k² with the
/// sensor frame's optical axis taken along each point's own ray, so that the same model serves
/// the pinhole camera and the ring sensor: σ_p² = u_z² σ_z(d)² + (1 − u_z²) σ_lat(d)², u the unit
/// ray direction, d the range. Decision: the world's depth_noise coefficients with the lateral
/// term of elevation_mapping's realsense_d435.yaml. A sensor without depth_noise has none
/// (world-format.md: "omit for none"), so its returns get a constant floor σ_h = 5 mm that keeps
/// the Kalman filter well-conditioned. Until this rule such a sensor (courtyard-large's ring) was
/// mapped with the D435 model, σ_h ≈ 0.1 m at 9 m, and the viewshed's 2σ tolerance then let
/// every far turf tuft be "seen through": goals gained from cells the exact ring could never see,
/// and one run reached 137 spatial goals and retired 93.
std::vector<float> simulatedHeightVariances(const perception::ColoredCloud& cloud,
                                            const SensorSpec& sensor) {
  if (!sensor.depth_noise) return std::vector<float>(cloud.size(), 0.005f * 0.005f);
  perception::DepthNoiseModel::Options o;
  o.a = sensor.depth_noise->a;
  o.b = sensor.depth_noise->b;
  o.c = sensor.depth_noise->c;
  const perception::DepthNoiseModel model(o);
  std::vector<float> v(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d r = cloud.points[i] - cloud.sensor_origin;
    const double d = std::max(r.norm(), 1e-3);
    const double uz2 = (r.z() / d) * (r.z() / d);
    const double sz = model.axialSigma(d), sl = model.lateralSigma(d);
    v[i] = static_cast<float>(uz2 * sz * sz + (1.0 - uz2) * sl * sl);
  }
  return v;
}

/// The spatial goal options of a world's exploration. Decision: the 2σ_h blocker tolerance of
/// method-notes §2 keeps sensor noise on smooth ground from hiding what lies beyond; a sensor
/// without depth_noise maps the surface exactly (σ_h is then only the filter's floor), so its
/// viewshed uses the mapped heights as they are (blocker_sigmas = 0). With the tolerance, the
/// exact ring's shadow behind a 1.5 cm turf mat was predicted 40 % shorter than it is.
mapping::SpatialGoalOptions spatialOptions(const Parameters& params, const SensorSpec& sensor) {
  auto o = mapping::SpatialGoalOptions::fromParameters(params);
  if (!sensor.depth_noise) o.blocker_sigmas = 0.0;
  return o;
}

std::vector<std::string> gaitNames(const std::vector<Gait>& gaits) {
  std::vector<std::string> names;
  for (const auto& g : gaits) names.push_back(g.name);
  return names;
}

/// Each gait's GP prior mean (gait_prior; CostModelSet's idealGaitCost), or none (the shared one).
std::vector<double> gaitPriors(const std::vector<Gait>& gaits, const Parameters& p) {
  std::vector<double> priors;
  if (p.getInt("gait_prior") == 0) return priors;
  for (const auto& g : gaits)
    priors.push_back(learning::idealGaitCost(p.get("v_max"), g.max_speed, p.get("cost_high")));
  return priors;
}

}  // namespace

Explorer::Explorer(std::shared_ptr<const World> world, const Parameters& params,
                   ExplorerOptions options, std::uint64_t seed)
    : Explorer(world, nullptr, ExplorationSite::of(*world), params, options, seed) {}

namespace {

/// The site and robot an explorer without a world is given, checked before anything is built.
ExplorationSite checkedSite(ExplorationSite site, const RobotInterface& robot,
                            const Parameters& params) {
  const std::string what = "exploration site '" + site.name + "': ";
  const GridGeometry& e = site.extent;
  if (!(e.resolution > 0.0) || e.width <= 0 || e.height <= 0 || !e.origin.allFinite())
    throw InvalidConfig(what + "its extent has no area");
  const Bounds& b = site.bounds;
  if (!(b.xmin < b.xmax && b.ymin < b.ymax))
    throw InvalidConfig(what + "its bounds are empty (need xmin < xmax and ymin < ymax)");
  const double ex0 = e.origin.x(), ey0 = e.origin.y();
  const double ex1 = ex0 + e.width * e.resolution, ey1 = ey0 + e.height * e.resolution;
  if (b.xmax <= ex0 || b.xmin >= ex1 || b.ymax <= ey0 || b.ymin >= ey1)
    throw InvalidConfig(what + "its bounds miss its extent (" + formatNumber(ex0) + ", " +
                        formatNumber(ey0) + " to " + formatNumber(ex1) + ", " + formatNumber(ey1) +
                        "): no goal could lie inside them");
  const SensorSpec& sensor = site.sensor;
  if (!(sensor.range > 0.0) || !std::isfinite(sensor.range))
    throw InvalidConfig(what + "its sensor's range must be > 0 m, got " +
                        formatNumber(sensor.range));
  if (const auto& n = sensor.depth_noise)
    if (!(n->a >= 0.0 && n->b >= 0.0 && n->c >= 0.0) || !std::isfinite(n->a + n->b + n->c))
      throw InvalidConfig(what + "its sensor's depth_noise a, b, c must be finite and >= 0");
  if (robot.gaits().empty()) throw InvalidConfig(what + "the robot reports no gait");
  for (const Gait& g : robot.gaits())
    if (!(g.max_speed > 0.0) || !std::isfinite(g.max_speed) || !(g.turn_rate > 0.0) ||
        !std::isfinite(g.turn_rate))
      throw InvalidConfig(what + "the robot's gait '" + g.name +
                          "' needs a positive max_speed and turn_rate, got " +
                          formatNumber(g.max_speed) + " m/s and " + formatNumber(g.turn_rate) +
                          " rad/s");
  if (!e.cellAt(robot.pose().position))
    throw InvalidInput(what + "the robot's position " + formatNumber(robot.pose().position.x()) +
                       ", " + formatNumber(robot.pose().position.y()) + " lies outside its extent");
  // Decision: the parameters a world implies are copied from it (World::impliedParameters); a
  // robot's driver sets them itself, so a value that contradicts the robot is refused rather
  // than explored with (a smaller robot_radius plans through gaps the robot does not fit, a
  // longer sensor_range seeks views the sensor cannot give, another v_max rescales every cost).
  // A larger robot_radius (a safety margin) and a shorter sensor_range are allowed.
  for (const auto& [name, value] : impliedParameters(robot, site)) {
    const double set = params.get(name);
    const bool ok = name == "robot_radius"   ? set >= value - 1e-9
                    : name == "sensor_range" ? set <= value + 1e-9
                                             : std::abs(set - value) <= 1e-9 * value;
    if (!ok)
      throw InvalidConfig(what + "parameter " + name + " = " + formatNumber(set) +
                          " contradicts the robot's " + formatNumber(value) +
                          " (set it from robot::impliedParameters(robot, site))");
  }
  return site;
}

}  // namespace

Explorer::Explorer(RobotInterface& robot, ExplorationSite site, const Parameters& params,
                   ExplorerOptions options, std::uint64_t seed)
    : Explorer(nullptr, &robot, checkedSite(std::move(site), robot, params), params, options,
               seed) {}

std::vector<std::pair<std::string, double>> impliedParameters(const RobotInterface& robot,
                                                              const ExplorationSite& site) {
  double v_max = 0.0;
  for (const Gait& g : robot.gaits()) v_max = std::max(v_max, g.max_speed);
  return {{"robot_radius", robot.footprintRadius()},
          {"sensor_range", site.sensor.range},
          {"v_max", v_max}};
}

void Explorer::stop(const std::string& reason) {
  if (!ended_) end(false, reason);
}

Explorer::Explorer(std::shared_ptr<const World> world, RobotInterface* robot, ExplorationSite site,
                   const Parameters& params, ExplorerOptions options, std::uint64_t seed)
    : world_(std::move(world)),
      site_(std::move(site)),
      params_(params),
      options_(options),
      seed_(seed),
      geometry_(explorationGeometry(site_, params.get("cell_size"))),
      owned_sim_(robot ? nullptr
                       : std::make_unique<Simulator>(world_, seed,
                                                     SimulatorOptions::fromParameters(params))),
      robot_(robot ? *robot : *owned_sim_),
      start_time_(robot_.now()),
      controller_(robot_, Controller::Options::fromParameters(params)),
      grid_(geometry_, mapping::ElevationGridOptions::fromParameters(params)),

      octree_(params.get("cell_size")),
      spatial_(spatialOptions(params, site_.sensor)),
      models_(gaitNames(robot_.gaits()), geometry_,
              learning::GaitCostModelOptions::fromParameters(params),
              gaitPriors(robot_.gaits(), params)),
      measurement_(geometry_, learning::CostMeasurementOptions::fromParameters(params)),
      learning_rng_(makeRng(seed, "learning")),
      spatial_tick_(options.spatial_rate),
      learning_tick_(options.learning_rate),
      planning_tick_(options.planning_rate),
      octree_tick_(options.octree_rate),
      trajectory_tick_(2.0),
      // Two cells, or more under the simulator's localisation noise: independent per step, it
      // moves two poses apart by a Rayleigh distance of scale sqrt(2) sigma, which passes 6 of
      // those once in 10^8 steps (two cells at sigma = cell / 2 were passed every 55 steps).
      jump_slack_(std::max(2.0 * geometry_.resolution,
                           6.0 * std::sqrt(2.0) * params.get("localization_noise"))) {
  const auto& b = site_.bounds;
  bounds_ = {b.xmin, b.ymin, b.xmax, b.ymax};
  result_.cost_goals_reached.assign(robot_.gaits().size(), 0);
  prev_cost_goals_.assign(robot_.gaits().size(), -1);
  if (options_.method == ExplorationMethod::SpatialOnly) controller_.useReactiveGaits();

  // The robot stands on its footprint: those cells count as known (method-notes §9), at the
  // elevation under the robot (it knows its own height above the ground it stands on).
  const CellIndex c = robotCell();
  known_centers_.push_back(c);
  const double z = robot_.groundElevation();
  for (const auto& o : planning::discOffsets(params.get("robot_radius"), geometry_.resolution)) {
    const CellIndex k = c + o;
    if (geometry_.contains(k)) grid_.assumeKnown(k, static_cast<float>(z));
  }
  lookAroundAtStart();
}

const World& Explorer::world() const {
  if (!world_) throw Error("explorer on site '" + site_.name + "' has no world (a robot's run)");
  return *world_;
}

CellIndex Explorer::robotCell() const { return geometry_.cellOf(robot_.pose().position); }

void Explorer::lookAroundAtStart() {
  // Algorithm 1 starts with an empty map; a pitched camera does not see the ground under the
  // robot, so it turns in place once to look around (method-notes §9).
  robot_.turnInPlace(2.0 * M_PI);
  looking_around_ = true;
}

void Explorer::addUserGoal(std::vector<CellIndex> sites) {
  if (sites.empty()) throw InvalidInput("user goal: no sites");
  user_goals_.emplace_back((std::int64_t{2} << 40) + next_user_goal_++, std::move(sites));
  goals_changed_ = true;
}

std::optional<CellIndex> Explorer::currentGoal() const {
  if (!current_) return std::nullopt;
  return current_site_;
}

std::optional<GaitId> Explorer::currentGoalGait() const {
  if (!current_ || current_->spatial) return std::nullopt;
  return current_->gait;
}

std::size_t Explorer::costGoalCount() const { return models_.goalCount(); }

const Layer& Explorer::lastInformativeCostGain(GaitId g) const {
  static const Layer kNone;
  const auto i = static_cast<std::size_t>(g);
  return i < last_informative_cost_gain_.size() ? last_informative_cost_gain_[i].first : kNone;
}

Seconds Explorer::lastInformativeCostGainTime(GaitId g) const {
  const auto i = static_cast<std::size_t>(g);
  return i < last_informative_cost_gain_.size() ? last_informative_cost_gain_[i].second
                                                : std::numeric_limits<double>::quiet_NaN();
}

void Explorer::mapFrame() {
  perception::ColoredCloud cloud = robot_.sense();
  ++result_.frames;
  if (cloud.empty()) return;
  // A driver's frame in another frame, or without colour, would map garbage or learn nothing.
  if (cloud.frame != "map")
    throw InvalidInput("robot sensor: a frame's points are in frame '" + cloud.frame +
                       "'; the explorer needs them in the map frame (perception::transformCloud)");
  if (!cloud.hasColor())
    throw InvalidInput(
        "robot sensor: a frame has no colours; the terrain descriptors (9-bin "
        "colour histograms, Section 4.2) need one per point");
  if (cloud.colors.size() != cloud.size())
    throw InvalidInput("robot sensor: a frame has " + std::to_string(cloud.size()) +
                       " points but " + std::to_string(cloud.colors.size()) + " colours");
  const auto variances = simulatedHeightVariances(cloud, site_.sensor);
  result_.points_sensed += cloud.size();
  result_.points_in_grid += grid_.addCloud(cloud, variances);
  descriptors_stale_ = true;
  // The colour octree is the 3-D record of the map (written as map/octomap.ot); it is fed at
  // octree_rate with discretized ray insertion, the grid at the sensor rate.
  if (octree_tick_.due(now())) octree_.insertCloud(cloud, site_.sensor.range, true);
}

void Explorer::measureCost() {
  const MotionSample& m = robot_.lastMotion();
  if (m.stamp <= last_motion_stamp_)
    throw InvalidInput("robot: lastMotion().stamp " + formatNumber(m.stamp, 12) +
                       " s is not after the previous step's " +
                       formatNumber(last_motion_stamp_, 12) +
                       " s; it must be the robot's time at the end of each control period");
  last_motion_stamp_ = m.stamp;
  // A localisation jump (a relocalisation, a loop closure) moves the pose without walking: Eq. 19
  // would divide the window's time by a path the robot never walked. Decision: the driver says
  // so (relocalised), and a pose that moved more than jump_slack_ beyond the distance walked is
  // taken as a jump too (a real robot's walking odometry gives `distance`). The window restarts
  // at the new pose.
  const bool jumped = m.relocalised ||
                      (last_motion_position_.allFinite() &&
                       (m.pose.position - last_motion_position_).norm() > m.distance + jump_slack_);
  last_motion_position_ = m.pose.position;
  if (jumped) {
    measurement_.reset();
    ++result_.relocalisations;
  }
  // Every step is passed on; CostMeasurement's window pauses while the robot stands or turns
  // (walking = false), so standing still measures nothing.
  learning::CostSample s;
  s.time = m.stamp;
  s.p_map = m.pose.position;
  s.gait = m.gait;
  s.walking = m.state == MotionState::Walking || m.state == MotionState::Blocked;
  if (auto obs = measurement_.addSample(s))
    if (geometry_.contains(obs->cell)) (void)models_.insertMeasurement(*obs);  // novel or not
}

void Explorer::refreshValid() {
  grid_.updatePassability(params_.get("obstacle_roughness"));
  known_centers_.back() = robotCell();
  if (known_centers_.size() == 1) known_centers_.push_back(robotCell());
  if (bumped_.empty()) {
    valid_ = planning::validRobotPositions(grid_.passability(), geometry_,
                                           params_.get("robot_radius"), known_centers_);
    return;
  }
  Layer passability = grid_.passability();
  for (const auto& c : bumped_) passability(c.x(), c.y()) = 0.0f;
  valid_ = planning::validRobotPositions(passability, geometry_, params_.get("robot_radius"),
                                         known_centers_);
}

void Explorer::checkBlocked() {
  // Decision (the paper is silent): a robot pushing against an obstacle the map does not show
  // (an edge seen too coarsely, a wall top never observed) gives the path up after
  // kBlockedTimeout, marks the cells it touches (RobotInterface::contacts) as obstacles for
  // planning, and plans again; without this it pushes until no_progress_timeout.
  constexpr Seconds kBlockedTimeout = 2.0;
  if (robot_.motionState() != MotionState::Blocked || controller_.samplingActive()) {
    blocked_since_ = -1.0;
    return;
  }
  if (blocked_since_ < 0.0) blocked_since_ = now();
  if (now() - blocked_since_ < kBlockedTimeout) return;
  blocked_since_ = -1.0;
  for (const auto& c : bumpedCells(robot_, geometry_, params_.get("robot_radius")))
    bumped_.push_back(c);
  ++result_.bumps;
  current_.reset();
  controller_.stop();
  goal_reached_ = true;  // plan again at the next planning tick
}

Layer Explorer::spatialCandidates() {
  refreshValid();
  // Candidates: valid robot positions reachable from the robot (method-notes §3 step 1, §9).
  const planning::CostMap flat =
      planning::CostMap::flat(valid_, geometry_, planning::CostMapOptions::fromParameters(params_));
  const planning::GridPlanner planner(flat);
  Layer candidates = planner.reachableMask(robotCell());
  // Only sites inside the world's bounds are goals (the issue; Figure 6's "area where the robot
  // should explore"), for the spatial and, through last_site_mask_, the cost models. Paths may
  // still cross the margin outside them.
  for (int iy = 0; iy < geometry_.height; ++iy)
    for (int ix = 0; ix < geometry_.width; ++ix) {
      const Position2 c = geometry_.center(ix, iy);
      if (c.x() < bounds_[0] || c.y() < bounds_[1] || c.x() > bounds_[2] || c.y() > bounds_[3])
        candidates(ix, iy) = 0.0f;
    }
  return candidates;
}

std::vector<CellIndex> Explorer::identifySpatialGoals(mapping::SpatialGoals& spatial,
                                                      mapping::ElevationGrid& grid,
                                                      const Layer& candidates,
                                                      const std::array<double, 4>& bounds,
                                                      const std::vector<Reached>& reached) {
  std::vector<CellIndex> goals = spatial.identify(grid, candidates, bounds);
  // A reached goal whose gain did not fall (an obstacle top taller than the sensor, a hole under
  // an overhang) is retired: the viewpoint, and the unknown cells it had a clear line to, which
  // are marked unobservable (method-notes §9; SpatialGoals::retire says how it narrows §9).
  bool retired = false;
  std::vector<CellIndex> done;
  for (const auto& r : reached) {
    if (std::any_of(done.begin(), done.end(),
                    [&](const CellIndex& c) { return (c == r.cell).all(); }))
      continue;  // reached twice between two identifications
    const float now_gain = spatial.informationGain()(r.cell.x(), r.cell.y());
    if (std::isfinite(now_gain) && now_gain > 0.f && now_gain >= 0.9f * r.gain) {
      spatial.retire(r.cell, grid);
      done.push_back(r.cell);
      retired = true;
    }
  }
  if (retired) goals = spatial.identify(grid, candidates, bounds);
  return goals;
}

void Explorer::adoptSpatialGoals(std::vector<CellIndex> goals, Layer candidates,
                                 Seconds mapped_at) {
  if (goals.size() != spatial_goals_.size() ||
      !std::equal(goals.begin(), goals.end(), spatial_goals_.begin(),
                  [](const CellIndex& a, const CellIndex& b) { return (a == b).all(); }))
    goals_changed_ = true;
  spatial_goals_ = std::move(goals);
  const Layer& gain = spatial_.informationGain();
  if (anyGain(gain)) {
    last_informative_gain_ = gain;
    last_informative_gain_time_ = mapped_at;
  }
  result_.retired_goals = spatial_.retiredCount();
  spatial_ready_ = true;
  spatial_stale_ = false;
  last_site_mask_ = std::move(candidates);
}

void Explorer::updateSpatialGoals() {
  Layer candidates = spatialCandidates();
  std::vector<CellIndex> goals =
      identifySpatialGoals(spatial_, grid_, candidates, bounds_, reached_spatial_);
  reached_spatial_.clear();
  adoptSpatialGoals(std::move(goals), std::move(candidates), now());
}

struct Explorer::SpatialRound {
  Seconds due = 0.0;        ///< [s] now() at which the goals are taken up
  Seconds mapped_at = 0.0;  ///< [s] now() of the map the round identifies on
  mapping::ElevationGrid grid;
  mapping::SpatialGoals spatial;
  Layer candidates;
  std::vector<Reached> reached;
  std::vector<CellIndex> goals;
  std::future<void> done;  ///< last member: destroyed first, it waits for the worker
};

void Explorer::runSpatialRound(Seconds t) {
  // Decision (docs/decisions/explorer.md, "Rounds off the control step"): with round_latency > 0
  // the identification sees the map of the step that starts it and its goals arrive
  // round_latency later on the robot's clock, whatever the CPU: a seed gives one run. Reached
  // goals and the retirement check travel with the round; goals reached while it runs wait for
  // the next one.
  if (spatial_round_) {
    if (t + 1e-9 < spatial_round_->due) return;
    // Taken out first: a worker's error, rethrown by get(), leaves no spent round behind.
    const std::shared_ptr<SpatialRound> round = std::move(spatial_round_);
    SpatialRound& r = *round;
    if (r.done.wait_for(std::chrono::seconds(0)) != std::future_status::ready) ++late_rounds_;
    r.done.get();  // waits if the worker is late; rethrows its error
    const Layer& marked = r.grid.unobservable();
    for (int iy = 0; iy < marked.cols(); ++iy)
      for (int ix = 0; ix < marked.rows(); ++ix)
        if (marked(ix, iy) > 0.5f) grid_.markUnobservable(CellIndex(ix, iy));
    spatial_ = std::move(r.spatial);
    // A goal reached while the round ran looked around where the round's goals near it would
    // look: those within c_radius of it wait for the next round, which sees what it saw.
    std::vector<CellIndex> goals = std::move(r.goals);
    const double r2 = std::pow(options_.commitment_radius / geometry_.resolution, 2) + 1e-9;
    for (const auto& reached : reached_spatial_)
      goals.erase(std::remove_if(goals.begin(), goals.end(),
                                 [&](const CellIndex& c) {
                                   const CellIndex d = c - reached.cell;
                                   return static_cast<double>(d.x()) * d.x() +
                                              static_cast<double>(d.y()) * d.y() <=
                                          r2;
                                 }),
                  goals.end());
    const bool reached_meanwhile = !reached_spatial_.empty();
    adoptSpatialGoals(std::move(goals), std::move(r.candidates), r.mapped_at);
    spatial_stale_ = reached_meanwhile;
    return;
  }
  if (looking_around_ || !spatial_tick_.due(t)) return;
  // The candidates first: spatialCandidates() brings the grid's passability up to date, which
  // the viewshed reads (obstacle cells block rays), so the copy must be taken after it.
  Layer candidates = spatialCandidates();
  auto round = std::make_shared<SpatialRound>(SpatialRound{t + options_.round_latency,
                                                           now(),
                                                           grid_,
                                                           spatial_,
                                                           std::move(candidates),
                                                           std::move(reached_spatial_),
                                                           {},
                                                           {}});
  reached_spatial_.clear();
  SpatialRound* r = round.get();
  const std::array<double, 4> bounds = bounds_;
  auto work = [r, bounds] {
    r->goals = identifySpatialGoals(r->spatial, r->grid, r->candidates, bounds, r->reached);
  };
  try {
    r->done = std::async(std::launch::async, work);
  } catch (const std::system_error&) {
    r->done = std::async(std::launch::deferred, work);  // no thread: the round runs when due
  }
  spatial_round_ = std::move(round);
}

learning::DescriptorTable Explorer::currentDescriptors() {
  grid_.updateDescriptors(params_.get("hist_radius"));
  descriptors_stale_ = false;
  std::vector<Layer> bins;
  bins.reserve(mapping::kDescriptorBins);
  for (int k = 0; k < mapping::kDescriptorBins; ++k) bins.push_back(grid_.descriptor(k));
  return learning::DescriptorTable::fromLayers(geometry_, bins);
}

void Explorer::updateCostModels() {
  const auto table = currentDescriptors();
  const Layer* mask = last_site_mask_.size() > 0 ? &last_site_mask_ : nullptr;
  models_.update(table, learning_rng_, mask);
  models_ready_ = true;
  // Kept for the figures only (a finished run ends with no cost gain anywhere).
  last_informative_cost_gain_.resize(models_.size(),
                                     {Layer(), std::numeric_limits<double>::quiet_NaN()});
  for (std::size_t g = 0; g < models_.size(); ++g) {
    Layer gain = models_.model(static_cast<GaitId>(g)).informationGainLayer();
    if (anyGain(gain)) last_informative_cost_gain_[g] = {std::move(gain), now()};
  }
  if (options_.method != ExplorationMethod::SpatialOnly)
    controller_.useCostModel(gaitCosts(), geometry_);
}

void Explorer::classifyNewCells() {
  if (!options_.classify_new_cells || !models_ready_ || !descriptors_stale_) return;
  models_.classify(currentDescriptors());
  if (options_.method != ExplorationMethod::SpatialOnly)
    controller_.useCostModel(gaitCosts(), geometry_);
}

std::vector<Layer> Explorer::gaitCosts() {
  std::vector<Layer> costs;
  for (std::size_t g = 0; g < models_.size(); ++g)
    costs.push_back(models_.model(static_cast<GaitId>(g)).planningCost());
  return costs;
}

std::vector<Explorer::Goal> Explorer::currentGoals() const {
  std::vector<Goal> goals;
  for (const auto& c : spatial_goals_)
    goals.push_back(Goal{geometry_.linear(c), true, false, 0, -1, {c}});
  for (const auto& [id, sites] : user_goals_) goals.push_back(Goal{id, true, true, 0, -1, sites});
  if (options_.method == ExplorationMethod::SpatialOnly) return goals;
  for (std::size_t g = 0; g < models_.size(); ++g)
    for (const auto& cg : models_.model(static_cast<GaitId>(g)).goals()) {
      const std::int64_t id = (std::int64_t{1} << 40) + (static_cast<std::int64_t>(g) << 32) +
                              static_cast<std::int64_t>(cg.class_id);
      Goal goal{id, false, false, static_cast<GaitId>(g), cg.class_id, {}};
      for (const auto& c : cg.sites)
        if (g >= unsampleable_.size() || unsampleable_[g].count(geometry_.linear(c)) == 0)
          goal.sites.push_back(c);
      if (goal.sites.empty()) continue;
      const int cap = options_.max_sites_per_goal;
      if (cap > 0 && static_cast<int>(goal.sites.size()) > cap) {
        // Keep an evenly spaced subset (the lattice order is spatial), so the GTSP stays small.
        std::vector<CellIndex> kept;
        const double step = static_cast<double>(goal.sites.size()) / cap;
        for (int i = 0; i < cap; ++i)
          kept.push_back(goal.sites[static_cast<std::size_t>(std::floor(i * step))]);
        goal.sites = std::move(kept);
      }
      goals.push_back(std::move(goal));
    }
  return goals;
}

void Explorer::plan() {
  ++result_.replans;
  refreshValid();
  classifyNewCells();
  const auto cm_options = planning::CostMapOptions::fromParameters(params_);
  // Proposed and greedy plan on the learned merged cost (Eqs. 12–13) and walk Algorithm 4's gaits.
  // Decision (docs/decisions/explorer.md): spatial-only plans on the learned cost of the gait its
  // reactive controller walks (gait 0, Controller::policyGait) — it cannot choose the cheaper
  // gait Eq. 13's minimum assumes — so once it has been stuck on a terrain it routes around it,
  // and what it learns is what its routes happen to cross (the paper's Figure 8F/G: its maps
  // after runs that avoided or traversed the rough terrain).
  std::vector<Layer> costs = gaitCosts();
  if (options_.method == ExplorationMethod::SpatialOnly) costs.resize(1);
  cost_map_ = planning::CostMap::fromGaitCosts(costs, valid_, geometry_, cm_options);
  const planning::GridPlanner planner(cost_map_);
  const std::vector<Goal> goals = currentGoals();
  // A plan while a goal is being pursued is a goal-set change (a reached or blocked goal resets
  // current_ first).
  const std::optional<Goal> previous = current_;
  const CellIndex previous_site = current_site_;
  current_.reset();
  if (options_.goal_commitment && previous) {
    // Decision (docs/decisions/explorer.md, "Goal commitment"): the goal set changes at every
    // identification (0.33 Hz), its representatives move as the map grows, and a fresh GTSP
    // over nearly equal tours flips its first goal: on courtyard-large spatial-only walked back
    // and forth between the west and the east goals, 433 m in 1897 s (206 m in 1027 s with
    // commitment). While the pursued goal is still in the set, the robot keeps it and only its
    // path is replanned.
    CellIndex site;
    const int k = continuedGoal(*previous, previous_site, goals, site);
    if (k >= 0) {
      const planning::PathResult path = planner.aStar(robotCell(), site);
      if (path.found()) {
        current_ = goals[static_cast<std::size_t>(k)];
        current_site_ = site;
        failed_plans_ = 0;
        goalless_plan_ = false;
        followCells(path.cells);
        return;
      }
    }
  }
  if (goals.empty() && spatial_stale_) {
    controller_.stop();  // the last goal was just reached: wait for the next identification
    return;
  }
  if (goals.empty()) {
    // No goal to pursue, yet the run has not ended: the models are not learned (too few
    // measured cells) or every site of their goals was set aside. Five such plans end the run.
    ++failed_plans_;
    goalless_plan_ = true;
    controller_.stop();
    return;
  }
  // Sites: the robot first, then every goal's sites (a cell shared by two goals is two sites).
  std::vector<CellIndex> sites{robotCell()};
  std::vector<planning::SequencerGoal> sets;
  for (const auto& g : goals) {
    planning::SequencerGoal s;
    s.id = g.id;
    for (const auto& c : g.sites) {
      s.sites.push_back(static_cast<int>(sites.size()));
      sites.push_back(c);
    }
    sets.push_back(std::move(s));
  }
  Eigen::MatrixXd D = planner.distanceMatrix(sites, options_.threads);
  // Decision (the paper is silent): the robot's first leg also pays for turning in place towards
  // the site (straight-line bearing; the hexapod turns before it walks), in the same units as
  // Eq. 4 (a cost of 1 per metre is walking at v_max, so t seconds cost t·v_max). Without it the
  // sequencer ignores the robot's heading: on courtyard-small the proposed method spent 493 s of
  // its exploration turning or standing against greedy's 392 s (docs/results.md).
  {
    const Pose2 pose = robot_.pose();
    const Gait& gait = robot_.gaits()[static_cast<std::size_t>(robot_.gait())];
    const double v_max = params_.get("v_max");
    for (Eigen::Index j = 1; j < D.cols(); ++j) {
      if (!std::isfinite(D(0, j))) continue;
      const Position2 d = geometry_.center(sites[static_cast<std::size_t>(j)]) - pose.position;
      if (d.norm() < 0.5 * geometry_.resolution) continue;
      const double turn = std::abs(wrapAngle(std::atan2(d.y(), d.x()) - pose.yaw));
      D(0, j) += turn / gait.turn_rate * v_max;
    }
  }
  planning::GoalSequencerOptions so = planning::GoalSequencerOptions::fromParameters(params_);
  so.method = options_.method == ExplorationMethod::Greedy ? planning::SequencerMethod::Greedy
                                                           : planning::SequencerMethod::Gtsp;
  so.time_limit_s = 0.0;  // iteration budget only: a seed reproduces the run on any machine
  so.seed = seed_ + static_cast<std::uint64_t>(result_.replans);
  const planning::GoalSequence seq = planning::GoalSequencer(so).plan(
      D, sets, previous_plan_.order.empty() ? nullptr : &previous_plan_);
  previous_plan_ = seq;
  result_.dropped_sites += static_cast<int>(seq.dropped.size());
  for (const auto& d : seq.dropped) {
    if (result_.drop_reasons.size() < 10) result_.drop_reasons.push_back(d.reason);
    // A user goal that cannot be reached is given up (reported); model goals come back from
    // their models when the map changes.
    user_goals_.erase(std::remove_if(user_goals_.begin(), user_goals_.end(),
                                     [&](const auto& u) { return u.first == d.id; }),
                      user_goals_.end());
  }
  if (seq.order.empty()) {
    ++failed_plans_;
    goalless_plan_ = false;
    controller_.stop();
    return;
  }
  failed_plans_ = 0;
  goalless_plan_ = false;
  const auto& first = seq.order.front();
  current_ = goals[static_cast<std::size_t>(first.goal)];
  current_site_ = sites[static_cast<std::size_t>(first.site)];
  const planning::PathResult path = planner.aStar(robotCell(), current_site_);
  if (!path.found()) {
    ++failed_plans_;
    goalless_plan_ = false;
    current_.reset();
    controller_.stop();
    return;
  }
  followCells(path.cells);
}

void Explorer::followCells(const std::vector<CellIndex>& cells) {
  std::vector<Position2> points;
  points.reserve(cells.size());
  for (const auto& c : cells) points.push_back(geometry_.center(c));
  controller_.follow(points);
}

int Explorer::continuedGoal(const Goal& previous, const CellIndex& previous_site,
                            const std::vector<Goal>& goals, CellIndex& site) const {
  if (previous.spatial && !previous.user) {
    // Spatial goals are singletons whose representative moves: the nearest within c_radius.
    const double r = options_.commitment_radius / geometry_.resolution;
    int best = -1;
    double best_d2 = r * r + 1e-9;
    for (std::size_t i = 0; i < goals.size(); ++i) {
      if (!goals[i].spatial || goals[i].user) continue;
      const CellIndex d = goals[i].sites.front() - previous_site;
      const double d2 = static_cast<double>(d.x()) * d.x() + static_cast<double>(d.y()) * d.y();
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = static_cast<int>(i);
      }
    }
    if (best >= 0) {
      site = goals[static_cast<std::size_t>(best)].sites.front();
      return best;
    }
    // Decision (docs/decisions/explorer.md, "Keeping an informative site"): the representative
    // of the last unknown patch can jump more than c_radius at every identification while the
    // robot, slow on turf, is still on its way; on courtyard-small seed 2 it was sent back and
    // forth for 541 s. While the pursued site itself still sees unknown cells (Eq. 11 > 0), the
    // robot keeps it, arrives, looks around, and the goal clears or is retired.
    if (!options_.keep_informative_site) return -1;
    const float gain = spatial_.informationGain()(previous_site.x(), previous_site.y());
    if (!(std::isfinite(gain) && gain > 0.0f)) return -1;
    for (std::size_t i = 0; i < goals.size(); ++i)
      if (goals[i].spatial && !goals[i].user) {
        site = previous_site;
        return static_cast<int>(i);
      }
    return -1;
  }
  // Cost and user goals keep their ids: the same goal, if it still offers the same site.
  for (std::size_t i = 0; i < goals.size(); ++i) {
    if (goals[i].id != previous.id) continue;
    for (const auto& c : goals[i].sites)
      if ((c == previous_site).all()) {
        site = c;
        return static_cast<int>(i);
      }
    return -1;
  }
  return -1;
}

void Explorer::checkGoalReached() {
  if (!current_) return;
  bool at_site = (robotCell() == current_site_).all();
  // A real robot's path follower stops within its own tolerance of the last point, which may be
  // in the next cell; the simulated hexapod always ends in the last point's cell.
  if (!at_site && controller_.pathFinished() && robot_.motionState() != MotionState::Blocked)
    at_site =
        (robot_.pose().position - geometry_.center(current_site_.x(), current_site_.y())).norm() <=
        options_.goal_tolerance;
  if (!at_site && !controller_.pathFinished()) return;
  if (!at_site) {
    // The path ended elsewhere (blocked): plan again.
    current_.reset();
    goal_reached_ = true;
    return;
  }
  if (current_->spatial) last_progress_ = now();  // a cost goal progresses by walking
  if (current_->user) {
    const std::int64_t id = current_->id;
    user_goals_.erase(std::remove_if(user_goals_.begin(), user_goals_.end(),
                                     [&](const auto& u) { return u.first == id; }),
                      user_goals_.end());
  } else if (current_->spatial) {
    ++result_.spatial_goals_reached;
    reached_spatial_.push_back(
        {current_site_, spatial_.informationGain()(current_site_.x(), current_site_.y())});
    // A reached goal is done until the next identification says otherwise: without this the
    // next plan (1 Hz) picked it again at zero distance and "reached" it again, the robot stood
    // until the 0.33 Hz identification, and the count tripled (a ring does not look around to
    // bridge the gap). The end condition waits for that identification.
    const CellIndex site = current_site_;
    spatial_goals_.erase(std::remove_if(spatial_goals_.begin(), spatial_goals_.end(),
                                        [&](const CellIndex& c) { return (c == site).all(); }),
                         spatial_goals_.end());
    spatial_stale_ = true;
    // The look-around turns a limited field of view; an omnidirectional ring already sees all
    // round, so turning it in place would only spend time (decision, docs/decisions/explorer.md).
    if (options_.look_around_at_spatial_goals && site_.sensor.type != SensorType::Ring) {
      controller_.stop();
      robot_.turnInPlace(2.0 * M_PI);
      looking_around_ = true;
    }
  } else {
    // Algorithm 1 lines 12–15: sample the reached cost goal with its gait, straight ahead.
    ++result_.cost_goals_reached[static_cast<std::size_t>(current_->gait)];
    const Layer valid = valid_;
    const GridGeometry g = geometry_;
    const Meters room = controller_.startForwardSampling(
        current_->gait, site_.bounds, [valid, g](const Position2& p) {
          const auto c = g.cellAt(p);
          return c && valid((*c).x(), (*c).y()) > 0.5f;
        });
    sampling_ = true;
    // A site with no room for the sampling motion measures nothing: set it aside for this gait,
    // or the same goal would be picked again at once, for ever.
    if (room < 2.0 * geometry_.resolution) {
      const auto gi = static_cast<std::size_t>(current_->gait);
      if (unsampleable_.size() <= gi) unsampleable_.resize(gi + 1);
      if (unsampleable_[gi].insert(geometry_.linear(current_site_)).second)
        ++result_.unsampleable_sites;
    }
  }
  current_.reset();
  goal_reached_ = true;
}

bool Explorer::checkTermination() {
  if (!spatial_ready_ || !models_ready_ || sampling_ || looking_around_ || spatial_stale_)
    return false;
  if (!spatial_goals_.empty() || !user_goals_.empty()) return false;
  if (options_.method != ExplorationMethod::SpatialOnly)
    if (!models_.finished()) return false;
  end(true, "no goals left");
  return true;
}

void Explorer::end(bool finished, const std::string& reason) {
  ended_ = true;
  controller_.stop();
  result_.finished = finished;
  result_.reason = reason;
  result_.exploration_time = now();
  result_.path_length = controller_.pathLength();
  result_.gait_time = controller_.gaitTimes();
  result_.stuck_events = controller_.stuckEvents();
  std::size_t known = 0;
  for (int iy = 0; iy < geometry_.height; ++iy)
    for (int ix = 0; ix < geometry_.width; ++ix)
      if (grid_.isKnown(ix, iy) && site_.bounds.contains(geometry_.center(ix, iy))) ++known;
  result_.explored_area_m2 =
      static_cast<double>(known) * geometry_.resolution * geometry_.resolution;
}

bool Explorer::step() {
  if (ended_) return false;
  const Seconds t = now();
  if (robot_.sensorDue()) mapFrame();
  if (trajectory_tick_.due(t)) {
    trajectory_.emplace_back(robot_.pose().position, robot_.gait());
    trajectory_times_.push_back(t);
  }

  if (looking_around_ && !robot_.turningInPlace()) looking_around_ = false;
  if (sampling_ && !controller_.samplingActive()) sampling_ = false;

  if (options_.round_latency > 0.0)
    runSpatialRound(t);
  else if (!looking_around_ && spatial_tick_.due(t))
    updateSpatialGoals();
  // Cost learning runs at its rate during the look-around at a reached spatial goal too (Table 4:
  // only "when not already running"); spatial identification waits for the turn's full view, and
  // planning for the turn. Not during the first look-around: learning needs the first
  // identification's site mask (spatial_ready_).
  if (spatial_ready_ && learning_tick_.due(t)) {
    updateCostModels();
    for (std::size_t g = 0; g < models_.size(); ++g) {
      const int n = static_cast<int>(models_.model(static_cast<GaitId>(g)).goalCount());
      // spatial-only pursues no cost goal: their count is not its goal set (explorer.md).
      if (n != prev_cost_goals_[g] && options_.method != ExplorationMethod::SpatialOnly)
        goals_changed_ = true;
      prev_cost_goals_[g] = n;
    }
    if (options_.method != ExplorationMethod::SpatialOnly) goals_changed_ = true;
  }

  checkGoalReached();
  if (checkTermination()) return false;

  if (!looking_around_ && !sampling_ && spatial_ready_ && models_ready_ &&
      (goals_changed_ || goal_reached_ || !current_) && planning_tick_.due(t)) {
    goals_changed_ = goal_reached_ = false;
    plan();
  }

  controller_.update();
  robot_.advance();
  measureCost();
  checkBlocked();

  if (controller_.pathLength() > last_length_ + 0.05) {
    last_length_ = controller_.pathLength();
    last_progress_ = now();
  }
  if (now() >= options_.max_time) {
    end(false, "max time reached");
    return false;
  }
  if (failed_plans_ >= 5 && result_.points_in_grid == 0) {
    // On a robot: a sensor that never reports a frame, or frames that miss the site's extent.
    end(false, "the robot's sensor gave no point inside the map (" +
                   std::to_string(result_.frames) + " frames): nothing to explore from");
    return false;
  }
  if (failed_plans_ >= 5) {
    end(false, goalless_plan_ ? "no goal can be pursued: the cost models are not finished but "
                                "offer no goal (too few measured cells to learn, or every "
                                "site set aside) and no spatial goal is left"
                              : "no reachable goal");
    return false;
  }
  if (now() - last_progress_ > options_.no_progress_timeout) {
    end(false, "robot made no progress for " + formatNumber(options_.no_progress_timeout) + " s");
    return false;
  }
  return true;
}

ExplorationResult Explorer::run(const std::function<void(Seconds)>& progress) {
  std::int64_t k = 0;
  while (step())
    if (progress && (++k % 20) == 0) progress(now());  // each simulated second
  return result_;
}

}  // namespace travex::robot
