#include "travex/perception/Filters.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "VoxelAccumulator.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::perception {

namespace detail {

void VoxelAccumulator::reset(double leaf, bool with_color, bool with_intensity) {
  if (!(leaf > 0.0) || !std::isfinite(leaf))
    throw InvalidConfig("voxel_size: leaf " + formatNumber(leaf) + " m must be positive");
  inv_leaf_ = 1.0 / leaf;
  with_color_ = with_color;
  with_intensity_ = with_intensity;
  voxels_.clear();
  last_ = kNone;
  if (table_.empty()) table_.assign(std::size_t{1} << 14, Slot{0, 0, 0, kNone});
}

std::uint32_t VoxelAccumulator::find(std::int32_t x, std::int32_t y, std::int32_t z) {
  if (2 * (voxels_.size() + 1) > table_.size()) grow();
  const std::size_t mask = table_.size() - 1;
  std::size_t i = static_cast<std::size_t>(hash(x, y, z)) & mask;
  for (;; i = (i + 1) & mask) {
    Slot& s = table_[i];
    if (s.voxel == kNone) {
      s = Slot{x, y, z, static_cast<std::uint32_t>(voxels_.size())};
      voxels_.emplace_back();
      voxels_.back().slot = static_cast<std::uint32_t>(i);
      return s.voxel;
    }
    if (s.x == x && s.y == y && s.z == z) return s.voxel;
  }
}

void VoxelAccumulator::grow() {
  std::vector<Slot> old(table_.size() * 2, Slot{0, 0, 0, kNone});
  old.swap(table_);
  const std::size_t mask = table_.size() - 1;
  for (const Slot& s : old) {
    if (s.voxel == kNone) continue;
    std::size_t i = static_cast<std::size_t>(hash(s.x, s.y, s.z)) & mask;
    while (table_[i].voxel != kNone) i = (i + 1) & mask;
    table_[i] = s;
    voxels_[s.voxel].slot = static_cast<std::uint32_t>(i);
  }
}

void VoxelAccumulator::emit(ColoredCloud& out, std::vector<std::uint32_t>& counts) {
  const std::size_t n = voxels_.size();
  out.points.resize(n);
  counts.resize(n);
  if (with_color_)
    out.colors.resize(n);
  else
    out.colors.clear();
  if (with_intensity_)
    out.intensities.resize(n);
  else
    out.intensities.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const Voxel& v = voxels_[i];
    const double inv = 1.0 / v.count;
    out.points[i] = v.sum * inv;
    counts[i] = v.count;
    if (with_color_) {
      const std::uint32_t half = v.count / 2;
      out.colors[i] = Rgb8{static_cast<std::uint8_t>((v.r + half) / v.count),
                           static_cast<std::uint8_t>((v.g + half) / v.count),
                           static_cast<std::uint8_t>((v.b + half) / v.count)};
    }
    if (with_intensity_) out.intensities[i] = static_cast<float>(v.intensity * inv);
    table_[v.slot].voxel = kNone;  // clear only what was used
  }
  voxels_.clear();
  last_ = kNone;
}

}  // namespace detail

namespace {

/// Copies the points i with keep(i) true (with their colours and intensities); the predicate does
/// the counting of what it drops.
template <typename Keep>
ColoredCloud filterPoints(const ColoredCloud& in, Keep keep) {
  ColoredCloud out;
  out.sensor_origin = in.sensor_origin;
  out.stamp = in.stamp;
  out.frame = in.frame;
  out.T_frame_sensor = in.T_frame_sensor;
  out.scan_index = in.scan_index;
  out.reserve(in.size(), in.hasColor());
  const bool with_intensity = in.intensities.size() == in.size() && !in.intensities.empty();
  if (with_intensity) out.intensities.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (!keep(i)) continue;
    out.points.push_back(in.points[i]);
    if (in.hasColor()) out.colors.push_back(in.colors[i]);
    if (with_intensity) out.intensities.push_back(in.intensities[i]);
  }
  return out;
}

}  // namespace

