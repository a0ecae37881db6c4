#include "travex/perception/NoiseModel.hpp"

#include <limits>

namespace travex::perception {

double DepthNoiseModel::heightVariance(const Eigen::Vector3d& p_sensor,
                                       const Eigen::Matrix3d& R_map_sensor) const {
  const double d = p_sensor.z();
  const double s_lat = lateralSigma(d), s_z = axialSigma(d);
  // J_S Σ_S J_Sᵀ with J_S = [0 0 1]·R_map_sensor: Σ_k R_zk² σ_k² (method-notes §1).
  const Eigen::RowVector3d rz = R_map_sensor.row(2);
  return rz(0) * rz(0) * s_lat * s_lat + rz(1) * rz(1) * s_lat * s_lat + rz(2) * rz(2) * s_z * s_z;
}

std::vector<float> heightVariances(const ColoredCloud& cloud_map,
                                   const Eigen::Affine3d& T_map_sensor, const NoiseModel& model) {
  const Eigen::Matrix3d L = T_map_sensor.linear();
  const bool rigid = (L.transpose() * L - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9;
  const Eigen::Matrix3d R = rigid ? L : Eigen::Matrix3d(T_map_sensor.rotation());
  const Eigen::Affine3d T_sensor_map =
      T_map_sensor.inverse(rigid ? Eigen::Isometry : Eigen::Affine);
  std::vector<float> out(cloud_map.size());
  for (std::size_t i = 0; i < cloud_map.size(); ++i) {
    const Eigen::Vector3d& p = cloud_map.points[i];
    out[i] = p.allFinite() ? static_cast<float>(model.heightVariance(T_sensor_map * p, R))
                           : std::numeric_limits<float>::quiet_NaN();
  }
  return out;
}

}  // namespace travex::perception
