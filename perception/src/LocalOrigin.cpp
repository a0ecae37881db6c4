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
  // k·cell_size, then snapped to the micrometre: 9703191 × 0.05 is 485159.55000000005 in
  // double, which summary.json and grid.yaml printed; the snapped value is the double nearest
  // the decimal 485159.55 and prints as such (1 µm is far below any cell size).
  const auto snap = [&](double v) {
    return std::round(std::round(v / cell_size) * cell_size * 1e6) / 1e6;
  };
  return Eigen::Vector3d(snap(c.x()), snap(c.y()), 0.0);
}

}  // namespace travex::perception
