#include "travex/learning/CostMeasurement.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::learning {

namespace {
// Walking times are sums of sample intervals; compare them with a tolerance far below 1/20 s.
constexpr double kTimeEps = 1e-9;
}  // namespace

CostMeasurementOptions CostMeasurementOptions::fromParameters(const Parameters& p) {
  CostMeasurementOptions o;
  o.window = p.get("cost_window");
  o.v_max = p.get("v_max");
  o.cost_high = p.get("cost_high");
  return o;
}

CostMeasurement::CostMeasurement(const GridGeometry& geometry, Options options)
    : geometry_(geometry), options_(options) {
  if (!(options_.window > 0.0)) throw InvalidConfig("cost_window: must be positive");
  if (!(options_.v_max > 0.0)) throw InvalidConfig("v_max: must be positive");
  if (!(options_.cost_high > 0.0)) throw InvalidConfig("cost_high: must be positive");
  if (options_.ideal_per_meter_cost < 0.0)
    throw InvalidConfig("CostMeasurement: ideal per-meter cost must be non-negative");
  ideal_ =
      options_.ideal_per_meter_cost > 0.0 ? options_.ideal_per_meter_cost : 1.0 / options_.v_max;
}

double CostMeasurement::transform(double relative_cost, double cost_high) {
  return cost_high * std::tanh(relative_cost / cost_high);  // Eq. 20
}

void CostMeasurement::reset() {
  has_last_ = false;
  knots_.clear();
  raws_.clear();
}

CostMeasurement::Knot CostMeasurement::at(double tau) const {
  // Knots are few (20 Hz over 2Δt); walk back from the newest.
  std::size_t k = knots_.size() - 1;
  while (k > 0 && knots_[k - 1].tau >= tau) --k;
  if (k == 0 || knots_[k].tau <= tau) return knots_[k];
  const Knot& a = knots_[k - 1];
  const Knot& b = knots_[k];
  const double f = (tau - a.tau) / (b.tau - a.tau);
  return Knot{tau, a.s + f * (b.s - a.s), a.cost + f * (b.cost - a.cost), a.p + f * (b.p - a.p),
              b.gait};
}

std::optional<MetersPerSecond> CostMeasurement::meanWalkingSpeed() const {
  if (knots_.empty()) return std::nullopt;
  const Knot& now = knots_.back();
  if (now.tau + kTimeEps < options_.window) return std::nullopt;
  const Knot start = at(now.tau - options_.window);
  return (now.s - start.s) / options_.window;
}

std::optional<CostObservation> CostMeasurement::addSample(const CostSample& sample) {
  if (!std::isfinite(sample.time) || !sample.p_map.allFinite())
    throw InvalidInput("cost measurement: sample time or position is not finite");
  if (sample.accumulated_cost && !std::isfinite(*sample.accumulated_cost))
    throw InvalidInput("cost measurement: accumulated cost is not finite");
  if (has_last_ && sample.time < last_time_)
    throw InvalidInput("cost measurement: sample time " + formatNumber(sample.time) +
                       " s is earlier than the previous " + formatNumber(last_time_) + " s");
  const double cost_value = sample.accumulated_cost ? *sample.accumulated_cost : sample.time;
  if (!has_last_) {
    has_last_ = true;
    last_time_ = sample.time;
    last_p_ = sample.p_map;
    last_cost_ = cost_value;
    knots_.push_back(Knot{0.0, 0.0, 0.0, sample.p_map, sample.gait});
    return std::nullopt;
  }
  const double dt = sample.time - last_time_;
  const double dcost = cost_value - last_cost_;
  const double ds = (sample.p_map - last_p_).norm();
  last_time_ = sample.time;
  last_p_ = sample.p_map;
  last_cost_ = cost_value;
  // Turning in place, or a repeated time stamp: the interval is not walking. The next walking
  // interval starts from this sample's position, so the turn adds neither time nor length.
  if (!sample.walking || dt <= 0.0) return std::nullopt;

  // Decision (docs/decisions/learning.md, "Gait changes"): at a gait change the old gait's last
  // raw value (Eq. 19 over exactly Δt) is emitted unsmoothed, attributed to the midpoint of its
  // own Δt of path. It is the window a stuck reflex fires on (world-format.md: the last Δt below
  // v_max / c_max); the moving average either never completes for it (the gait walked < 2Δt)
  // or spreads it over (τ − 2Δt, τ], whose arc-length midpoint lies on the fast approach, before
  // the terrain that stopped the robot. Without it a gait's costliest observation is lost.
  std::optional<CostObservation> flushed;
  if (sample.gait != knots_.back().gait && !raws_.empty()) {
    const Raw& r = raws_.back();
    if (r.value == r.value && r.gait == knots_.back().gait && r.tau + kTimeEps >= knots_.back().tau)
      flushed = observation(r.value, r.tau - options_.window, sample.time, r.gait);
  }

  const Knot& prev = knots_.back();
  knots_.push_back(Knot{prev.tau + dt, prev.s + ds, prev.cost + dcost, sample.p_map, sample.gait});
  auto smoothed = movingAverage(sample);  // nullopt at a gait change: its raw value is NaN
  return flushed ? flushed : smoothed;
}

