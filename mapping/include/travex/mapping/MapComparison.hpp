#pragma once
// Layer-level comparison of a map with a reference surface (cli.md `travex evaluate`): the
// reference (a world's true elevation, or reference clouds gridded with the rules of `travex map`)
// is resampled to the map's cells, and the cells known in both are compared — coverage, elevation
// error (mean, RMSE, p95 of |error|), the passability confusion matrix and the colour error — with
// per-cell error layers for the PNG error maps. Decisions: docs/decisions/evaluation.md.

#include <Eigen/Geometry>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/mapping/ElevationGrid.hpp"
#include "travex/mapping/GridIO.hpp"

namespace travex::mapping {

/// How the reference was brought to the map's cells (cli.md: nearest neighbour when the
/// resolutions are equal or the map is finer, the mean when the map is coarser).
enum class Resampling {
  Nearest,  ///< the reference cell containing the map cell's centre
  Mean,     ///< the mean of the reference cells whose centres lie inside the map cell
};
[[nodiscard]] const char* resamplingName(Resampling r);

/// The map side of a comparison, in the comparison frame.
struct MapLayers {
  GridGeometry geometry;
  Layer elevation;                  ///< [m], NaN = unknown (a cell is known iff finite)
  Layer color_r, color_g, color_b;  ///< 0..255, NaN = no colour; all three empty = colourless
  Layer passability;                ///< π: 1 passable, 0 obstacle, NaN unknown; may be empty

  /// The layers of a grid in its own frame.
  [[nodiscard]] static MapLayers fromGrid(const ElevationGrid& grid);
  /// The layers of a grid folder (elevation required; colour and passability when present),
  /// in its local frame (add local_origin to place it back). @throws InvalidInput naming
  /// grid.yaml when the elevation layer is missing.
  [[nodiscard]] static MapLayers fromLoaded(const LoadedGrid& grid);
};

/// The reference side, on its own grid (any resolution and origin).
struct ReferenceLayers {
  std::string name;  ///< for messages, e.g. the world folder or the first reference cloud
  GridGeometry geometry;
  Layer elevation;                  ///< [m], NaN where the reference says nothing
  Layer color_r, color_g, color_b;  ///< 0..255, NaN = no colour; may be empty
  /// Passability truth (1/0), e.g. a world's geometric passability; empty = Eqs. 7–9 on the
  /// reference elevation resampled to the map's cells.
  Layer passability;
  /// [m] region coverage is counted over (a world's bounds): comparison cells whose centre lies
  /// inside it and inside the reference's known cells. None: the reference's known cells.
  std::optional<Eigen::AlignedBox2d> footprint_box;
};

struct ComparisonOptions {
  /// ρ_obstacle [m]: reference cells with a step above it to a known 8-neighbour are obstacle
  /// cells, excluded from the elevation error (the truth is ambiguous at the map's resolution).
  double obstacle_roughness = 0.25;
  /// Refuse comparison grids with more cells (the map grid grown to cover the reference).
  double max_cells = 5e7;
};

/// Elevation error statistics over the compared cells, map − reference [m].
struct ElevationErrorStats {
  std::size_t cells = 0;  ///< compared cells (overlap minus reference obstacle cells)
  double mean = 0.0;      ///< [m] signed mean (the bias)
  double std = 0.0;       ///< [m] population standard deviation
  double rmse = 0.0;      ///< [m]
  double p95 = 0.0;       ///< [m] 95th percentile of |error| (nearest rank)
  double max_abs = 0.0;   ///< [m]
};

/// Passability confusion matrix, positive = passable (truth: the reference's passability).
struct PassabilityConfusion {
  std::size_t tp = 0, fp = 0, tn = 0, fn = 0;
  /// tp / (tp + fp), nullopt when the map calls no compared cell passable.
  [[nodiscard]] std::optional<double> precision() const;
  /// tp / (tp + fn), nullopt when no compared cell is passable in truth.
  [[nodiscard]] std::optional<double> recall() const;
};

/// Codes of MapComparison::passability_agreement.
enum PassabilityCode : int {
  kAgreePassable = 0,
  kAgreeObstacle = 1,
  kFalsePassable = 2,
  kFalseObstacle = 3
};

/// The result of compareMaps. All layers are on `geometry`: the map's grid, grown on the map's
/// cell lattice to cover the reference (cells outside the map's own grid are unknown map cells).
struct MapComparison {
  GridGeometry geometry;
  GridGeometry map_geometry;  ///< the map's own grid
  Resampling resampling = Resampling::Nearest;
  double reference_resolution = 0.0;  ///< [m]

