#pragma once
// Measurement noise of a point's height in the map frame, the σ_p² the elevation grid's Kalman
// filter fuses (method-notes §1, after Fankhauser et al. 2014):
//   σ_p² = J_S Σ_S J_Sᵀ = Σ_k R_zk² σ_k²,   Σ_S = diag(σ_lat², σ_lat², σ_z²) in the sensor frame,
// R = R_map_sensor (its map-z row), z the optical axis. The attitude term J_q Σ_q J_qᵀ is
// dropped (method-notes §1 allows it; T265 pose covariance is not modelled).

#include <Eigen/Geometry>
#include <vector>

#include "travex/core/Parameters.hpp"
#include "travex/perception/ColoredCloud.hpp"

namespace travex::perception {

/// Height variance of a map point from its sensor-frame position and the sensor's attitude.
class NoiseModel {
 public:
  virtual ~NoiseModel() = default;
  /// σ_p² [m²] of the map-frame height of a point.
  /// @param p_sensor [m] the point in the sensor frame (z = optical axis, the depth)
  /// @param R_map_sensor rotation from the sensor frame to the map frame
  [[nodiscard]] virtual double heightVariance(const Eigen::Vector3d& p_sensor,
                                              const Eigen::Matrix3d& R_map_sensor) const = 0;
};

/// Structured-light / stereo depth camera, Intel RealSense D435 by default
/// (elevation_mapping's realsense_d435.yaml, method-notes §1 (a)):
///   σ_z(d) = a + b·(d − c)²,  σ_lat(d) = l·d,  d = the depth along the optical axis.
/// σ_z(2.5 m) ≈ 1.72 cm. The camera is specified for d ∈ [min_depth, max_depth]; the model
/// itself extrapolates (FrameFilter's min_depth/max_depth crop, when wanted).
class DepthNoiseModel final : public NoiseModel {
 public:
  struct Options {
    double a = 0.000611;       ///< [m] constant term of σ_z
    double b = 0.003587;       ///< [1/m] quadratic coefficient of σ_z
    double c = 0.3515;         ///< [m] depth of the smallest σ_z
    double lateral = 0.01576;  ///< [-] σ_lat per metre of depth
    double min_depth = 0.2;    ///< [m] specified range of the camera
    double max_depth = 3.25;   ///< [m]
  };
  DepthNoiseModel() = default;
  explicit DepthNoiseModel(const Options& options) : o_(options) {}

  [[nodiscard]] const Options& options() const { return o_; }
  /// σ_z [m] at depth d [m].
  [[nodiscard]] double axialSigma(double depth) const {
    return o_.a + o_.b * (depth - o_.c) * (depth - o_.c);
  }
  /// σ_lat [m] at depth d [m].
  [[nodiscard]] double lateralSigma(double depth) const { return o_.lateral * depth; }
  /// True when d [m] lies in the camera's specified range.
  [[nodiscard]] bool inRange(double depth) const {
    return depth >= o_.min_depth && depth <= o_.max_depth;
  }
  double heightVariance(const Eigen::Vector3d& p_sensor,
                        const Eigen::Matrix3d& R_map_sensor) const override;

 private:
  Options o_;
};

/// The same variance for every point: terrestrial scanners (PTX, E57, LAS) whose range noise is
/// millimetres and nearly independent of range at mapping distances. Parameter scan_variance.
class ConstantVarianceModel final : public NoiseModel {
 public:
  /// @param variance σ_p² [m²], > 0
  explicit ConstantVarianceModel(double variance) : variance_(variance) {}
  static ConstantVarianceModel fromParameters(const Parameters& params) {
    return ConstantVarianceModel(params.get("scan_variance"));
  }
  [[nodiscard]] double variance() const { return variance_; }
  double heightVariance(const Eigen::Vector3d&, const Eigen::Matrix3d&) const override {
    return variance_;
  }

 private:
  double variance_;
};

/// σ_p² [m²] of every point of a map-frame cloud (FilteredFrame::cloud), one float per point.
/// @param cloud_map points in the map frame (any shift applied to both it and the pose)
/// @param T_map_sensor the sensor's pose in that frame (a non-rigid pose uses its rotation part
///        for R and its inverse for the sensor coordinates)
/// Non-finite points get NaN. O(n).
[[nodiscard]] std::vector<float> heightVariances(const ColoredCloud& cloud_map,
                                                 const Eigen::Affine3d& T_map_sensor,
                                                 const NoiseModel& model);

}  // namespace travex::perception