std::optional<CostObservation> CostMeasurement::movingAverage(const CostSample& sample) {
  const double W = options_.window;
  const double tau = knots_.back().tau;
  // Keep knots back to τ − 2Δt (plus the one before, for interpolation) and raws back to τ − Δt.
  while (knots_.size() > 2 && knots_[1].tau <= tau - 2.0 * W - kTimeEps) knots_.pop_front();
  if (tau + kTimeEps < W) return std::nullopt;

  // Raw per-meter cost of the segment walked in (τ − Δt, τ] (Eq. 19), if its gait is constant.
  const Knot start = at(tau - W);
  bool same_gait = true;
  for (std::size_t k = knots_.size(); k-- > 0 && knots_[k].tau > tau - W + kTimeEps;)
    if (knots_[k].gait != sample.gait) same_gait = false;
  double raw = std::numeric_limits<double>::quiet_NaN();
  if (same_gait) {
    const double length = knots_.back().s - start.s;
    const double delta_cost = knots_.back().cost - start.cost;
    raw = length > 0.0 ? delta_cost / length : std::numeric_limits<double>::infinity();
  }
  raws_.push_back(Raw{tau, raw, sample.gait});
  while (!raws_.empty() && raws_.front().tau <= tau - W + kTimeEps) raws_.pop_front();

  // Moving average over the last Δt; every raw value in it must exist with this gait, and the
  // raw values must reach back a full Δt (τ ≥ 2Δt).
  if (tau + kTimeEps < 2.0 * W) return std::nullopt;
  double sum = 0.0;
  for (const Raw& r : raws_) {
    if (!(r.value == r.value) || r.gait != sample.gait) return std::nullopt;  // NaN: gait change
    sum += r.value;
  }
  const double per_meter = sum / static_cast<double>(raws_.size());
  // The average describes the path walked in (τ − 2Δt, τ].
  return observation(per_meter, tau - 2.0 * W, sample.time, sample.gait);
}

std::optional<CostObservation> CostMeasurement::observation(double per_meter, double tau_from,
                                                            Seconds time, GaitId gait) const {
  // Arc-length midpoint of the path walked in (tau_from, τ_now].
  const Knot first = at(tau_from);
  const double s_mid = 0.5 * (first.s + knots_.back().s);
  Position2 mid = knots_.back().p;
  for (std::size_t k = 1; k < knots_.size(); ++k) {
    const Knot& a = k == 1 ? first : knots_[k - 1];
    const Knot& b = knots_[k];
    if (b.tau <= first.tau) continue;
    if (b.s >= s_mid) {
      const double f = b.s > a.s ? (s_mid - a.s) / (b.s - a.s) : 0.0;
      mid = a.p + f * (b.p - a.p);
      break;
    }
  }
  const auto cell = geometry_.cellAt(mid);
  if (!cell) return std::nullopt;
  CostObservation obs;
  obs.time = time;
  obs.p_map = mid;
  obs.cell = *cell;
  obs.gait = gait;
  obs.per_meter_cost = per_meter;
  obs.relative_cost = per_meter / ideal_;
  obs.cost = transform(obs.relative_cost, options_.cost_high);  // Eq. 20
  return obs;
}

}  // namespace travex::learning
