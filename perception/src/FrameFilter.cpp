#include "travex/perception/FrameFilter.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "VoxelAccumulator.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::perception {

struct FrameFilter::Scratch {
  detail::VoxelAccumulator voxels;
};

FrameFilter::FrameFilter() : scratch_(std::make_unique<Scratch>()) {}
FrameFilter::FrameFilter(Options options)
    : options_(std::move(options)), scratch_(std::make_unique<Scratch>()) {}
FrameFilter::~FrameFilter() = default;
FrameFilter::FrameFilter(const FrameFilter& other)
    : options_(other.options_), scratch_(std::make_unique<Scratch>()) {}
FrameFilter& FrameFilter::operator=(const FrameFilter& other) {
  options_ = other.options_;
  return *this;
}
FrameFilter::FrameFilter(FrameFilter&&) noexcept = default;
FrameFilter& FrameFilter::operator=(FrameFilter&&) noexcept = default;

FrameFilter::Options FrameFilter::Options::fromParameters(const Parameters& params) {
  Options o;
  const double voxel = params.get("voxel_size");
  o.voxel_size = voxel > 0.0 ? voxel : 0.5 * params.get("cell_size");
  o.outlier_neighbors = params.getInt("outlier_neighbors");
  o.outlier_std = params.get("outlier_std");
  return o;
}

FilteredFrame FrameFilter::process(const ColoredCloud& cloud, const Eigen::Affine3d& T_map_frame,
                                   const Eigen::Vector3d& local_origin,
                                   const std::optional<Position3>& ray_origin_map) {
  if (!scratch_) scratch_ = std::make_unique<Scratch>();
  const Options& o = options_;
  FilteredFrame f;
  ColoredCloud& out = f.cloud;
  out.frame = "map";
  out.stamp = cloud.stamp;
  out.scan_index = cloud.scan_index;
  out.sensor_origin =
      (ray_origin_map ? *ray_origin_map : Position3(T_map_frame * cloud.sensor_origin)) -
      local_origin;
  out.T_frame_sensor = T_map_frame * cloud.T_frame_sensor;
  out.T_frame_sensor.translation() -= local_origin;

  // p_map = L·p + t, with the shift folded into t (subtracting like magnitudes keeps precision).
  const Eigen::Matrix3d L = T_map_frame.linear();
  const Eigen::Vector3d t = T_map_frame.translation() - local_origin;
  const bool range_on = o.min_range > 0.0 || o.max_range > 0.0;
  const double lo2 = o.min_range > 0.0 ? o.min_range * o.min_range : 0.0;
  const double hi2 =
      o.max_range > 0.0 ? o.max_range * o.max_range : std::numeric_limits<double>::infinity();
  const bool depth_on = o.min_depth > 0.0 || o.max_depth > 0.0;
  const double max_depth =
      o.max_depth > 0.0 ? o.max_depth : std::numeric_limits<double>::infinity();
  const bool sensor_on = depth_on || o.fov.limited();
  const Eigen::Affine3d T_sensor_frame =
      sensor_on ? cloud.T_frame_sensor.inverse(Eigen::Affine) : Eigen::Affine3d::Identity();
  const Eigen::Vector3d origin = out.sensor_origin;
  const bool with_color = cloud.hasColor();
  const bool with_intensity =
      !cloud.intensities.empty() && cloud.intensities.size() == cloud.size();
  const bool voxel_on = o.voxel_size > 0.0;

  detail::VoxelAccumulator& acc = scratch_->voxels;
  if (voxel_on) {
    acc.reset(o.voxel_size, with_color, with_intensity);
  } else {
    out.reserve(cloud.size(), with_color);
    if (with_intensity) out.intensities.reserve(cloud.size());
  }

  RejectCounts& r = f.rejected;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) {
      ++r.nan;
      continue;
    }
    const Eigen::Vector3d pm = L * p + t;
    if (range_on) {
      const double d2 = (pm - origin).squaredNorm();
      if (d2 < lo2 || d2 > hi2) {
        ++r.range;
        continue;
      }
    }
    if (sensor_on) {
      const Eigen::Vector3d ps = T_sensor_frame * p;
      if ((depth_on && (ps.z() < o.min_depth || ps.z() > max_depth)) || !o.fov.contains(ps)) {
        ++r.range;
        continue;
      }
    }
    if (o.bounds && !o.bounds->contains(pm)) {
      ++r.range;
      continue;
    }
    if (voxel_on) {
      if (!acc.add(pm, with_color ? &cloud.colors[i] : nullptr,
                   with_intensity ? &cloud.intensities[i] : nullptr))
        throw InvalidConfig("voxel_size: leaf " + formatNumber(o.voxel_size) +
                            " m is too small for coordinates of " +
                            formatNumber(pm.cwiseAbs().maxCoeff()) + " m");
    } else {
      out.points.push_back(pm);
      if (with_color) out.colors.push_back(cloud.colors[i]);
      if (with_intensity) out.intensities.push_back(cloud.intensities[i]);
    }
  }
  if (voxel_on)
    acc.emit(out, f.weights);
  else
    f.weights.assign(out.size(), 1u);

  if (o.outlier_neighbors > 0 && !out.empty()) {
    const std::vector<std::uint8_t> outlier =
        statisticalOutliers(out, o.outlier_neighbors, o.outlier_std);
    std::vector<std::uint8_t> keep(outlier.size());
    std::vector<std::uint32_t> weights;
    weights.reserve(f.weights.size());
    for (std::size_t i = 0; i < outlier.size(); ++i) {
      keep[i] = outlier[i] ? 0 : 1;
      if (outlier[i])
        r.outlier += f.weights[i];
      else
        weights.push_back(f.weights[i]);
    }
    ColoredCloud kept = selectPoints(out, keep);
    out.points = std::move(kept.points);
    out.colors = std::move(kept.colors);
    out.intensities = std::move(kept.intensities);
    f.weights = std::move(weights);
  }
  for (const auto w : f.weights) f.used += w;
  return f;
}

}  // namespace travex::perception
