#include "travex/robot/Controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/planning/Footprint.hpp"

namespace travex::robot {

void StuckDetector::add(const MotionSample& s) {
  if (s.walk_time <= 0.0) return;  // turning and standing pause the window
  steps_.emplace_back(s.walk_time, s.distance);
  time_ += s.walk_time;
  dist_ += s.distance;
  while (!steps_.empty() && time_ - steps_.front().first + 1e-9 >= window_) {
    time_ -= steps_.front().first;
    dist_ -= steps_.front().second;
    steps_.pop_front();
  }
}

void StuckDetector::reset() {
  steps_.clear();
  time_ = 0.0;
  dist_ = 0.0;
}

Controller::Options Controller::Options::fromParameters(const Parameters& p) {
  Options o;
  o.cost_window = p.get("cost_window");
  o.cost_max = p.get("cost_max");
  o.v_max = p.get("v_max");
  o.fallback_duration = p.get("fallback_duration");
  o.sample_duration = p.get("sample_duration");
  // The footprint of the gait choice (Algorithm 4 line 6, Eq. 12): r_robot as in the paper
  // unless gait_footprint_radius ≥ 0 narrows it (design decision, docs/decisions/robot.md).
  const double r = p.get("gait_footprint_radius");
  o.robot_radius = r >= 0.0 ? r : p.get("robot_radius");
  return o;
}

Controller::Controller(RobotInterface& robot, Options options)
    : robot_(robot),
      options_(options),
      stuck_(options.cost_window, options.v_max / options.cost_max),
      gait_time_(robot.gaits().size(), 0.0) {}

void Controller::follow(const std::vector<Position2>& path) { robot_.command(path, robot_.gait()); }

void Controller::stop() {
  if (sampling_) {
    sampling_ = false;
    enforced_.reset();
  }
  robot_.command({}, robot_.gait());
}

void Controller::useReactiveGaits() {
  policy_ = Policy::Reactive;
  walking_gait_.resize(0, 0);
}

void Controller::useCostModel(const std::vector<Layer>& gait_costs, const GridGeometry& geometry) {
  if (gait_costs.size() != robot_.gaits().size())
    throw InvalidInput("Controller::useCostModel: " + std::to_string(gait_costs.size()) +
                       " cost layers for " + std::to_string(robot_.gaits().size()) + " gaits");
  std::vector<Layer> fp;
  fp.reserve(gait_costs.size());
  for (const Layer& c : gait_costs)  // Eq. 12 per gait
    fp.push_back(planning::footprintMax(c, geometry, options_.robot_radius));
  IntLayer best = IntLayer::Constant(geometry.width, geometry.height, -1);
  for (int iy = 0; iy < geometry.height; ++iy)
    for (int ix = 0; ix < geometry.width; ++ix) {
      float lo = std::numeric_limits<float>::infinity();
      for (std::size_t g = 0; g < fp.size(); ++g) {
        const float v = fp[g](ix, iy);
        if (!std::isnan(v) && v < lo) {  // strict: ties keep the lower gait id
          lo = v;
          best(ix, iy) = static_cast<int>(g);
        }
      }
    }
  useWalkingGaitLayer(best, geometry);
}

void Controller::useWalkingGaitLayer(const IntLayer& gait, const GridGeometry& geometry) {
  if (gait.rows() != geometry.width || gait.cols() != geometry.height)
    throw InvalidInput("Controller: walking-gait layer size differs from its grid geometry");
  policy_ = Policy::CostModel;
  walking_gait_ = gait;
  cost_geometry_ = geometry;
}

void Controller::enforceGait(std::optional<GaitId> gait) {
  enforced_ = gait;
  if (gait) {
    fallback_ = false;
    setRobotGait(*gait);
  }
}

GaitId Controller::policyGait() const {
  if (policy_ == Policy::Reactive) return 0;
  const auto c = cost_geometry_.cellAt(robot_.pose().position);
  if (!c) return 0;
  const int g = walking_gait_((*c).x(), (*c).y());
  return g >= 0 && g < static_cast<int>(robot_.gaits().size()) ? g : 0;
}

void Controller::setRobotGait(GaitId g) {
  if (g == robot_.gait()) return;
  robot_.setGait(g);
  stuck_.reset();  // the window measures one gait
}

Meters Controller::startForwardSampling(GaitId gait, const Bounds& bounds,
                                        const std::function<bool(const Position2&)>& allowed,
                                        std::optional<Seconds> duration) {
  const Seconds d = duration.value_or(options_.sample_duration);
  const Pose2 p = robot_.pose();
  const Gait& spec = robot_.gaits().at(static_cast<std::size_t>(gait));
  const double max_len = spec.max_speed * d * 1.5 + 0.1;
  // [m] room for one cost observation at full speed (2Δt of walking, CostMeasurement), or for
  // the whole motion when that is shorter
  const double want = spec.max_speed * std::min(d, 2.0 * options_.cost_window);
  constexpr double kSpacing = 0.02;  // [m] path points ahead; the heading stays the robot's yaw
  const auto ray = [&](double yaw) {
    const Position2 dir(std::cos(yaw), std::sin(yaw));
    std::vector<Position2> path;
    for (double s = kSpacing; s <= max_len; s += kSpacing) {
      const Position2 q = p.position + s * dir;
      if (!bounds.contains(q) || (allowed && !allowed(q))) break;
      path.push_back(q);
    }
    return path;
  };
  // Decision (the paper is silent): the sampling motion goes straight ahead; when the way ahead
  // has no room for one cost observation (a goal site at the bounds or next to an obstacle),
  // the robot first turns in place to the nearest of 16 headings that has, or else to the one
  // with the most room. Without this a site facing the bounds
  // measures nothing, and the goal is picked again and again.
  std::vector<Position2> path = ray(p.yaw);
  if (static_cast<double>(path.size()) * kSpacing < want) {
    constexpr int kHeadings = 16;
    bool room = false;
    for (int k = 1; k <= kHeadings / 2 && !room; ++k)
      for (const int sign : {1, -1}) {
        if (k == kHeadings / 2 && sign < 0) continue;  // ±π is one heading
        const double a = sign * k * 2.0 * M_PI / kHeadings;
        std::vector<Position2> q = ray(p.yaw + a);
        if (q.size() > path.size()) {
          path = std::move(q);
        }
        if (static_cast<double>(path.size()) * kSpacing >= want) {
          room = true;
          break;
        }
      }
  }
  enforced_ = gait;
  fallback_ = false;
  setRobotGait(gait);
  sampling_ = true;
  // The sampling time Δt_sample counts from the first step the robot walks: a turn in place
  // before it is not part of it, and a heading change the robot walks straight into (≤ 45° on
  // the hexapod) costs nothing. Until walking is seen, the deadline allows the longest turn in
  // place there can be (π, e.g. when the pose estimate and the true heading differ; update()
  // then sets it to the walk's start + d); before this rule it always added the planned turn,
  // and a sampling motion after a 22.5° or 45° change walked 0.8–1.6 s longer than d.
  sampling_duration_ = d;
  sampling_start_ = robot_.now();
  sampling_walking_ = false;
  sampling_until_ = robot_.now() + d + (spec.turn_rate > 0 ? M_PI / spec.turn_rate : 0.0);
  robot_.command(path, gait);
  if (path.empty()) endSampling();
  return static_cast<double>(path.size()) * kSpacing;
}

void Controller::endSampling() {
  sampling_ = false;
  enforced_.reset();
  stuck_.reset();
  robot_.command({}, robot_.gait());
}

void Controller::update() {
  const MotionSample& s = robot_.lastMotion();
  if (s.stamp > last_stamp_ + 1e-12) {
    last_stamp_ = s.stamp;
    if (s.state != MotionState::Idle && s.gait >= 0 &&
        s.gait < static_cast<GaitId>(gait_time_.size()))
      gait_time_[static_cast<std::size_t>(s.gait)] += s.walk_time + s.turn_time;
    path_length_ += s.distance;
    // The window measures the policy's gait while following a path; an enforced gait is held
    // whatever it measures.
    if (enforced_)
      stuck_.reset();
    else if (s.gait == robot_.gait())
      stuck_.add(s);
  }
  if (sampling_ && !sampling_walking_ && s.stamp > sampling_start_ && s.walk_time > 0.0) {
    // The step's turn comes before its walk, so the walk began walk_time before its end.
    sampling_walking_ = true;
    sampling_until_ = s.stamp - s.walk_time + sampling_duration_;
  }
  const Seconds now = robot_.now();
  if (sampling_ && (now + 1e-9 >= sampling_until_ || robot_.remainingPathPoints() == 0 ||
                    robot_.motionState() == MotionState::Blocked))
    endSampling();
  if (fallback_ && now + 1e-9 >= fallback_until_) fallback_ = false;
  if (enforced_) {
    setRobotGait(*enforced_);
    return;
  }
  if (options_.stuck_reflex && !fallback_ && robot_.remainingPathPoints() > 0 && stuck_.stuck()) {
    fallback_ = true;
    fallback_gait_ = (robot_.gait() + 1) % static_cast<GaitId>(robot_.gaits().size());
    fallback_until_ = now + options_.fallback_duration;
    ++stuck_events_;
  }
  setRobotGait(fallback_ ? fallback_gait_ : policyGait());
}

std::vector<Position2> straightLinePath(const GridGeometry& g, const Position2& from,
                                        const Position2& to) {
  const CellIndex a = g.cellOf(from), b = g.cellOf(to);
  const int dx = b.x() - a.x(), dy = b.y() - a.y();
  const int n = std::max(std::abs(dx), std::abs(dy));
  std::vector<Position2> out;
  out.reserve(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) {
    const double t = n == 0 ? 1.0 : static_cast<double>(k) / n;
    const CellIndex c(a.x() + static_cast<int>(std::lround(t * dx)),
                      a.y() + static_cast<int>(std::lround(t * dy)));
    out.push_back(g.center(c));
  }
  return out;
}

}  // namespace travex::robot
