#pragma once
// Vocabulary types shared by every travex module. Units are SI unless a name says otherwise:
// positions [m], times [s], angles [rad], speeds [m/s]. Frames are named in variables
// (p_map, T_map_sensor); the map frame is x east, y north, z up.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace travex {

using Position2 = Eigen::Vector2d;  ///< [m] x, y in the map frame
using Position3 = Eigen::Vector3d;  ///< [m] x, y, z in the map frame
using CellIndex = Eigen::Array2i;   ///< (ix, iy): ix along +x, iy along +y, (0,0) lower-left
using Pose3 = Eigen::Isometry3d;    ///< rigid transform, e.g. T_map_sensor
using Seconds = double;             ///< [s]
using Meters = double;              ///< [m]
using MetersPerSecond = double;     ///< [m/s]
using GaitId = int;                 ///< index into the world's gait list (0 = default gait)

/// |ta(ν)|: bins of the colour-histogram terrain descriptor (Section 4.2: nine colour
/// prototypes). The one definition that mapping (which computes it) and learning (which reads
/// it) share.
inline constexpr int kDescriptorBins = 9;

/// 8-bit RGB colour.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8& a, const Rgb8& b) {
    return a.r == b.r && a.g == b.g && a.b == b.b;
  }
};

/// Planar robot pose in the map frame.
struct Pose2 {
  Position2 position = Position2::Zero();  ///< [m]
  double yaw = 0.0;                        ///< [rad] counter-clockwise from +x
};

}  // namespace travex
