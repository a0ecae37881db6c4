#include "travex/perception/LocalOrigin.hpp"

#include <cmath>

namespace travex::perception {

bool needsLocalOrigin(const Eigen::AlignedBox3d& bounds) {
  if (bounds.isEmpty()) return false;
  const double ax = std::max(std::abs(bounds.min().x()), std::abs(bounds.max().x()));
  const double ay = std::max(std::abs(bounds.min().y()), std::abs(bounds.max().y()));
  return ax > kLocalOriginThreshold || ay > kLocalOriginThreshold;
}

Eigen::Vector3d chooseLocalOrigin(const Eigen::AlignedBox3d& first_input,
                                  const Eigen::AlignedBox3d& all_inputs, double cell_size) {
  if (!needsLocalOrigin(all_inputs)) return Eigen::Vector3d::Zero();
  const Eigen::AlignedBox3d& b = first_input.isEmpty() ? all_inputs : first_input;
  const Eigen::Vector3d c = b.center();
  return Eigen::Vector3d(std::round(c.x() / cell_size) * cell_size,
                         std::round(c.y() / cell_size) * cell_size, 0.0);
}

}  // namespace travex::perception