bool FieldOfView::contains(const Eigen::Vector3d& p_sensor) const {
  if (!(p_sensor.z() > 0.0)) return !limited();
  if (horizontal > 0.0 && std::abs(std::atan2(p_sensor.x(), p_sensor.z())) > 0.5 * horizontal)
    return false;
  if (vertical > 0.0 && std::abs(std::atan2(p_sensor.y(), p_sensor.z())) > 0.5 * vertical)
    return false;
  return true;
}

ColoredCloud removeNonFinite(const ColoredCloud& cloud, RejectCounts* rejected) {
  return filterPoints(cloud, [&](std::size_t i) {
    if (cloud.points[i].allFinite()) return true;
    if (rejected) ++rejected->nan;
    return false;
  });
}

ColoredCloud cropRange(const ColoredCloud& cloud, double min_range, double max_range,
                       RejectCounts* rejected) {
  const double lo2 = min_range > 0.0 ? min_range * min_range : 0.0;
  const double hi2 =
      max_range > 0.0 ? max_range * max_range : std::numeric_limits<double>::infinity();
  return filterPoints(cloud, [&](std::size_t i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) {
      if (rejected) ++rejected->nan;
      return false;
    }
    const double d2 = (p - cloud.sensor_origin).squaredNorm();
    if (d2 >= lo2 && d2 <= hi2) return true;
    if (rejected) ++rejected->range;
    return false;
  });
}

ColoredCloud cropBox(const ColoredCloud& cloud, const Eigen::AlignedBox3d& box,
                     RejectCounts* rejected) {
  return filterPoints(cloud, [&](std::size_t i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) {
      if (rejected) ++rejected->nan;
      return false;
    }
    if (box.contains(p)) return true;
    if (rejected) ++rejected->range;
    return false;
  });
}

ColoredCloud cropFieldOfView(const ColoredCloud& cloud, const FieldOfView& fov,
                             RejectCounts* rejected) {
  const Eigen::Affine3d T_sensor_frame = cloud.T_frame_sensor.inverse(Eigen::Affine);
  return filterPoints(cloud, [&](std::size_t i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) {
      if (rejected) ++rejected->nan;
      return false;
    }
    if (fov.contains(T_sensor_frame * p)) return true;
    if (rejected) ++rejected->range;
    return false;
  });
}

ColoredCloud transformCloud(const ColoredCloud& cloud, const Eigen::Affine3d& T_to_from,
                            const std::string& to_frame) {
  ColoredCloud out = cloud;
  for (auto& p : out.points) p = T_to_from * p;
  out.sensor_origin = T_to_from * cloud.sensor_origin;
  out.T_frame_sensor = T_to_from * cloud.T_frame_sensor;
  out.frame = to_frame;
  return out;
}

VoxelCloud voxelDownsample(const ColoredCloud& cloud, double leaf) {
  detail::VoxelAccumulator acc;
  const bool with_intensity =
      !cloud.intensities.empty() && cloud.intensities.size() == cloud.size();
  acc.reset(leaf, cloud.hasColor(), with_intensity);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) continue;
    if (!acc.add(p, cloud.hasColor() ? &cloud.colors[i] : nullptr,
                 with_intensity ? &cloud.intensities[i] : nullptr))
      throw InvalidConfig("voxel_size: leaf " + formatNumber(leaf) +
                          " m is too small for coordinates of " +
                          formatNumber(p.cwiseAbs().maxCoeff()) + " m");
  }
  VoxelCloud out;
  out.cloud.sensor_origin = cloud.sensor_origin;
  out.cloud.stamp = cloud.stamp;
  out.cloud.frame = cloud.frame;
  out.cloud.T_frame_sensor = cloud.T_frame_sensor;
  out.cloud.scan_index = cloud.scan_index;
  acc.emit(out.cloud, out.counts);
  return out;
}

ColoredCloud selectPoints(const ColoredCloud& cloud, const std::vector<std::uint8_t>& keep) {
  return filterPoints(cloud, [&](std::size_t i) { return i < keep.size() && keep[i] != 0; });
}

}  // namespace travex::perception
