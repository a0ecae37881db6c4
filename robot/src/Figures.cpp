#include "travex/robot/Figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "travex/core/Statistics.hpp"

namespace travex::robot::figures {

namespace {
const cv::Vec3b kGray(128, 128, 128);

/// A tick step of 1, 2 or 5 × 10^k giving about `n` ticks over `span`.
double niceStep(double span, int n) {
  const double raw = span / std::max(n, 1);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * mag) return m * mag;
  return 10.0 * mag;
}

std::string tickLabel(double v, double step) {
  char buf[32];
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step)));
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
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

cv::Mat stripChart(const std::vector<Series>& series, const std::string& unit,
                   const StripChartLayout& layout) {
  constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
  constexpr double kScale = 0.45;
  const cv::Scalar ink(40, 40, 40), dot(180, 110, 30), bar(200, 200, 200), mean_ink(40, 40, 220);
  int base = 0, label_w = 0;
  for (const auto& s : series)
    label_w = std::max(label_w, cv::getTextSize(s.label, kFont, kScale, 1, &base).width);
  const int rows = static_cast<int>(series.size());
  const int height = 2 * layout.margin + rows * layout.row_height + layout.axis_height;
  cv::Mat img(height, layout.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int x0 = layout.margin + label_w + 12, x1 = layout.width - layout.margin - 10;
  if (x1 <= x0 + 10) return img;  // labels wider than the image: nothing to plot

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& s : series)
    for (double v : s.values)
      if (std::isfinite(v)) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  if (!std::isfinite(lo)) {
    lo = 0.0;
    hi = 1.0;
  } else if (hi - lo <= 0.0) {
    lo -= 1.0;
    hi += 1.0;
  } else {
    const double pad = 0.05 * (hi - lo);
    lo -= pad;
    hi += pad;
  }
  const auto xOf = [&](double v) {
    return x0 + static_cast<int>(std::lround((v - lo) / (hi - lo) * (x1 - x0)));
  };

  const int plot_bottom = layout.margin + rows * layout.row_height;
  for (int r = 0; r < rows; ++r) {
    const auto& s = series[static_cast<std::size_t>(r)];
    const int yc = layout.margin + r * layout.row_height + layout.row_height / 2;
    cv::putText(img, s.label, {layout.margin, yc + 5}, kFont, kScale, ink, 1, cv::LINE_AA);
    cv::line(img, {x0, yc}, {x1, yc}, cv::Scalar(235, 235, 235), 1);
    std::vector<double> v;
    for (double x : s.values)
      if (std::isfinite(x)) v.push_back(x);
    if (v.empty()) {
      cv::putText(img, "no data", {x0 + 4, yc + 5}, kFont, kScale, cv::Scalar(150, 150, 150), 1,
                  cv::LINE_AA);
      continue;
    }
    const Summary st = summarize(v);  // the report's mean and sample std
    const double mean = st.mean, sd = st.std;
    // mean ± std can reach past the values' span (a skewed row): the bar stops at the plot.
    cv::rectangle(img, {std::max(x0, xOf(mean - sd)), yc - 4},
                  {std::min(x1, xOf(mean + sd)), yc + 4}, bar, cv::FILLED);
    for (std::size_t k = 0; k < v.size(); ++k)
      cv::circle(img, {xOf(v[k]), yc + (k % 2 ? 5 : -5)}, 3, dot, cv::FILLED, cv::LINE_AA);
    cv::line(img, {xOf(mean), yc - 10}, {xOf(mean), yc + 10}, mean_ink, 2);
  }

  // Axis with ticks and the unit.
  cv::line(img, {x0, plot_bottom}, {x1, plot_bottom}, ink, 1);
  const double step = niceStep(hi - lo, 6);
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) {
    const int x = xOf(t);
    cv::line(img, {x, plot_bottom}, {x, plot_bottom + 5}, ink, 1);
    const std::string label = tickLabel(t, step);
    const int w = cv::getTextSize(label, kFont, kScale, 1, &base).width;
    cv::putText(img, label, {x - w / 2, plot_bottom + 20}, kFont, kScale, ink, 1, cv::LINE_AA);
  }
  const std::string key = unit + "   (dots: runs, gray: mean +- std, red: mean)";
  cv::putText(img, key, {x0, plot_bottom + 40}, kFont, kScale, ink, 1, cv::LINE_AA);
  return img;
}

}  // namespace travex::robot::figures
