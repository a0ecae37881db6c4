#include "travex/planning/Footprint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::planning {
namespace {

void checkRadius(double radius_m, double resolution, const char* what) {
  if (!std::isfinite(radius_m) || radius_m < 0.0)
    throw InvalidConfig(std::string(what) + ": footprint radius must be finite and >= 0, got " +
                        formatNumber(radius_m) + " m");
  if (!std::isfinite(resolution) || resolution <= 0.0)
    throw InvalidConfig(std::string(what) + ": cell size must be > 0, got " +
                        formatNumber(resolution) + " m");
}

void checkLayer(const Layer& layer, const GridGeometry& g, const char* what) {
  if (layer.rows() != g.width || layer.cols() != g.height)
    throw InvalidInput(std::string(what) + ": layer is " + std::to_string(layer.rows()) + "x" +
                       std::to_string(layer.cols()) + " cells but the grid is " +
                       std::to_string(g.width) + "x" + std::to_string(g.height));
}

/// The disc as an OpenCV structuring element of size (2R+1)², anchor at its centre.
cv::Mat discKernel(const std::vector<CellIndex>& offsets) {
  int r = 0;
  for (const CellIndex& o : offsets) r = std::max(r, std::max(std::abs(o.x()), std::abs(o.y())));
  cv::Mat kernel = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_8U);
  for (const CellIndex& o : offsets) kernel.at<std::uint8_t>(o.y() + r, o.x() + r) = 1;
  return kernel;
}

}  // namespace

std::vector<CellIndex> discOffsets(double radius_m, double resolution) {
  checkRadius(radius_m, resolution, "discOffsets");
  const double rc = radius_m / resolution;  // radius in cells
  const double limit = rc * rc * (1.0 + 1e-9) + 1e-12;
  const int r = static_cast<int>(std::floor(rc + 1e-9));
  std::vector<CellIndex> offsets;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (static_cast<double>(dx * dx + dy * dy) <= limit) offsets.emplace_back(dx, dy);
  return offsets;
}

Layer validRobotPositions(const Layer& passability, const GridGeometry& g, double robot_radius_m,
                          const std::vector<CellIndex>& known_footprint_centers) {
  checkLayer(passability, g, "validRobotPositions: passability");
  const std::vector<CellIndex> offsets = discOffsets(robot_radius_m, g.resolution);
  Layer valid = g.makeLayer(0.0f);
  if (g.size() == 0) return valid;

  // blocked = obstacle (π < 0.5) or unknown (NaN); row iy, column ix.
  cv::Mat blocked(g.height, g.width, CV_8U);
  for (int iy = 0; iy < g.height; ++iy) {
    auto* row = blocked.ptr<std::uint8_t>(iy);
    for (int ix = 0; ix < g.width; ++ix) {
      const float p = passability(ix, iy);
      row[ix] = (std::isnan(p) || p < 0.5f) ? 1 : 0;
    }
  }
  // The robot stands on its own footprint: those cells are known and passable (method-notes §9).
  for (const CellIndex& c : known_footprint_centers)
    for (const CellIndex& o : offsets) {
      const CellIndex q = c + o;
      if (g.contains(q)) blocked.at<std::uint8_t>(q.y(), q.x()) = 0;
    }

  // A centre is invalid when its disc touches a blocked cell or leaves the grid (border = blocked).
  cv::Mat dilated;
  cv::dilate(blocked, dilated, discKernel(offsets), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar(1));
  for (int iy = 0; iy < g.height; ++iy) {
    const auto* row = dilated.ptr<std::uint8_t>(iy);
    for (int ix = 0; ix < g.width; ++ix) valid(ix, iy) = row[ix] ? 0.0f : 1.0f;
  }
  return valid;
}

Layer footprintMax(const Layer& cost, const GridGeometry& g, double radius_m) {
  checkLayer(cost, g, "footprintMax: cost");
  const std::vector<CellIndex> offsets = discOffsets(radius_m, g.resolution);
  constexpr float kNone = -std::numeric_limits<float>::infinity();
  // NaN → −inf so that unknown cells never win the max; re-marked NaN when nothing was known.
  Layer work = cost.isNaN().select(Layer::Constant(cost.rows(), cost.cols(), kNone), cost);
  if (g.size() == 0) return work;
  cv::Mat view(g.height, g.width, CV_32F, work.data());
  Layer out(g.width, g.height);
  cv::Mat out_view(g.height, g.width, CV_32F, out.data());
  cv::dilate(view, out_view, discKernel(offsets), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT,
             cv::Scalar(static_cast<double>(kNone)));
  return (out == kNone).select(Layer::Constant(out.rows(), out.cols(), kUnknown), out);
}

}  // namespace travex::planning
