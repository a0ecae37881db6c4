#pragma once
// Traversal cost measurement (paper Section 4.3.1, Eqs. 19-20): the per-meter cost of the path
// walked in the last Δt, attributed to the path's midpoint cell, smoothed and bounded.

#include <deque>
#include <optional>

#include "travex/core/Grid.hpp"
#include "travex/core/Types.hpp"

namespace travex {
class Parameters;
}

namespace travex::learning {

/// One robot state sample, fed at the control rate (20 Hz in the paper, Table 4).
struct CostSample {
  Seconds time = 0.0;                   ///< [s], non-decreasing
  Position2 p_map = Position2::Zero();  ///< [m] robot position in the map frame
  GaitId gait = 0;                      ///< gait used during the interval since the last sample
  /// False while turning in place: the interval since the previous sample is not walking and
  /// does not count (world-format.md: turning pauses the cost measurement and the stuck window).
  bool walking = true;
  /// Running total of the additive cost signal C (Eq. 3) when it is not time, e.g. consumed
  /// energy [J]. nullopt = time, the paper's choice (the cost increment is the elapsed time).
  std::optional<double> accumulated_cost;
};

/// A smoothed, transformed cost measurement z^c for one gait at one cell.
struct CostObservation {
  Seconds time = 0.0;                   ///< [s] time of the sample that completed the window
  Position2 p_map = Position2::Zero();  ///< [m] midpoint of the measured path segment
  CellIndex cell = CellIndex::Zero();   ///< cell containing p_map
  GaitId gait = 0;
  double cost = 0.0;            ///< z^c after Eq. 20, in (0, c_high]
  double per_meter_cost = 0.0;  ///< smoothed raw per-meter cost; for time, v⁻¹ [s/m] (Eq. 19)
  double relative_cost = 0.0;   ///< per_meter_cost / ideal per-meter cost (v_max / v for time)
};

/// Options of CostMeasurement (Table 3).
struct CostMeasurementOptions {
  Seconds window = 5.0;          ///< Δt (cost_window) [s]
  MetersPerSecond v_max = 0.05;  ///< v_max, the fastest gait's maximum speed [m/s]
  double cost_high = 20.0;       ///< c_high of Eq. 20
  /// Per-meter cost of ideal terrain that Eq. 20 scales to 1; 0 = 1/v_max [s/m] (time as cost).
  /// Set it when accumulated_cost carries another signal (e.g. J/m for energy).
  double ideal_per_meter_cost = 0.0;
  /// cost_window, v_max, cost_high.
  static CostMeasurementOptions fromParameters(const Parameters& p);
};

/// Streams robot samples into cost measurements.
///
/// Walking time τ and arc length s accumulate over walking intervals only. At every walking
/// sample with τ ≥ Δt the raw per-meter cost of the segment ψ_s walked in (τ − Δt, τ] is
/// ΔC / ‖ψ_s‖ (Eq. 19: T(ψ_s)/‖ψ_s‖ = Δt/‖ψ_s‖ for time), provided the gait did not change
/// on ψ_s. The emitted value is the moving average of these raw costs over the last Δt (one
/// value per sample), so it covers the path walked in (τ − 2Δt, τ]; it is emitted only when every
/// raw cost in that average exists with the same gait, is attributed to the arc-length midpoint
/// of that path, and is bounded by Eq. 20. A zero-length segment has an infinite per-meter cost
/// and maps to c_high. Memory and time per sample are O(samples in 2Δt).
class CostMeasurement {
 public:
  using Options = CostMeasurementOptions;

  /// @throws InvalidConfig for a non-positive window, v_max or c_high.
  CostMeasurement(const GridGeometry& geometry, Options options);

  /// Feeds one sample. @return a measurement when one is complete, else nullopt (window not full,
  /// gait changed within 2Δt, not walking, midpoint outside the grid).
  /// @throws InvalidInput for a non-finite time, position or cost, or a time earlier than the
  ///         previous sample's.
  [[nodiscard]] std::optional<CostObservation> addSample(const CostSample& sample);

  /// Raw mean walking speed ‖ψ_s‖ / Δt over the last Δt of walking [m/s], regardless of gait
  /// changes; nullopt until Δt of walking has been recorded. world-format.md's stuck test is
  /// meanWalkingSpeed() < v_max / c_max.
  [[nodiscard]] std::optional<MetersPerSecond> meanWalkingSpeed() const;

  /// Forgets every sample (e.g. after a teleport or a new tour segment).
  void reset();

  /// Eq. 20: c = c_high tanh(relative / c_high), relative = v⁻¹ / v_max⁻¹.
  [[nodiscard]] static double transform(double relative_cost, double cost_high);

  [[nodiscard]] const Options& options() const { return options_; }
  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }

 private:
  struct Knot {
    double tau;   ///< walking time [s]
    double s;     ///< walked arc length [m]
    double cost;  ///< accumulated cost signal
    Position2 p;
    GaitId gait;  ///< gait of the interval ending at this knot
  };
  struct Raw {
    double tau;
    double value;  ///< raw per-meter cost of (tau − Δt, tau], NaN when the gait changed
    GaitId gait;
  };
  /// Knot state interpolated at walking time tau (tau within the kept knots).
  [[nodiscard]] Knot at(double tau) const;
  /// Adds the raw value of the newest knot and returns the moving average when it is complete.
  std::optional<CostObservation> movingAverage(const CostSample& sample);
  /// A measurement of `per_meter` [cost/m] at the arc-length midpoint of the path walked since
  /// walking time tau_from (nullopt when the midpoint is outside the grid).
  [[nodiscard]] std::optional<CostObservation> observation(double per_meter, double tau_from,
                                                           Seconds time, GaitId gait) const;

  GridGeometry geometry_;
  Options options_;
  double ideal_ = 0.0;
  bool has_last_ = false;
  Seconds last_time_ = 0.0;
  Position2 last_p_ = Position2::Zero();
  double last_cost_ = 0.0;
  std::deque<Knot> knots_;
  std::deque<Raw> raws_;
};

}  // namespace travex::learning
