#pragma once
// Legends for figure panels: a title line above an image and, below it, a colour bar labelled
// with its values and unit, and swatches naming the colours (categories, the unknown
// checkerboard). A PNG on disk has no caption, so every panel travex writes for people (the
// exploration figures, tour paths, map-evaluation error maps) says what it shows.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/mapping/Render.hpp"

namespace travex::mapping {

/// A legend entry: a colour swatch and what it stands for.
struct Swatch {
  cv::Vec3b color;  ///< BGR
  std::string label;
  bool unknown = false;  ///< drawn as the unknown checkerboard instead of `color`
};

/// The value scale of a colour-mapped panel: the colour map over [lo, hi], labelled at both
/// ends and the middle, with the unit of the values.
struct ColorBar {
  float lo = 0.f;
  float hi = 1.f;
  Colormap colormap = Colormap::Viridis;
  std::string unit;
};

/// What a figure panel says about itself: a title line above the image and, below it, an
/// optional colour bar and a row (wrapped as needed) of swatches.
struct Legend {
  std::string title;
  std::optional<ColorBar> bar;
  std::vector<Swatch> swatches;
};

/// The finite [min, max] of a layer (renderLayer's automatic range); {0, 1} when the layer has
/// no finite value.
[[nodiscard]] std::pair<float, float> finiteRange(const Layer& layer);
/// `image` framed with its legend on a white panel at least 360 px wide; the image itself is
/// copied unchanged (pixel (r, c) of `image` is at (r + titleHeight, c) of the result). Text is
/// ASCII (OpenCV's Hershey fonts) and shrinks, then is cut with "...", to fit the width.
[[nodiscard]] cv::Mat annotate(const cv::Mat& image, const Legend& legend);
/// Height in pixels of the title line annotate() puts above the image.
[[nodiscard]] int titleHeight();
/// The unknown-cell checkerboard swatch, labelled `label`.
[[nodiscard]] Swatch unknownSwatch(const std::string& label = "unknown");

}  // namespace travex::mapping
