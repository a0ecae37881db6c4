#pragma once
// The per-frame path from a cloud as read (or sensed) to points ready for the map: NaN removal,
// range / depth / field-of-view crops, the transform into the map frame, the local-origin shift,
// the box crop, voxel downsampling and statistical outlier removal, fused so that a 640×480
// RGB-D frame takes a few milliseconds (`travex bench mapping`).

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "travex/core/Parameters.hpp"
#include "travex/perception/ColoredCloud.hpp"
#include "travex/perception/Filters.hpp"

namespace travex::perception {

/// A frame after filtering, in the (shifted) map frame.
struct FilteredFrame {
  /// Map-frame points (local origin subtracted), unorganized, double. sensor_origin is the
  /// ray-casting origin, T_frame_sensor the sensor pose, both in the shifted map frame.
  ColoredCloud cloud;
  std::vector<std::uint32_t> weights;  ///< input records merged into each point (voxel counts)
  RejectCounts rejected;               ///< records dropped, one reason each
  std::size_t used = 0;                ///< input records kept (Σ weights)
};

/// Filters frames for the map. Order, and the reason a dropped record is counted under:
///  1. non-finite coordinates (nan);
///  2. p_map = T_map_frame·p − local_origin, in double;
///  3. range: min_range ≤ ‖p_map − ray origin‖ ≤ max_range (range);
///  4. depth along the optical axis and field of view, in sensor coordinates
///     T_frame_sensor⁻¹·p (range);
///  5. the box `bounds` in the shifted map frame (range);
///  6. voxel-grid averaging (voxelDownsample's rules; merged records stay `used`);
///  7. statistical outlier removal on the voxel centroids (outlier, weighted by the records each
///     centroid carries).
/// Not thread-safe: keeps its hash table between frames (one FrameFilter per thread).
class FrameFilter {
 public:
  struct Options {
    double min_range = 0.0;  ///< [m] from the ray origin; 0 = off
    /// [m] from the ray origin; 0 = off. Recordings are not range-cropped (cli.md); the
    /// simulated robot sets sensor_range.
    double max_range = 0.0;
    double min_depth = 0.0;  ///< [m] along the optical axis; 0 = off (D435: 0.2)
    double max_depth = 0.0;  ///< [m] along the optical axis; 0 = off (D435: 3.25)
    FieldOfView fov;         ///< about the optical axis; 0 = off
    /// [m] crop box in the shifted map frame (`--bounds`; z open with ±infinity); none = off.
    std::optional<Eigen::AlignedBox3d> bounds;
    double voxel_size = 0.0;    ///< [m] voxel leaf; 0 = no downsampling
    int outlier_neighbors = 0;  ///< statistical outlier removal k; 0 = off
    double outlier_std = 1.0;   ///< statistical outlier removal std multiplier

    /// voxel_size (0 → cell_size / 2), outlier_neighbors, outlier_std; crops off.
    static Options fromParameters(const Parameters& params);
  };

  FrameFilter();
  explicit FrameFilter(Options options);
  ~FrameFilter();
  FrameFilter(const FrameFilter& other);  ///< copies the options, not the scratch table
  FrameFilter& operator=(const FrameFilter& other);
  FrameFilter(FrameFilter&&) noexcept;
  FrameFilter& operator=(FrameFilter&&) noexcept;

  [[nodiscard]] const Options& options() const { return options_; }
  Options& options() { return options_; }

  /// Filters one cloud (points in its frame F, with its recorded pose T_frame_sensor).
  /// @param T_map_frame maps F to the unshifted map frame (identity when F is the map frame;
  ///        for `--pose`: T_map_sensor·T_frame_sensor⁻¹).
  /// @param local_origin [m] subtracted from every map-frame point (cli.md's local origin).
  /// @param ray_origin_map [m] overrides the ray-casting origin (`--sensor-origin`), unshifted map
  ///        frame; default: T_map_frame·cloud.sensor_origin.
  /// @throws InvalidConfig from voxelDownsample for a degenerate voxel_size.
  [[nodiscard]] FilteredFrame process(
      const ColoredCloud& cloud, const Eigen::Affine3d& T_map_frame = Eigen::Affine3d::Identity(),
      const Eigen::Vector3d& local_origin = Eigen::Vector3d::Zero(),
      const std::optional<Position3>& ray_origin_map = std::nullopt);

 private:
  Options options_;
  struct Scratch;
  std::unique_ptr<Scratch> scratch_;  // voxel hash table reused across frames
};

}  // namespace travex::perception
