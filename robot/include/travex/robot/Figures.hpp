#pragma once
// PNG figures of what the robot learned, like the paper's Figures 5 and 7: layers as colour maps
// over the grid, class labels, the dominant descriptor colour, gaits, and paths drawn on the map.
// Images put row 0 at the top (largest y). Layer colour maps, RGB images and PNG writing are
// mapping's Render (unknown cells as its two-gray checkerboard); labels and gaits draw negative
// values neutral gray.

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/mapping/Legend.hpp"
#include "travex/mapping/Render.hpp"

namespace travex::robot::figures {

/// BGR colour of a gait in the figures (fast red, tall purple as in the paper, then others).
[[nodiscard]] cv::Vec3b gaitColor(GaitId g);

/// A float layer through a colour map over [lo, hi] (clamped), mapping::renderLayer; NaN →
/// unknown checkerboard. lo ≥ hi picks the finite range of the layer.
[[nodiscard]] cv::Mat colorize(const Layer& layer, float lo = 0.f, float hi = 0.f,
                               mapping::Colormap colormap = mapping::Colormap::Viridis);
/// Integer labels in distinct colours; negative → gray.
[[nodiscard]] cv::Mat labels(const IntLayer& layer);
/// Gait per cell in gaitColor(); negative → gray.
[[nodiscard]] cv::Mat gaits(const IntLayer& layer);
/// An RGB image from three 0..255 layers (mapping::renderRgb); NaN → unknown checkerboard.
[[nodiscard]] cv::Mat rgb(const Layer& r, const Layer& g, const Layer& b);
/// `values` colour-mapped where finite, drawn over a dimmed `background` elsewhere.
[[nodiscard]] cv::Mat overlay(const cv::Mat& background, const Layer& values, float lo, float hi);
/// Draws a path (map positions with their gait) on an image of grid `g`, scaled by `scale`.
void drawPath(cv::Mat& image, const GridGeometry& g, int scale,
              const std::vector<std::pair<Position2, GaitId>>& path, int thickness = 2);
/// Draws markers (circles) at cells.
void drawCells(cv::Mat& image, const GridGeometry& g, int scale,
               const std::vector<CellIndex>& cells, const cv::Scalar& bgr);
/// Nearest-neighbour upscaling so small grids stay readable (mapping's Render).
using mapping::upscale;
/// A scale that makes the image at least ~600 px wide.
[[nodiscard]] int defaultScale(const GridGeometry& g);
// Legends (titles, colour bars, swatches) are mapping's (Legend.hpp).
using mapping::annotate;
using mapping::ColorBar;
using mapping::finiteRange;
using mapping::Legend;
using mapping::Swatch;
using mapping::titleHeight;
using mapping::unknownSwatch;
/// One swatch per gait (gaitColor(), in gait order) named by `gait_names`.
[[nodiscard]] std::vector<Swatch> gaitSwatches(const std::vector<std::string>& gait_names);

/// One row of a strip chart: a label and its values (non-finite values are left out).
struct Series {
  std::string label;
  std::vector<double> values;
};

/// Geometry of stripChart() images, for callers and tests.
struct StripChartLayout {
  int width = 900;       ///< [px] whole image
  int row_height = 30;   ///< [px] per series
  int axis_height = 46;  ///< [px] axis, ticks and unit below the rows
  int margin = 10;       ///< [px] around the plot
};

/// A horizontal strip chart of distributions (the experiment's times per method or navigator):
/// one row per series, its label on the left, every value as a dot, mean ± std as a gray bar and
/// the mean as a red tick, on one axis of "nice" ticks labelled with `unit`. Deterministic: the
/// dots of a row alternate above and below its centre line instead of being jittered randomly.
/// A row without finite values says "no data". The value range is the finite values' span,
/// padded by 5 % (±1 when they are all equal). Image height: 2·margin + rows·row_height +
/// axis_height.
[[nodiscard]] cv::Mat stripChart(const std::vector<Series>& series, const std::string& unit,
                                 const StripChartLayout& layout = {});

/// Writes a PNG atomically. @throws InvalidInput when it cannot be written.
void writePng(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace travex::robot::figures
