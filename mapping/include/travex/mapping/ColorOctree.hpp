#pragma once
// The colour occupancy octree of the map (ARCHITECTURE: "ColorOctree wraps octomap::ColorOcTree"),
// written as octomap.ot for octovis. OctoMap headers stay in mapping/src/ColorOctree.cpp.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <optional>

#include "travex/core/Types.hpp"
#include "travex/perception/ColoredCloud.hpp"

namespace travex::mapping {

/// A colour occupancy octree built by ray casting. Value type: copies are deep, moves are cheap.
///
/// Colours: OctoMap's ColorOcTreeNode::isColorSet() treats pure white as "no colour", so
/// averageNodeColor / integrateNodeColor would overwrite a white first observation (STYLE.md §4).
/// travex keeps a colour observation count per voxel beside the tree and stores the running mean
/// of the voxel's colours with setNodeColor; colourless points never set a colour. The .ot/.bt
/// formats cannot carry the counts: a tree read from a file takes every non-white voxel as one
/// colour observation and white ones as uncoloured (octovis's convention).
/// Complexity: insertCloud O(points · range / resolution) (OctoMap's ray casting).
class ColorOctree {
 public:
  /// @param resolution [m] leaf size. @throws InvalidConfig when not positive.
  explicit ColorOctree(double resolution);
  ~ColorOctree();
  ColorOctree(const ColorOctree& other);
  ColorOctree& operator=(const ColorOctree& other);
  ColorOctree(ColorOctree&&) noexcept;
  ColorOctree& operator=(ColorOctree&&) noexcept;

  /// Ray-casts every finite point from cloud.sensor_origin (OctoMap's insertPointCloud: free
  /// space along the ray, occupied at the end), then fuses the colours of the end voxels.
  /// @param cloud_map points in the octree's frame
  /// @param max_range [m] rays are cut at this length and their end is not marked occupied or
  ///        coloured; ≤ 0: no limit
  /// @param discretize cast one ray per end voxel instead of per point (faster for dense clouds)
  void insertCloud(const perception::ColoredCloud& cloud_map, double max_range, bool discretize);

  /// Writes the full tree with colours (.ot, readable by octovis) atomically.
  /// @throws InvalidInput when the file cannot be written.
  void write(const std::filesystem::path& ot_file) const;
  /// Writes the occupancy-only binary tree (.bt) atomically. @throws InvalidInput.
  void writeBinary(const std::filesystem::path& bt_file) const;
  /// The same binary octree (occupancy only) into a stream.
  /// @return false when OctoMap reports a failure
  bool writeBinary(std::ostream& out) const;
  /// Reads a .ot (ColorOcTree, or OcTree converted to max-likelihood occupancy) or a .bt file
  /// (any id, e.g. "ColorOcTree" or "OcTree": occupancy only).
  /// @throws InvalidInput naming the file when it is missing, corrupt or of another tree type.
  static ColorOctree read(const std::filesystem::path& file);

  [[nodiscard]] std::size_t nodeCount() const;          ///< nodes of the tree (inner and leaves)
  [[nodiscard]] std::size_t leafCount() const;          ///< leaves of the tree
  [[nodiscard]] double resolution() const;              ///< [m]
  [[nodiscard]] std::size_t coloredVoxelCount() const;  ///< voxels with a colour observation

  /// Occupancy probability of the voxel at p_map, nullopt when unknown or outside the tree.
  [[nodiscard]] std::optional<double> occupancy(const Position3& p_map) const;
  /// Colour of the voxel at p_map, nullopt when it has no colour observation (white is a colour).
  [[nodiscard]] std::optional<Rgb8> colorAt(const Position3& p_map) const;

 private:
  struct Impl;
  explicit ColorOctree(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace travex::mapping
