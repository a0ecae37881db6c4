#include "travex/mapping/Render.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"

namespace travex::mapping {

namespace fs = std::filesystem;

namespace {

cv::Vec3b bgr(const Rgb8& c) { return cv::Vec3b(c.b, c.g, c.r); }
cv::Vec3b unknownAt(int r, int c) { return bgr(((r + c) & 1) ? kUnknownB : kUnknownA); }

/// Applies `fill(ix, iy)` → optional colour per cell into an image with row 0 at the top.
template <typename Fill>
cv::Mat paint(int width, int height, Fill&& fill) {
  cv::Mat img(height, width, CV_8UC3);
  for (int r = 0; r < height; ++r) {
    const int iy = height - 1 - r;
    auto* row = img.ptr<cv::Vec3b>(r);
    for (int ix = 0; ix < width; ++ix) {
      cv::Vec3b c;
      row[ix] = fill(ix, iy, c) ? c : unknownAt(r, ix);
    }
  }
  return img;
}

}  // namespace

cv::Mat renderLayer(const Layer& layer, Colormap colormap, std::pair<float, float> range) {
  const int w = static_cast<int>(layer.rows()), h = static_cast<int>(layer.cols());
  float lo = range.first, hi = range.second;
  if (std::isnan(lo) || std::isnan(hi)) {
    float mn = std::numeric_limits<float>::infinity(), mx = -mn;
    for (int i = 0; i < layer.size(); ++i) {
      const float v = layer.data()[i];
      if (std::isfinite(v)) {
        mn = std::min(mn, v);
        mx = std::max(mx, v);
      }
    }
    if (std::isnan(lo)) lo = std::isfinite(mn) ? mn : 0.0f;
    if (std::isnan(hi)) hi = std::isfinite(mx) ? mx : 1.0f;
  }
  const float span = hi > lo ? hi - lo : 1.0f;
  cv::Mat gray(h, w, CV_8U);
  for (int r = 0; r < h; ++r)
    for (int ix = 0; ix < w; ++ix) {
      const float v = layer(ix, h - 1 - r);
      gray.at<std::uint8_t>(r, ix) =
          std::isfinite(v) ? static_cast<std::uint8_t>(
                                 std::lround(255.0f * std::clamp((v - lo) / span, 0.0f, 1.0f)))
                           : 0;
    }
  cv::Mat img;
  if (colormap == Colormap::Gray)
    cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
  else
    cv::applyColorMap(gray, img,
                      colormap == Colormap::Turbo ? cv::COLORMAP_TURBO : cv::COLORMAP_VIRIDIS);
  for (int r = 0; r < h; ++r)
    for (int ix = 0; ix < w; ++ix)
      if (!std::isfinite(layer(ix, h - 1 - r))) img.at<cv::Vec3b>(r, ix) = unknownAt(r, ix);
  return img;
}

cv::Mat renderRgb(const Layer& r, const Layer& g, const Layer& b) {
  return paint(static_cast<int>(r.rows()), static_cast<int>(r.cols()),
               [&](int ix, int iy, cv::Vec3b& c) {
                 const float vr = r(ix, iy), vg = g(ix, iy), vb = b(ix, iy);
                 if (!std::isfinite(vr) || !std::isfinite(vg) || !std::isfinite(vb)) return false;
                 auto u8 = [](float v) {
                   return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 255.0f)));
                 };
                 c = cv::Vec3b(u8(vb), u8(vg), u8(vr));
                 return true;
               });
}

cv::Mat upscale(const cv::Mat& image, int scale) {
  if (scale <= 1) return image.clone();
  cv::Mat out;
  cv::resize(image, out, cv::Size(image.cols * scale, image.rows * scale), 0, 0, cv::INTER_NEAREST);
  return out;
}

