#pragma once
// PNG renderings of grid layers (row 0 = top, the largest y, as in world-format.md and cli.md).
// Unknown cells are drawn as a neutral two-gray checkerboard (kUnknownA/kUnknownB), which no
// colormap, terrain colour or passability colour produces. All writes are atomic.

#include <filesystem>
#include <opencv2/core.hpp>
#include <utility>

#include "travex/core/Grid.hpp"
#include "travex/core/Types.hpp"
#include "travex/mapping/ElevationGrid.hpp"

namespace travex::mapping {

enum class Colormap {
  Viridis,  ///< perceptually uniform, dark blue → yellow (gains, roughness)
  Turbo,    ///< rainbow-like, for elevation
  Gray,     ///< black → white
};

inline constexpr Rgb8 kUnknownA{150, 150, 150};  ///< unknown checkerboard, even cells
inline constexpr Rgb8 kUnknownB{185, 185, 185};  ///< unknown checkerboard, odd cells

/// Automatic range: the finite minimum and maximum of the layer.
inline const std::pair<float, float> kAutoRange{std::numeric_limits<float>::quiet_NaN(),
                                                std::numeric_limits<float>::quiet_NaN()};

/// A layer through a colormap as an 8-bit BGR image (height × width, row 0 = top). Values are
/// clamped to `range`; NaN cells get the unknown checkerboard.
[[nodiscard]] cv::Mat renderLayer(const Layer& layer, Colormap colormap,
                                  std::pair<float, float> range = kAutoRange);
/// Three 0..255 layers as an 8-bit BGR image; a cell with any NaN channel is unknown.
[[nodiscard]] cv::Mat renderRgb(const Layer& r, const Layer& g, const Layer& b);

/// Nearest-neighbour enlargement: each pixel becomes scale × scale pixels (a copy for scale ≤ 1).
[[nodiscard]] cv::Mat upscale(const cv::Mat& image, int scale);
/// Writes an image atomically in the format of `file`'s extension (.png, .tif, … as OpenCV
/// encodes them; 16-bit and float images where the format holds them). It is encoded in memory
/// and written through writeStreamAtomically, so a full disk or a file-size limit is an error
/// naming the file, never a truncated image that OpenCV reported written.
/// @throws InvalidInput when the image cannot be encoded or the file cannot be written.
void writeImage(const cv::Mat& image, const std::filesystem::path& file);
/// Writes a BGR image as PNG atomically, each cell enlarged to scale × scale pixels.
/// @throws InvalidInput when the file cannot be written.
void writePng(const cv::Mat& bgr, const std::filesystem::path& png, int scale = 1);
/// renderLayer + writePng.
void writeLayerPng(const Layer& layer, const std::filesystem::path& png, Colormap colormap,
                   std::pair<float, float> range = kAutoRange, int scale = 1);
/// renderRgb + writePng.
void writeRgbPng(const Layer& r, const Layer& g, const Layer& b, const std::filesystem::path& png,
                 int scale = 1);

// Renderings of an ElevationGrid.
[[nodiscard]] cv::Mat renderColor(
    const ElevationGrid& grid);  ///< cell colours; colourless known cells dark gray
[[nodiscard]] cv::Mat renderElevation(const ElevationGrid& grid);  ///< Turbo over the known range
/// Viridis over [0, obstacle_roughness]: everything at or above the obstacle threshold is yellow.
[[nodiscard]] cv::Mat renderRoughness(const ElevationGrid& grid, double obstacle_roughness);
[[nodiscard]] cv::Mat renderPassability(
    const ElevationGrid& grid);  ///< passable white, obstacle black
/// The prototype colour of each cell's dominant descriptor bin (Fig. 9A); undescribed = unknown.
[[nodiscard]] cv::Mat renderDominantDescriptor(const ElevationGrid& grid);
/// Viridis of the gain over [0, max]; unknown grid cells drawn unknown.
[[nodiscard]] cv::Mat renderInformationGain(const ElevationGrid& grid, const Layer& gain);

/// Writes color.png, elevation.png, roughness.png, passability.png and descriptor.png into `dir`.
void writeGridPngs(const ElevationGrid& grid, const std::filesystem::path& dir,
                   double obstacle_roughness, int scale = 1);

}  // namespace travex::mapping
