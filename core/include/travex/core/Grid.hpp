#pragma once
// Geometry of a regular 2-D grid and its float layers. Layers are Eigen::ArrayXXf of size
// (width, height) indexed (ix, iy), column-major, so the linear index is iy * width + ix and a
// layer can be viewed without copying as cv::Mat(height, width, CV_32F, layer.data()) whose
// row iy counts from the bottom (smallest y). Images written to disk put row 0 at the top
// (largest y), as world-format.md and cli.md's grid.tif do: flip on I/O only. NaN = unknown.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <optional>

#include "travex/core/Types.hpp"

namespace travex {

using Layer = Eigen::ArrayXXf;     ///< (width, height); NaN marks unknown cells
using IntLayer = Eigen::ArrayXXi;  ///< (width, height); labels, counts, gait ids

inline constexpr float kUnknown = std::numeric_limits<float>::quiet_NaN();

/// A regular grid: cell (ix, iy) covers [x0 + ix·d, x0 + (ix+1)·d) × [y0 + iy·d, y0 + (iy+1)·d).
struct GridGeometry {
  double resolution = 0.05;              ///< d_ν [m]
  Position2 origin = Position2::Zero();  ///< [m] lower-left corner (x0, y0)
  int width = 0;                         ///< cells along x
  int height = 0;                        ///< cells along y

  [[nodiscard]] bool contains(const CellIndex& c) const {
    return c.x() >= 0 && c.y() >= 0 && c.x() < width && c.y() < height;
  }
  [[nodiscard]] bool contains(int ix, int iy) const {
    return ix >= 0 && iy >= 0 && ix < width && iy < height;
  }
  /// The cell containing p_map, or nullopt when p_map lies outside the grid.
  [[nodiscard]] std::optional<CellIndex> cellAt(const Position2& p_map) const {
    const CellIndex c(static_cast<int>(std::floor((p_map.x() - origin.x()) / resolution)),
                      static_cast<int>(std::floor((p_map.y() - origin.y()) / resolution)));
    if (!contains(c)) return std::nullopt;
    return c;
  }
  /// Unclamped cell coordinates of p_map (may lie outside the grid).
  [[nodiscard]] CellIndex cellOf(const Position2& p_map) const {
    return CellIndex(static_cast<int>(std::floor((p_map.x() - origin.x()) / resolution)),
                     static_cast<int>(std::floor((p_map.y() - origin.y()) / resolution)));
  }
  /// [m] centre of a cell.
  [[nodiscard]] Position2 center(const CellIndex& c) const {
    return origin + resolution * Position2(c.x() + 0.5, c.y() + 0.5);
  }
  [[nodiscard]] Position2 center(int ix, int iy) const { return center(CellIndex(ix, iy)); }
  [[nodiscard]] int linear(int ix, int iy) const { return iy * width + ix; }
  [[nodiscard]] int linear(const CellIndex& c) const { return c.y() * width + c.x(); }
  [[nodiscard]] CellIndex fromLinear(int i) const { return CellIndex(i % width, i / width); }
  [[nodiscard]] int size() const { return width * height; }
  [[nodiscard]] double sizeX() const { return width * resolution; }   ///< [m]
  [[nodiscard]] double sizeY() const { return height * resolution; }  ///< [m]

  [[nodiscard]] Layer makeLayer(float value = kUnknown) const {
    return Layer::Constant(width, height, value);
  }
  friend bool operator==(const GridGeometry& a, const GridGeometry& b) {
    return a.resolution == b.resolution && a.origin == b.origin && a.width == b.width &&
           a.height == b.height;
  }
};

/// The cells of one axis of a lattice (edges at lattice + k·resolution) that cover [lo, hi],
/// computed with cellAt's own arithmetic: floor((lo − origin)/d) is 0 and floor((hi − origin)/d)
/// is count − 1. A grid sized as floor(hi/d) − floor(lo/d) + 1 instead lost points lying exactly
/// on a cell edge (decimal coordinates, --bounds limits), where floor(x/d) and
/// floor((x − origin)/d) disagree by one. `count` is a double so that callers can check a cell
/// budget before converting to int.
struct LatticeCover {
  double origin = 0.0;  ///< [m] the first cell's lower edge
  double count = 0.0;   ///< cells
};
[[nodiscard]] inline LatticeCover coverInterval(double lo, double hi, double resolution,
                                                double lattice = 0.0) {
  double k = std::floor((lo - lattice) / resolution);
  double origin = lattice + resolution * k;
  for (int i = 0; i < 2 && std::floor((lo - origin) / resolution) < 0.0; ++i)
    origin = lattice + resolution * --k;
  return {origin, std::floor((hi - origin) / resolution) + 1.0};
}

}  // namespace travex