  std::size_t footprint_cells = 0;  ///< cells inside the world's bounds / the reference footprint
  std::size_t covered_cells = 0;    ///< known map cells among them
  double coverage = 0.0;            ///< covered / footprint
  std::size_t overlap_cells = 0;    ///< cells known in both (anywhere on the grid)
  std::size_t obstacle_cells = 0;   ///< overlap cells excluded as reference obstacle cells
  ElevationErrorStats elevation;
  PassabilityConfusion passability;
  std::size_t color_cells = 0;  ///< overlap cells coloured in both
  /// Mean Euclidean RGB distance on the 0–255 scale; nullopt without a coloured overlap cell.
  std::optional<double> color_error_mean;

  Layer elevation_error;        ///< [m] map − reference on compared cells, NaN elsewhere
  Layer passability_agreement;  ///< PassabilityCode per compared cell, NaN where not compared
  Layer unknown;  ///< 1 = in the footprint and unknown in the map, 0 = covered, NaN = outside
  Layer reference_elevation;  ///< [m] the reference resampled to `geometry`
};

/// Brings a reference to `target`'s cells (Resampling::Mean when target is coarser, else Nearest).
/// Colour and passability follow (mean colour, passable only if every contributing cell is).
/// @param used receives the mode, may be null
[[nodiscard]] ReferenceLayers resampleReference(const ReferenceLayers& ref,
                                                const GridGeometry& target,
                                                Resampling* used = nullptr);

/// Compares `map` with `ref` (see the file comment and cli.md's `evaluate` section).
/// Complexity O(cells of the comparison grid + reference cells).
/// @throws InvalidInput naming both when no cell is known in both (no overlap), or when the
///         comparison grid would exceed options.max_cells.
[[nodiscard]] MapComparison compareMaps(const MapLayers& map, const ReferenceLayers& ref,
                                        const ComparisonOptions& options = {});

/// Kendall's τ_b between two equally long samples (ties handled), NaN when fewer than two
/// pairs or when one sample is constant. Infinite values rank above all finite ones.
[[nodiscard]] double kendallTau(const std::vector<double>& a, const std::vector<double>& b);

/// The cli.md keys of a comparison (resolution, coverage, overlap_cells, elevation_error,
/// passability, color_error_mean) plus resampling and the counts behind them. Undefined
/// figures (precision without positives, colour error without colour) are null.
[[nodiscard]] nlohmann::json comparisonJson(const MapComparison& c);

/// Writes the error maps into `dir`, atomically: elevation_error.png (signed, blue = map too
/// low, red = map too high, white = 0, clamped at ±range_m), passability_disagreement.png
/// (white/black agreement on passable/obstacle, red = map passable but truly an obstacle, blue =
/// map obstacle but truly passable) and unknown_cells.png (red = unknown in the footprint, light
/// green = covered). Cells outside the comparison are the unknown checkerboard of Render.hpp.
/// Each map is scaled by `scale` and framed with its title and legend (Legend.hpp).
/// @param range_m [m] colour range of the elevation error; ≤ 0: max(p95, 0.01 m)
/// @return the range used [m]. @throws InvalidInput when a file cannot be written.
double writeComparisonPngs(const MapComparison& c, const std::filesystem::path& dir,
                           double range_m = 0.0, int scale = 1);

}  // namespace travex::mapping
