#pragma once
// Recorded clouds gridded into an ElevationGrid with the elevation rules of `travex map` (the
// same reader, frame filter, noise models and Kalman elevation filter), without the octree:
// what `travex evaluate --reference` and `travex world --from` build from real scans.

#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/mapping/ElevationGrid.hpp"

namespace travex::mapping {

struct CloudGridOptions {
  double cell_size = 0.05;  ///< [m] d_ν
  /// `--pose` of `world` (as `travex map --pose`): the sensor's pose in the map frame, replacing
  /// each input's own pose (PCD VIEWPOINT, PTX/E57 scan pose). None: the inputs' own frames.
  std::optional<Eigen::Affine3d> T_map_sensor;
  /// [m] `--sensor-origin`: the ray-casting origin, replacing the inputs' recorded ones, in the
  /// frame the points are gridded in, unshifted: the map frame of `world --pose`, the output frame
  /// (after T_out_map) of `evaluate --transform`, as `travex map --sensor-origin` is in the frame
  /// of its map. Without an octree it matters only as the point `max_range` measures from.
  std::optional<Position3> sensor_origin;
  /// `evaluate --transform`: a rigid transform of the map frame (the inputs' own frames or
  /// T_map_sensor's) into the output frame, p_out = T_out_map·p_map − output_origin. It is
  /// applied where `travex map` applies its pose, before the crops, voxel grid, outlier removal
  /// and noise model, so gridding under T_out_map is `travex map --pose T_out_map·T_map_sensor`.
  /// None: the identity.
  std::optional<Eigen::Affine3d> T_out_map;
  /// [m] local origin of the output frame (e.g. the evaluated map's); none = chosen from the
  /// points in the output frame by cli.md's rule (shifted when a coordinate exceeds 10⁴ m).
  std::optional<Eigen::Vector3d> output_origin;
  /// [m] crop in the (shifted) output frame (`--bounds`), of the points before the voxel grid
  /// and of the grid, as `travex map --bounds`; none = everything.
  std::optional<Eigen::AlignedBox2d> bounds;
  /// [m] cell edges lie at lattice_origin + k·cell_size (to share another grid's cells); none =
  /// at multiples of cell_size, as `travex map` places them.
  std::optional<Position2> lattice_origin;
  double max_range = 0.0;            ///< [m] drop points farther from the sensor; 0 = keep all
  double max_cells = 2e7;            ///< refuse larger grids (`--max-cells`)
  std::string noise_model = "auto";  ///< auto | depth | constant, as `travex map --noise-model`
  bool progress = false;
};

struct GriddedClouds {
  ElevationGrid grid;                                      ///< passability and descriptors done
  Eigen::Vector3d local_origin = Eigen::Vector3d::Zero();  ///< [m] of the output frame
  std::size_t records = 0;                                 ///< records read (points_in)
  std::size_t points_used = 0;                             ///< records that survived the filters
  std::size_t points_in_grid = 0;                          ///< points fused into the grid
  /// The noise model used: depth, constant or mixed (as `travex map`'s summary `noise_model`).
  std::string noise_model;
};

/// Reads, filters and grids `paths` (every input validated before anything is fused).
/// @param params elevation filter, obstacle_roughness, hist_radius, scan_variance, the frame
///        filter parameters and scanning_duration, as `travex map` uses them
/// @throws InvalidInput naming the file (missing, unreadable, no point inside the crop);
///         InvalidConfig naming --bounds / --max-cells when the grid would be empty or too big,
///         --noise-model for a name other than auto, depth, constant.
[[nodiscard]] GriddedClouds gridClouds(const std::vector<std::filesystem::path>& paths,
                                       const Parameters& params, const CloudGridOptions& options);

}  // namespace travex::mapping
