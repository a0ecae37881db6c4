#pragma once
// The grid/ folder of cli.md: grid/grid.tif (one multi-band float32 GeoTIFF, NaN = unknown, row 0
// at the top, geotransform (x0, d, 0, y0 + H·d, 0, −d)) and grid/grid.yaml (resolution, origin,
// size, local_origin, frame, and the band names in order). GDAL stays in mapping/src/GridIO.cpp.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/mapping/ElevationGrid.hpp"

namespace travex::mapping {

/// Band names of the standard layers, in band order: elevation, elevation_variance, color_r,
/// color_g, color_b, observations, roughness, passability, descriptor_0 … descriptor_8, then
/// color_count and unobservable (travex's own, so a loaded grid resumes exactly).
[[nodiscard]] const std::vector<std::string>& standardLayerNames();

/// A grid folder read back: the geometry, the local origin, and every band by name.
struct LoadedGrid {
  std::filesystem::path dir;  ///< the grid/ folder it came from
  GridGeometry geometry;
  Eigen::Vector3d local_origin = Eigen::Vector3d::Zero();  ///< [m] shift applied before storing
  std::string frame = "map";
  std::vector<std::string> names;  ///< band names in band order
  std::vector<Layer> layers;       ///< (width, height) each, iy = 0 at the bottom

  [[nodiscard]] bool has(const std::string& name) const;
  /// @throws InvalidInput naming grid.yaml when the folder has no such layer.
  [[nodiscard]] const Layer& layer(const std::string& name) const;
  /// Rebuilds the ElevationGrid (layers named as standardLayerNames(); color_count and
  /// unobservable are optional). @throws InvalidInput when a standard layer is missing.
  [[nodiscard]] ElevationGrid toElevationGrid(const ElevationGridOptions& options = {}) const;
};

/// Writes grid_dir/grid.tif and grid_dir/grid.yaml atomically (the folder is created).
/// @param local_origin [m] the x/y shift of the map frame (zeros when nothing was shifted)
/// @param frame name of the map frame
/// @param extra_layers more bands after the standard ones (e.g. information_gain), each the
///        grid's size
/// @throws InvalidInput when a file cannot be written or an extra layer has the wrong size or a
///         duplicate name.
void saveGrid(const ElevationGrid& grid, const std::filesystem::path& grid_dir,
              const Eigen::Vector3d& local_origin, const std::string& frame,
              const std::vector<std::pair<std::string, const Layer*>>& extra_layers = {});

/// What GDAL reports about a raster file (for checks and tools; GDAL headers stay private).
struct RasterInfo {
  int width = 0, height = 0, bands = 0;
  std::array<double, 6> geotransform{};  ///< GDAL's (x0, dx, rx, y0, ry, dy)
  bool has_geotransform = false;
  std::string driver;                   ///< e.g. "GTiff"
  std::vector<std::string> band_types;  ///< GDAL data type names per band, e.g. "Float32"
  std::vector<std::string> band_names;  ///< band descriptions
};
/// Opens `file` with GDAL. @throws InvalidInput naming the file when GDAL cannot open it.
[[nodiscard]] RasterInfo inspectRaster(const std::filesystem::path& file);
/// Reads one pixel (col, row; row 0 = top) of a band (1-based) with GDAL. @throws InvalidInput.
[[nodiscard]] float readRasterPixel(const std::filesystem::path& file, int band, int col, int row);

/// Reads a grid folder written by saveGrid (or any tool following cli.md).
/// @throws InvalidInput naming the file when grid.yaml or grid.tif is missing, unreadable, or
///         inconsistent (size, band count, geotransform).
[[nodiscard]] LoadedGrid loadGrid(const std::filesystem::path& grid_dir);

}  // namespace travex::mapping
