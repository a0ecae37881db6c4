#pragma once
// cli.md's local origin: georeferenced clouds (10⁵–10⁶ m) would lose millimetres in float and
// overflow OctoMap's 16-bit keys, so x and y — never z — are shifted before anything is stored
// in float or in the octree. The shift is the first input's bounding-box centre rounded to the
// cell size (so cell boundaries stay at multiples of the cell size in both frames), applied only
// when some |x| or |y| exceeds kLocalOriginThreshold.

#include <Eigen/Geometry>

namespace travex::perception {

/// [m] |x| or |y| above which coordinates are shifted (cli.md).
inline constexpr double kLocalOriginThreshold = 1e4;

/// True when some point of `bounds` (map frame, unshifted) has |x| or |y| above the threshold.
[[nodiscard]] bool needsLocalOrigin(const Eigen::AlignedBox3d& bounds);

/// The local origin [x, y, 0] [m]: the centre of `first_input` rounded to a multiple of
/// cell_size, when needsLocalOrigin(all_inputs); zero otherwise (also for empty boxes).
/// @param first_input bounds of the first input's points in the unshifted map frame
/// @param all_inputs bounds of every input's points
/// @param cell_size [m] > 0
[[nodiscard]] Eigen::Vector3d chooseLocalOrigin(const Eigen::AlignedBox3d& first_input,
                                                const Eigen::AlignedBox3d& all_inputs,
                                                double cell_size);

}  // namespace travex::perception
