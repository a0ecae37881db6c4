#pragma once
// The described cells of a grid and their terrain appearance descriptors ta(ν), gathered once from
// the descriptor layers so that clustering, learning and class assignment do not walk nine layers
// per cell.

#include <Eigen/Core>
#include <cstddef>
#include <functional>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Types.hpp"

namespace travex::learning {

/// Size of the colour-histogram descriptor ta(ν) (core's kDescriptorBins).
inline constexpr int kDescriptorSize = kDescriptorBins;

/// Described cells of a grid with their descriptors, in increasing linear-index order.
///
/// A cell is described when every bin of its descriptor is finite; a cell with any NaN (or
/// infinite) bin counts as undescribed, since a partial histogram is not a descriptor.
/// Building is O(cells · dimension); lookups are O(1). Value type.
class DescriptorTable {
 public:
  DescriptorTable() = default;

  /// Gathers the described cells of `bins` (one Layer per descriptor bin, each of the grid's size).
  /// @throws InvalidInput when the number of layers is not `dimension` or a layer's size differs
  ///         from the geometry's (width, height).
  static DescriptorTable fromLayers(const GridGeometry& geometry, const std::vector<Layer>& bins,
                                    int dimension = kDescriptorSize);
  /// The same without copying layers: `bin(b)` returns the layer of bin b, e.g.
  /// `fromLayers(g, [&](int b) -> const Layer& { return grid.descriptor(b); })`.
  static DescriptorTable fromLayers(const GridGeometry& geometry,
                                    const std::function<const Layer&(int)>& bin,
                                    int dimension = kDescriptorSize);

  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] int dimension() const { return dimension_; }
  /// Number of described cells.
  [[nodiscard]] std::size_t size() const { return cells_.size(); }
  [[nodiscard]] bool empty() const { return cells_.empty(); }
  /// Linear index (GridGeometry::linear) of each described cell.
  [[nodiscard]] const std::vector<int>& cells() const { return cells_; }
  /// Descriptors, one column per described cell (dimension × size()).
  [[nodiscard]] const Eigen::MatrixXf& values() const { return values_; }
  /// Column of the cell with linear index `linear` in values(), or -1 when it is undescribed or
  /// outside the grid.
  [[nodiscard]] int columnOf(int linear) const {
    return linear >= 0 && linear < static_cast<int>(column_of_.size()) ? column_of_[linear] : -1;
  }
  [[nodiscard]] bool described(int linear) const { return columnOf(linear) >= 0; }
  /// Descriptor of described cell number `column` as doubles.
  [[nodiscard]] Eigen::VectorXd descriptor(int column) const {
    return values_.col(column).cast<double>();
  }

 private:
  GridGeometry geometry_;
  int dimension_ = kDescriptorSize;
  std::vector<int> cells_;
  Eigen::MatrixXf values_;
  std::vector<int> column_of_;
};

}  // namespace travex::learning
