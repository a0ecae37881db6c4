#pragma once
// One mapping step (Algorithm 2 lines 2–3 and the descriptors): a cloud updates the colour octree
// and the colour-elevation grid together.

#include <cstddef>
#include <optional>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/mapping/ColorOctree.hpp"
#include "travex/mapping/ElevationGrid.hpp"
#include "travex/perception/ColoredCloud.hpp"

namespace travex::mapping {

/// Owns the map M2.5D (and optionally the colour octree at the grid's resolution). Value type.
class Mapper {
 public:
  /// @param geometry the fixed grid
  /// @param params elevation filter (ElevationGridOptions), obstacle_roughness, hist_radius and
  ///        scan_variance (used when a cloud comes without per-point variances)
  /// @param with_octree also build the colour octree (resolution = cell size)
  Mapper(const GridGeometry& geometry, const Parameters& params, bool with_octree);

  /// Fuses one map-frame cloud into the octree (ray casting from cloud.sensor_origin) and the
  /// grid. Points farther than max_range from the sensor origin are not added to either.
  /// @param height_variances σ_p² [m²] per point, or empty for the constant scan_variance
  /// @param max_range [m], ≤ 0: no limit
  /// @param scan   the scan the cloud belongs to (FrameInfo::global_scan), for a reader's chunks:
  ///        the elevation filter's end-of-cloud clamp (method-notes §1) then runs once per scan,
  ///        when the next scan starts or in finish(), not after every chunk of 2²⁰ points. None:
  ///        the cloud is a whole scan, clamped now.
  /// @return the number of points that fell into the grid.
  /// @throws InvalidInput when height_variances is neither empty nor one per point.
  std::size_t integrate(const perception::ColoredCloud& cloud_map,
                        const std::vector<float>& height_variances, double max_range,
                        std::optional<std::size_t> scan = std::nullopt);

  /// Ends the open scan, then recomputes passability (Eqs. 7–9) and the descriptors ta(ν).
  void finish();

  [[nodiscard]] const ElevationGrid& grid() const { return grid_; }
  [[nodiscard]] ElevationGrid& grid() { return grid_; }
  /// The octree, or nullptr when built without one.
  [[nodiscard]] const ColorOctree* octree() const { return octree_ ? &*octree_ : nullptr; }

  [[nodiscard]] double obstacleRoughness() const {
    return obstacle_roughness_;
  }                                                                 ///< ρ_obstacle [m]
  [[nodiscard]] double histRadius() const { return hist_radius_; }  ///< r_hist [m]

 private:
  ElevationGrid grid_;
  std::optional<ColorOctree> octree_;
  std::optional<std::size_t> open_scan_;  ///< a scan whose end-of-cloud clamp is pending
  double obstacle_roughness_;
  double hist_radius_;
  float scan_variance_;
};

}  // namespace travex::mapping
