#pragma once
// A simulation world (world-format.md) built from a colour-elevation grid of real scans (`travex
// world --from`): color.png from the cells' colours, elevation.png from their elevation with
// holes filled by a bounded interpolation and the rest turned into obstacles, terrain.png from a
// TerrainRules file. Decisions: docs/decisions/evaluation.md.
//
// Hole filling (bounded, deterministic, one pass over the measured cells only): from an unknown
// cell, walk each of the 8 grid directions for up to fill_distance and take the first measured
// cell met. The cell is filled when two opposite directions both met one (it lies between
// measured cells, so this interpolates and never extrapolates beyond the scan's edge); its
// elevation and colour are the inverse-distance-weighted mean (w = 1/d) of every cell met.
// Hence a gap is filled when it is at most 2·fill_distance across along some direction.
// Cells left unknown become obstacles: their elevation is raised above the highest measured cell
// by 2·ρ_obstacle, alternating with a further 2·ρ_obstacle in a checkerboard, so every such cell
// has a step above ρ_obstacle to a neighbour (world-format.md's only obstacle is geometric, and
// a flat raised plateau would otherwise be passable on top). They get the default terrain and
// the colour kHoleColor.

#include <cstddef>
#include <string>
#include <vector>

#include "travex/core/Types.hpp"
#include "travex/mapping/ElevationGrid.hpp"
#include "travex/robot/TerrainRules.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

inline constexpr Rgb8 kHoleColor{40, 40, 40};          ///< unfilled holes (obstacles)
inline constexpr Rgb8 kColorlessColor{128, 128, 128};  ///< measured cells without a colour

struct WorldBuildOptions {
  std::string name = "world";        ///< world.yaml `name` (the rules' `name` wins when given)
  double fill_distance = 0.15;       ///< [m] reach of the hole interpolation (> 0; 0 = no filling)
  double obstacle_roughness = 0.25;  ///< ρ_obstacle [m] of the built world (wall steps)
  double hist_radius = 0.25;         ///< r_hist [m] of the descriptors the rules read
  /// [m] the gridded frame's local origin, recorded as extra.local_origin (zeros: unshifted)
  Eigen::Vector3d local_origin = Eigen::Vector3d::Zero();
};

/// What was built: per-rule cell counts and how the cells came about.
struct WorldBuildReport {
  std::vector<std::size_t> terrain_cells;  ///< per rule (TerrainRules::rules order)
  std::size_t cells_measured = 0;          ///< cells with a measured elevation
  std::size_t cells_filled = 0;            ///< holes filled by interpolation
  std::size_t cells_obstacle = 0;          ///< holes beyond the bound, made obstacles
  std::size_t cells_colorless = 0;         ///< measured or filled cells without a colour
  double elevation_scale = 0.001;          ///< [m] per elevation.png unit
  double elevation_offset = 0.0;           ///< [m]
};

/// Builds the world (validated like World::load; start and bounds are world-format.md's
/// defaults, no tours). The elevation is quantised to elevation.png's units first, so the world
/// equals what loading its saved folder gives.
/// @param report receives the counts, may be null
/// @throws InvalidInput naming rules.source when the world has no valid robot position or
///         fails validation; when the grid has no measured cell.
[[nodiscard]] World buildWorld(const mapping::ElevationGrid& grid, const TerrainRules& rules,
                               const WorldBuildOptions& options,
                               WorldBuildReport* report = nullptr);

}  // namespace travex::robot
