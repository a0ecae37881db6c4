#pragma once
// Exports of a map in the formats other tools open (issue 7): the grid's cloud as a plain coloured
// binary PLY (CloudCompare, MeshLab), the passability layer as a ROS map_server map.pgm + map.yaml
// pair, and the octree as an occupancy-only OctoMap binary .bt (octovis, octomap_server).
// Every file is written atomically (core/AtomicFile.hpp). OctoMap headers stay in the .cpp.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include "travex/mapping/ColorOctree.hpp"
#include "travex/mapping/ElevationGrid.hpp"

namespace travex::mapping {

/// Grey levels of map.pgm, as ROS map_saver writes them and map_server reads them in trinary mode
/// with negate 0, occupied_thresh 0.65, free_thresh 0.196: p = (255 − grey) / 255, so 0 → p = 1
/// (occupied), 254 → p ≈ 0.004 (free), 205 → p ≈ 0.196 (neither: unknown).
inline constexpr std::uint8_t kPgmOccupied = 0;   ///< π = 0: obstacle (roughness > ρ_obstacle)
inline constexpr std::uint8_t kPgmFree = 254;     ///< π = 1: passable
inline constexpr std::uint8_t kPgmUnknown = 205;  ///< π = NaN: unknown cell
inline constexpr double kMapServerOccupiedThresh = 0.65;
inline constexpr double kMapServerFreeThresh = 0.196;

/// Colour given in the PLY to known cells without a colour observation (PLY has no "no colour").
inline constexpr std::uint8_t kPlyUncoloredGrey = 128;

/// What writeGridPly wrote.
struct PlyExportStats {
  std::size_t points = 0;     ///< vertices = known cells of the grid
  std::size_t uncolored = 0;  ///< of them without a colour observation (grey kPlyUncoloredGrey)
};

/// Writes the grid's known cells as a binary little-endian PLY with a single `vertex` element
/// (float x, y, z [m]; uchar red, green, blue) and no camera or face element: one vertex per known
/// cell at (cell centre x, cell centre y, elevation) in the map frame, coloured with the cell's
/// colour (rounded), grey kPlyUncoloredGrey when the cell has no colour observation. Vertices in
/// linear cell order (iy · width + ix). Header comments record the local origin, so the map can
/// be placed back on georeferenced input (add it to x and y).
/// Complexity: O(cells). @throws InvalidInput naming the file when it cannot be written.
PlyExportStats writeGridPly(const ElevationGrid& grid, const std::filesystem::path& ply_file,
                            const Eigen::Vector3d& local_origin);

/// What writeMapServerMap wrote.
struct MapServerExportStats {
  int width = 0, height = 0;  ///< [px] = grid cells
  std::size_t free = 0, occupied = 0, unknown = 0;
};

/// Writes a ROS map_server map: `yaml_file` (image, resolution, origin [x0, y0, 0], negate 0,
/// occupied_thresh, free_thresh, mode trinary) and the P5 PGM it names, the same path with the
/// extension .pgm (referred to by file name, relative to the YAML as map_server resolves it).
/// One pixel per cell, row 0 = the top (largest y) row of the grid; grey from the passability
/// layer π (Eqs. 7–9): kPgmFree, kPgmOccupied, kPgmUnknown. The origin is the grid's lower-left
/// corner in the map frame (the local origin, if any, is recorded as a YAML comment).
/// Complexity: O(cells). @throws InvalidInput naming the file when it cannot be written.
MapServerExportStats writeMapServerMap(const ElevationGrid& grid,
                                       const std::filesystem::path& yaml_file,
                                       const Eigen::Vector3d& local_origin);

/// What writeOccupancyBt wrote.
struct BtExportStats {
  std::size_t nodes = 0;            ///< nodes of the tree (inner and leaves)
  std::size_t occupied_leaves = 0;  ///< leaves classified occupied (p > 0.5)
};

/// Writes the octree as an OctoMap binary file of an occupancy-only `OcTree` (header id
/// "OcTree", what octovis, octomap_server and octomap_msgs expect of a .bt): the colour tree's
/// binary stream (max-likelihood occupancy, same structure) read into an OcTree and written.
/// @throws InvalidInput naming the file when it cannot be written.
BtExportStats writeOccupancyBt(const ColorOctree& octree, const std::filesystem::path& bt_file);

}  // namespace travex::mapping