void writeImage(const cv::Mat& image, const fs::path& file) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(file.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    throw InvalidInput(file.string() + ": cannot encode image: " + e.msg);
  }
  if (!ok) throw InvalidInput(file.string() + ": cannot encode image");
  writeStreamAtomically(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

void writePng(const cv::Mat& image, const fs::path& png, int scale) {
  writeImage(scale > 1 ? upscale(image, scale) : image, png);
}

void writeLayerPng(const Layer& layer, const fs::path& png, Colormap colormap,
                   std::pair<float, float> range, int scale) {
  writePng(renderLayer(layer, colormap, range), png, scale);
}

void writeRgbPng(const Layer& r, const Layer& g, const Layer& b, const fs::path& png, int scale) {
  writePng(renderRgb(r, g, b), png, scale);
}

cv::Mat renderColor(const ElevationGrid& grid) {
  const auto& geo = grid.geometry();
  return paint(geo.width, geo.height, [&](int ix, int iy, cv::Vec3b& c) {
    if (!grid.isKnown(ix, iy)) return false;
    if (!grid.hasColor(ix, iy)) {
      c = cv::Vec3b(60, 60, 60);  // known but colourless (e.g. under the robot)
      return true;
    }
    auto u8 = [](float v) {
      return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 255.0f)));
    };
    c = cv::Vec3b(u8(grid.colorB()(ix, iy)), u8(grid.colorG()(ix, iy)), u8(grid.colorR()(ix, iy)));
    return true;
  });
}

cv::Mat renderElevation(const ElevationGrid& grid) {
  return renderLayer(grid.elevation(), Colormap::Turbo);
}

cv::Mat renderRoughness(const ElevationGrid& grid, double obstacle_roughness) {
  return renderLayer(grid.roughness(), Colormap::Viridis,
                     {0.0f, static_cast<float>(std::max(obstacle_roughness, 1e-6))});
}

cv::Mat renderPassability(const ElevationGrid& grid) {
  const auto& geo = grid.geometry();
  return paint(geo.width, geo.height, [&](int ix, int iy, cv::Vec3b& c) {
    const float p = grid.passability()(ix, iy);
    if (!std::isfinite(p)) return false;
    c = p > 0.5f ? cv::Vec3b(245, 245, 245) : cv::Vec3b(20, 20, 20);
    return true;
  });
}

cv::Mat renderDominantDescriptor(const ElevationGrid& grid) {
  const auto& geo = grid.geometry();
  std::array<const float*, kDescriptorBins> d{};
  for (int k = 0; k < kDescriptorBins; ++k)
    d[static_cast<std::size_t>(k)] = grid.descriptor(k).data();
  return paint(geo.width, geo.height, [&](int ix, int iy, cv::Vec3b& c) {
    const int i = geo.linear(ix, iy);
    int best = -1;
    float best_v = -1.0f;
    for (int k = 0; k < kDescriptorBins; ++k) {
      const float v = d[static_cast<std::size_t>(k)][i];
      if (std::isfinite(v) && v > best_v) {
        best_v = v;
        best = k;
      }
    }
    if (best < 0) return false;
    c = bgr(ColorQuantizer::prototypeColor(best));
    return true;
  });
}

cv::Mat renderInformationGain(const ElevationGrid& grid, const Layer& gain) {
  Layer shown = gain;
  float mx = 0.0f;
  for (int i = 0; i < shown.size(); ++i) {
    if (!std::isfinite(grid.elevation().data()[i]))
      shown.data()[i] = kUnknown;
    else if (std::isfinite(shown.data()[i]))
      mx = std::max(mx, shown.data()[i]);
  }
  return renderLayer(shown, Colormap::Viridis, {0.0f, mx > 0.0f ? mx : 1.0f});
}

void writeGridPngs(const ElevationGrid& grid, const fs::path& dir, double obstacle_roughness,
                   int scale) {
  writePng(renderColor(grid), dir / "color.png", scale);
  writePng(renderElevation(grid), dir / "elevation.png", scale);
  writePng(renderRoughness(grid, obstacle_roughness), dir / "roughness.png", scale);
  writePng(renderPassability(grid), dir / "passability.png", scale);
  writePng(renderDominantDescriptor(grid), dir / "descriptor.png", scale);
}

}  // namespace travex::mapping
