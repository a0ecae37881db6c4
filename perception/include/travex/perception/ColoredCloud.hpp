#pragma once
// The point cloud type every reader, filter, sensor and the mapper share. PCL types never appear
// in travex's public headers; perception converts at its edge.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

#include "travex/core/Types.hpp"

namespace travex::perception {

/// A coloured (or colourless) point cloud with its sensor origin.
/// Invariants: colors is empty (a colourless cloud: geometry only, never a fake colour) or has
/// points.size() entries; intensities likewise; when organized, width·height == points.size().
/// Points may be NaN (an organized frame keeps its invalid pixels so the image grid survives).
struct ColoredCloud {
  std::vector<Eigen::Vector3d> points;  ///< [m] in `frame`, double precision
  std::vector<Rgb8> colors;             ///< per point, or empty when the input had no colour
  std::vector<float> intensities;       ///< per point, or empty
  Position3 sensor_origin = Position3::Zero();  ///< [m] ray-casting origin in `frame`
  Seconds stamp = 0.0;                          ///< [s] acquisition time
  std::string frame = "map";                    ///< frame the points are expressed in
  int width = 0;                                ///< organized width [px], 0 when unorganized
  int height = 0;                               ///< organized height [px], 0 when unorganized
  /// The sensor's pose in `frame` that the reader already applied to `points` (PCD VIEWPOINT,
  /// a PTX scan's registration matrix, an E57 scan's pose); identity when the file gives none.
  /// Affine, not rigid: PTX registration matrices may scale. Sensor coordinates of a point are
  /// T_frame_sensor⁻¹·p; `travex map --pose` replaces this pose (perception/FrameFilter.hpp).
  Eigen::Affine3d T_frame_sensor = Eigen::Affine3d::Identity();
  int scan_index = 0;  ///< 0-based scan of a multi-scan source (PTX, E57), 0 otherwise

  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] bool empty() const { return points.empty(); }
  [[nodiscard]] bool hasColor() const { return !colors.empty(); }
  /// An image-structured cloud (a depth frame). A 1×N or N×1 layout counts as unorganized.
  [[nodiscard]] bool organized() const { return width > 1 && height > 1; }
  void reserve(std::size_t n, bool with_color) {
    points.reserve(n);
    if (with_color) colors.reserve(n);
  }
};

/// Counts of records dropped on the way from a file to the map, one reason per record
/// (summary.json's points_rejected).
struct RejectCounts {
  [[nodiscard]] std::size_t total() const { return nan + no_return + no_color + range + outlier; }
  std::size_t nan = 0;        ///< NaN/Inf coordinates (and E57 invalid states)
  std::size_t no_return = 0;  ///< PTX "0 0 0" cells, depth pixels without depth
  std::size_t no_color = 0;   ///< depth pixels the paired colour camera does not see
  std::size_t range = 0;      ///< outside the range, box or field-of-view crop
  std::size_t outlier = 0;    ///< statistical outlier removal
  RejectCounts& operator+=(const RejectCounts& o) {
    nan += o.nan;
    no_return += o.no_return;
    no_color += o.no_color;
    range += o.range;
    outlier += o.outlier;
    return *this;
  }
};

}  // namespace travex::perception
