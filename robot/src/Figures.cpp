#include "travex/robot/Figures.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace travex::robot::figures {

namespace {
const cv::Vec3b kGray(128, 128, 128);
}  // namespace

cv::Vec3b gaitColor(GaitId g) {
  static const cv::Vec3b colors[] = {{40, 40, 220}, {200, 60, 160}, {60, 180, 60}, {220, 160, 40}};
  if (g < 0) return kGray;
  return colors[static_cast<std::size_t>(g) % 4];
}

cv::Mat colorize(const Layer& layer, float lo, float hi, mapping::Colormap colormap) {
  return mapping::renderLayer(layer, colormap, lo < hi ? std::pair{lo, hi} : mapping::kAutoRange);
}

cv::Mat labels(const IntLayer& layer) {
  const int W = static_cast<int>(layer.rows()), H = static_cast<int>(layer.cols());
  cv::Mat out(H, W, CV_8UC3);
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) {
      const int v = layer(ix, iy);
      cv::Vec3b c = kGray;
      if (v >= 0) {
        // Golden-angle hues: neighbouring labels get clearly different colours.
        const double hue = std::fmod(v * 137.508, 360.0) / 2.0;
        cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 200, 230)), bgr;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        c = bgr.at<cv::Vec3b>(0, 0);
      }
      out.at<cv::Vec3b>(H - 1 - iy, ix) = c;
    }
  return out;
}

cv::Mat gaits(const IntLayer& layer) {
  const int W = static_cast<int>(layer.rows()), H = static_cast<int>(layer.cols());
  cv::Mat out(H, W, CV_8UC3);
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) out.at<cv::Vec3b>(H - 1 - iy, ix) = gaitColor(layer(ix, iy));
  return out;
}

cv::Mat rgb(const Layer& r, const Layer& g, const Layer& b) { return mapping::renderRgb(r, g, b); }

cv::Mat overlay(const cv::Mat& background, const Layer& values, float lo, float hi) {
  cv::Mat dim = background * 0.45;
  const cv::Mat col = colorize(values, lo, hi);
  const int W = static_cast<int>(values.rows()), H = static_cast<int>(values.cols());
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix)
      if (std::isfinite(values(ix, iy)))
        dim.at<cv::Vec3b>(H - 1 - iy, ix) = col.at<cv::Vec3b>(H - 1 - iy, ix);
  return dim;
}

namespace {
cv::Point pixel(const GridGeometry& g, int scale, const Position2& p) {
  const double x = (p.x() - g.origin.x()) / g.resolution * scale;
  const double y = (g.height - (p.y() - g.origin.y()) / g.resolution) * scale;
  return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y))};
}
}  // namespace

void drawPath(cv::Mat& image, const GridGeometry& g, int scale,
              const std::vector<std::pair<Position2, GaitId>>& path, int thickness) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const cv::Vec3b c = gaitColor(path[i].second);
    cv::line(image, pixel(g, scale, path[i - 1].first), pixel(g, scale, path[i].first),
             cv::Scalar(c[0], c[1], c[2]), thickness, cv::LINE_AA);
  }
  if (!path.empty())
    cv::circle(image, pixel(g, scale, path.front().first), 3 * thickness, cv::Scalar(255, 255, 255),
               -1, cv::LINE_AA);
}

void drawCells(cv::Mat& image, const GridGeometry& g, int scale,
               const std::vector<CellIndex>& cells, const cv::Scalar& bgr) {
  for (const auto& c : cells)
    cv::circle(image, pixel(g, scale, g.center(c)), std::max(3, scale), bgr, 2, cv::LINE_AA);
}

int defaultScale(const GridGeometry& g) { return std::max(1, 600 / std::max(1, g.width)); }

std::vector<Swatch> gaitSwatches(const std::vector<std::string>& gait_names) {
  std::vector<Swatch> out;
  for (std::size_t g = 0; g < gait_names.size(); ++g)
    out.push_back({gaitColor(static_cast<GaitId>(g)), gait_names[g]});
  return out;
}

void writePng(const std::filesystem::path& file, const cv::Mat& image) {
  mapping::writePng(image, file);
}

}  // namespace travex::robot::figures
