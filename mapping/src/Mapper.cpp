#include "travex/mapping/Mapper.hpp"

#include "travex/core/Error.hpp"

namespace travex::mapping {

Mapper::Mapper(const GridGeometry& geometry, const Parameters& params, bool with_octree)
    : grid_(geometry, ElevationGridOptions::fromParameters(params)),
      obstacle_roughness_(params.get("obstacle_roughness")),
      hist_radius_(params.get("hist_radius")),
      scan_variance_(static_cast<float>(params.get("scan_variance"))) {
  if (with_octree) octree_.emplace(geometry.resolution);
}

std::size_t Mapper::integrate(const perception::ColoredCloud& cloud_map,
                              const std::vector<float>& height_variances, double max_range,
                              std::optional<std::size_t> scan) {
  const std::size_t n = cloud_map.size();
  if (!height_variances.empty() && height_variances.size() != n)
    throw InvalidInput("Mapper::integrate: " + std::to_string(height_variances.size()) +
                       " height variances for " + std::to_string(n) + " points");
  if (open_scan_ && open_scan_ != scan) {
    grid_.endCloud();  // the previous scan is complete
    open_scan_.reset();
  }
  if (octree_) octree_->insertCloud(cloud_map, max_range, /*discretize=*/true);
  const bool with_color = cloud_map.hasColor() && cloud_map.colors.size() == n;
  const double max_range2 = max_range > 0.0 ? max_range * max_range : -1.0;
  const Position3& origin = cloud_map.sensor_origin;
  std::size_t inside = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto& p = cloud_map.points[k];
    if (max_range2 > 0.0 && (p - origin).squaredNorm() > max_range2) continue;
    inside += grid_.addPoint(p, height_variances.empty() ? scan_variance_ : height_variances[k],
                             with_color ? &cloud_map.colors[k] : nullptr, cloud_map.stamp);
  }
  if (scan)
    open_scan_ = scan;
  else
    grid_.endCloud();
  return inside;
}

void Mapper::finish() {
  if (open_scan_) {
    grid_.endCloud();
    open_scan_.reset();
  }
  grid_.updatePassability(obstacle_roughness_);
  grid_.updateDescriptors(hist_radius_);
}

}  // namespace travex::mapping
