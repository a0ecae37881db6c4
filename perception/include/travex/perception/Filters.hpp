#pragma once
// Point-cloud filters on ColoredCloud, one function per step, each counting what it drops under
// one reason of RejectCounts. FrameFilter (FrameFilter.hpp) runs the same predicates fused into
// one pass for the per-frame hot path; these stand-alone versions are for tests and tools.
//
// Decisions (docs/decisions/perception.md): the crops and the transform run on the double
// coordinates in travex's own loops (PCL filters are float-only, which loses millimetres at
// georeferenced 10⁵–10⁶ m before the local-origin shift, and converting a frame costs more than
// the crop); the voxel grid is a hash of travex's own (measured ~10× faster than pcl::VoxelGrid
// on a 640×480 frame, `travex bench mapping`), with pcl::VoxelGrid kept as the reference it is
// tested against; statistical outlier removal is PCL's (a k-d tree travex does not duplicate).
// Outputs are unorganized unless a function says otherwise.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "travex/perception/ColoredCloud.hpp"

namespace travex::perception {

/// A camera's field of view about its optical axis (sensor frame: x right, y down, z forward).
struct FieldOfView {
  double horizontal = 0.0;  ///< [rad] full horizontal angle (about y); 0 = unlimited
  double vertical = 0.0;    ///< [rad] full vertical angle (about x); 0 = unlimited

  [[nodiscard]] bool limited() const { return horizontal > 0.0 || vertical > 0.0; }
  /// True when p_sensor lies in front of the camera (z > 0) within both half-angles.
  [[nodiscard]] bool contains(const Eigen::Vector3d& p_sensor) const;
};

/// Drops points with a NaN or infinite coordinate (counted under `nan`).
[[nodiscard]] ColoredCloud removeNonFinite(const ColoredCloud& cloud,
                                           RejectCounts* rejected = nullptr);

/// Keeps points with min_range ≤ ‖p − sensor_origin‖ ≤ max_range [m] (max_range ≤ 0: no upper
/// limit); others are counted under `range`. Non-finite points are counted under `nan`.
[[nodiscard]] ColoredCloud cropRange(const ColoredCloud& cloud, double min_range, double max_range,
                                     RejectCounts* rejected = nullptr);

/// Keeps points inside `box` [m] (bounds inclusive; use ±infinity to leave an axis open).
[[nodiscard]] ColoredCloud cropBox(const ColoredCloud& cloud, const Eigen::AlignedBox3d& box,
                                   RejectCounts* rejected = nullptr);

/// Keeps points inside the field of view, judged in the sensor frame T_frame_sensor⁻¹·p (the
/// camera pose the cloud records). Others count under `range`.
[[nodiscard]] ColoredCloud cropFieldOfView(const ColoredCloud& cloud, const FieldOfView& fov,
                                           RejectCounts* rejected = nullptr);

/// The cloud with every point, the sensor origin and the recorded sensor pose mapped by
/// T_to_from; keeps the organized layout. `to_frame` names the new frame.
[[nodiscard]] ColoredCloud transformCloud(const ColoredCloud& cloud,
                                          const Eigen::Affine3d& T_to_from,
                                          const std::string& to_frame);

/// Result of voxel-grid downsampling.
struct VoxelCloud {
  ColoredCloud cloud;                 ///< one point per occupied voxel, in first-seen order
  std::vector<std::uint32_t> counts;  ///< input points averaged into each output point
};

/// Voxel-grid downsampling: the voxels are the cubes [i·leaf, (i+1)·leaf)³ of the cloud's frame
/// (aligned with the origin, so a leaf of cell_size/2 nests in OctoMap's voxels and the grid's
/// cells); each occupied voxel yields the centroid of its points, their mean colour (rounded;
/// colourless clouds stay colourless) and mean intensity. Non-finite points are skipped.
/// Sensor origin, pose, stamp and frame are kept. O(n) expected time.
/// @throws InvalidConfig naming voxel_size when leaf ≤ 0 or so small that a voxel index
///         overflows 32 bits.
[[nodiscard]] VoxelCloud voxelDownsample(const ColoredCloud& cloud, double leaf);

/// The same with pcl::VoxelGrid<PointXYZRGB> (float, PCL's own bookkeeping): the reference the
/// hash grid is tested and benchmarked against. Finite points only; colourless in, colourless out.
[[nodiscard]] ColoredCloud voxelDownsamplePcl(const ColoredCloud& cloud, double leaf);

/// Statistical outlier removal (pcl::StatisticalOutlierRemoval): a point is an outlier when its
/// mean distance to its `neighbors` nearest neighbours exceeds the cloud's mean of that distance
/// by more than `std_multiplier` standard deviations. Non-finite points count as outliers.
/// @return one flag per point, 1 = outlier. neighbors ≤ 0 returns all zeros.
[[nodiscard]] std::vector<std::uint8_t> statisticalOutliers(const ColoredCloud& cloud,
                                                            int neighbors, double std_multiplier);

/// The points whose flag in `keep` is non-zero (colours and intensities follow).
[[nodiscard]] ColoredCloud selectPoints(const ColoredCloud& cloud,
                                        const std::vector<std::uint8_t>& keep);

}  // namespace travex::perception
