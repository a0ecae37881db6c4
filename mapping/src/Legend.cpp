#include "travex/mapping/Legend.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace travex::mapping {

std::pair<float, float> finiteRange(const Layer& layer) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < layer.size(); ++i) {
    const float v = layer.data()[i];
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (!std::isfinite(lo)) return {0.f, 1.f};
  return {lo, hi};
}

namespace {
constexpr int kMinPanelWidth = 360;
constexpr int kMargin = 8;
constexpr int kTitleHeight = 26;
constexpr int kBarHeight = 14;
constexpr int kRowHeight = 20;
constexpr int kSwatchSize = 12;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kInk(20, 20, 20);

/// The largest scale (0.5 down to 0.35) at which `text` fits `width`, then cut with "...".
std::pair<std::string, double> fitText(std::string text, int width) {
  for (double scale = 0.5; scale >= 0.35 - 1e-9; scale -= 0.05) {
    int base = 0;
    if (cv::getTextSize(text, kFont, scale, 1, &base).width <= width) return {text, scale};
  }
  const double scale = 0.35;
  int base = 0;
  while (text.size() > 3 && cv::getTextSize(text + "...", kFont, scale, 1, &base).width > width)
    text.pop_back();
  return {text + "...", scale};
}

int textWidth(const std::string& text, double scale) {
  int base = 0;
  return cv::getTextSize(text, kFont, scale, 1, &base).width;
}

void putLabel(cv::Mat& panel, const std::string& text, cv::Point at, int width) {
  const auto [t, scale] = fitText(text, width);
  cv::putText(panel, t, at, kFont, scale, kInk, 1, cv::LINE_AA);
}

std::string number(float v) {
  std::ostringstream o;
  o << std::setprecision(3) << v;
  return o.str();
}

void drawSwatch(cv::Mat& panel, cv::Point at, const Swatch& s) {
  const cv::Rect box(at.x, at.y, kSwatchSize, kSwatchSize);
  if (s.unknown) {
    const int h = kSwatchSize / 2;
    for (int q = 0; q < 4; ++q) {
      const Rgb8 c = (q == 0 || q == 3) ? kUnknownA : kUnknownB;
      cv::rectangle(panel, cv::Rect(at.x + (q % 2) * h, at.y + (q / 2) * h, h, h),
                    cv::Scalar(c.b, c.g, c.r), cv::FILLED);
    }
  } else {
    cv::rectangle(panel, box, cv::Scalar(s.color[0], s.color[1], s.color[2]), cv::FILLED);
  }
  cv::rectangle(panel, box, kInk, 1);
}

/// Where each swatch goes when the row wraps at `width`: its x, its row and its label's width.
struct SwatchPlace {
  int x, row, label_width;
};
std::vector<SwatchPlace> layoutSwatches(const std::vector<Swatch>& swatches, int width) {
  std::vector<SwatchPlace> places;
  int x = 0, row = 0;
  for (const auto& s : swatches) {
    const int label_w = std::min(textWidth(s.label, 0.45), width / 2);
    const int w = kSwatchSize + 4 + label_w + 14;
    if (x > 0 && x + w > width) {
      x = 0;
      ++row;
    }
    places.push_back({x, row, label_w});
    x += w;
  }
  return places;
}
}  // namespace

int titleHeight() { return kTitleHeight; }

cv::Mat annotate(const cv::Mat& image, const Legend& legend) {
  cv::Mat bgr = image;
  if (image.type() != CV_8UC3) image.convertTo(bgr, CV_8UC3);
  const int width = std::max(bgr.cols, kMinPanelWidth);
  const int inner = width - 2 * kMargin;
  const int bar_h = legend.bar ? kBarHeight + 18 : 0;
  const std::vector<SwatchPlace> places = layoutSwatches(legend.swatches, inner);
  const int rows = places.empty() ? 0 : places.back().row + 1;
  const int legend_h = (bar_h > 0 || rows > 0) ? 6 + bar_h + rows * kRowHeight : 0;
  cv::Mat panel(kTitleHeight + bgr.rows + legend_h, width, CV_8UC3, cv::Scalar(255, 255, 255));
  bgr.copyTo(panel(cv::Rect(0, kTitleHeight, bgr.cols, bgr.rows)));
  putLabel(panel, legend.title, {kMargin, kTitleHeight - 8}, inner);

  int y = kTitleHeight + bgr.rows + 6;
  if (legend.bar) {
    const ColorBar& b = *legend.bar;
    Layer ramp(inner, 1);
    for (int i = 0; i < inner; ++i)
      ramp(i, 0) = b.lo + (b.hi - b.lo) * static_cast<float>(i) / static_cast<float>(inner - 1);
    cv::Mat strip = renderLayer(ramp, b.colormap, {b.lo, b.hi}), tall;
    cv::resize(strip, tall, cv::Size(inner, kBarHeight), 0, 0, cv::INTER_NEAREST);
    tall.copyTo(panel(cv::Rect(kMargin, y, inner, kBarHeight)));
    cv::rectangle(panel, cv::Rect(kMargin, y, inner, kBarHeight), kInk, 1);
    const int ty = y + kBarHeight + 14;
    const std::string lo = number(b.lo), mid = number(0.5f * (b.lo + b.hi)),
                      hi = number(b.hi) + (b.unit.empty() ? "" : " " + b.unit);
    const double sc = 0.45;
    cv::putText(panel, lo, {kMargin, ty}, kFont, sc, kInk, 1, cv::LINE_AA);
    cv::putText(panel, mid, {kMargin + inner / 2 - textWidth(mid, sc) / 2, ty}, kFont, sc, kInk, 1,
                cv::LINE_AA);
    cv::putText(panel, hi, {kMargin + inner - textWidth(hi, sc), ty}, kFont, sc, kInk, 1,
                cv::LINE_AA);
    y += bar_h;
  }
  for (std::size_t k = 0; k < places.size(); ++k) {
    const SwatchPlace& p = places[k];
    const int row_y = y + p.row * kRowHeight;
    drawSwatch(panel, {kMargin + p.x, row_y + 3}, legend.swatches[k]);
    putLabel(panel, legend.swatches[k].label, {kMargin + p.x + kSwatchSize + 4, row_y + 14},
             p.label_width);
  }
  return panel;
}

Swatch unknownSwatch(const std::string& label) { return {cv::Vec3b(0, 0, 0), label, true}; }

}  // namespace travex::mapping
