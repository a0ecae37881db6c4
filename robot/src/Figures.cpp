#include "travex/robot/Figures.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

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

cv::Mat upscale(const cv::Mat& image, int scale) {
  if (scale <= 1) return image.clone();
  cv::Mat out;
  cv::resize(image, out, cv::Size(), scale, scale, cv::INTER_NEAREST);
  return out;
}

int defaultScale(const GridGeometry& g) { return std::max(1, 600 / std::max(1, g.width)); }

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
      const Rgb8 c = (q == 0 || q == 3) ? mapping::kUnknownA : mapping::kUnknownB;
      cv::rectangle(panel, cv::Rect(at.x + (q % 2) * h, at.y + (q / 2) * h, h, h),
                    cv::Scalar(c.b, c.g, c.r), cv::FILLED);
    }
  } else {
    cv::rectangle(panel, box, cv::Scalar(s.color[0], s.color[1], s.color[2]), cv::FILLED);
  }
  cv::rectangle(panel, box, kInk, 1);
}

/// Rows the swatches need when wrapped to `width`.
int swatchRows(const std::vector<Swatch>& swatches, int width) {
  if (swatches.empty()) return 0;
  int rows = 1, x = 0;
  for (const auto& s : swatches) {
    const int w = kSwatchSize + 4 + std::min(textWidth(s.label, 0.45), width / 2) + 14;
    if (x > 0 && x + w > width) {
      ++rows;
      x = 0;
    }
    x += w;
  }
  return rows;
}
}  // namespace

int titleHeight() { return kTitleHeight; }

cv::Mat annotate(const cv::Mat& image, const Legend& legend) {
  cv::Mat bgr = image;
  if (image.type() != CV_8UC3) image.convertTo(bgr, CV_8UC3);
  const int width = std::max(bgr.cols, kMinPanelWidth);
  const int inner = width - 2 * kMargin;
  const int bar_h = legend.bar ? kBarHeight + 18 : 0;
  const int rows = swatchRows(legend.swatches, inner);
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
    cv::Mat strip = mapping::renderLayer(ramp, b.colormap, {b.lo, b.hi}), tall;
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
  int x = 0;
  for (const auto& s : legend.swatches) {
    const int label_w = std::min(textWidth(s.label, 0.45), inner / 2);
    const int w = kSwatchSize + 4 + label_w + 14;
    if (x > 0 && x + w > inner) {
      x = 0;
      y += kRowHeight;
    }
    drawSwatch(panel, {kMargin + x, y + 3}, s);
    putLabel(panel, s.label, {kMargin + x + kSwatchSize + 4, y + 14}, label_w);
    x += w;
  }
  return panel;
}

std::vector<Swatch> gaitSwatches(const std::vector<std::string>& gait_names) {
  std::vector<Swatch> out;
  for (std::size_t g = 0; g < gait_names.size(); ++g)
    out.push_back({gaitColor(static_cast<GaitId>(g)), gait_names[g]});
  return out;
}

Swatch unknownSwatch(const std::string& label) { return {cv::Vec3b(0, 0, 0), label, true}; }

void writePng(const std::filesystem::path& file, const cv::Mat& image) {
  mapping::writePng(image, file);
}

}  // namespace travex::robot::figures
