// The PCL filters travex uses: statistical outlier removal (its k-d tree), and pcl::VoxelGrid as
// the reference the hash voxel grid is tested and benchmarked against. One of the two
// translation units that include PCL (with PclIo.cpp).

#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstring>

#include "travex/perception/Filters.hpp"

namespace travex::perception {

ColoredCloud voxelDownsamplePcl(const ColoredCloud& cloud, double leaf) {
  auto in = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
  in->reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) continue;
    pcl::PointXYZRGB q;
    q.x = static_cast<float>(p.x());
    q.y = static_cast<float>(p.y());
    q.z = static_cast<float>(p.z());
    if (cloud.hasColor()) {
      q.r = cloud.colors[i].r;
      q.g = cloud.colors[i].g;
      q.b = cloud.colors[i].b;
    }
    in->push_back(q);
  }
  pcl::VoxelGrid<pcl::PointXYZRGB> grid;
  grid.setInputCloud(in);
  const auto l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  pcl::PointCloud<pcl::PointXYZRGB> out;
  grid.filter(out);
  ColoredCloud result;
  result.sensor_origin = cloud.sensor_origin;
  result.stamp = cloud.stamp;
  result.frame = cloud.frame;
  result.T_frame_sensor = cloud.T_frame_sensor;
  result.scan_index = cloud.scan_index;
  result.reserve(out.size(), cloud.hasColor());
  for (const auto& q : out.points) {
    result.points.emplace_back(q.x, q.y, q.z);
    if (cloud.hasColor()) result.colors.push_back(Rgb8{q.r, q.g, q.b});
  }
  return result;
}

std::vector<std::uint8_t> statisticalOutliers(const ColoredCloud& cloud, int neighbors,
                                              double std_multiplier) {
  std::vector<std::uint8_t> outlier(cloud.size(), 0);
  if (neighbors <= 0 || cloud.empty()) return outlier;
  // Float is enough here: FrameFilter calls this after the local-origin shift.
  auto in = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<std::size_t> index;  // in → cloud
  in->reserve(cloud.size());
  index.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if (!p.allFinite()) {
      outlier[i] = 1;
      continue;
    }
    in->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                static_cast<float>(p.z())));
    index.push_back(i);
  }
  if (in->size() <= static_cast<std::size_t>(neighbors)) return outlier;  // too few to judge
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(in);
  sor.setMeanK(neighbors);
  sor.setStddevMulThresh(std_multiplier);
  pcl::Indices kept;
  sor.filter(kept);
  std::vector<std::uint8_t> keep(in->size(), 0);
  for (const auto k : kept) keep[static_cast<std::size_t>(k)] = 1;
  for (std::size_t j = 0; j < keep.size(); ++j)
    if (!keep[j]) outlier[index[j]] = 1;
  return outlier;
}

}  // namespace travex::perception
