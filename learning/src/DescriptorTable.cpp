#include "travex/learning/DescriptorTable.hpp"

#include <cmath>
#include <string>

#include "travex/core/Error.hpp"

namespace travex::learning {

DescriptorTable DescriptorTable::fromLayers(const GridGeometry& geometry,
                                            const std::vector<Layer>& bins, int dimension) {
  if (static_cast<int>(bins.size()) != dimension)
    throw InvalidInput("descriptors: expected " + std::to_string(dimension) +
                       " descriptor layers (descriptor_0..), got " + std::to_string(bins.size()));
  return fromLayers(
      geometry, [&](int b) -> const Layer& { return bins[static_cast<std::size_t>(b)]; },
      dimension);
}

DescriptorTable DescriptorTable::fromLayers(const GridGeometry& geometry,
                                            const std::function<const Layer&(int)>& bin,
                                            int dimension) {
  if (dimension <= 0) throw InvalidInput("descriptors: dimension must be positive");
  std::vector<const Layer*> bins(static_cast<std::size_t>(dimension));
  for (int b = 0; b < dimension; ++b) bins[static_cast<std::size_t>(b)] = &bin(b);
  for (std::size_t b = 0; b < bins.size(); ++b)
    if (bins[b]->rows() != geometry.width || bins[b]->cols() != geometry.height)
      throw InvalidInput("descriptor_" + std::to_string(b) + ": layer is " +
                         std::to_string(bins[b]->rows()) + "x" + std::to_string(bins[b]->cols()) +
                         " cells but the grid is " + std::to_string(geometry.width) + "x" +
                         std::to_string(geometry.height));
  DescriptorTable t;
  t.geometry_ = geometry;
  t.dimension_ = dimension;
  const int n = geometry.size();
  t.column_of_.assign(static_cast<std::size_t>(n), -1);
  // Column-major layers: the linear index iy * width + ix is the layer's storage order.
  std::vector<const float*> data(bins.size());
  for (std::size_t b = 0; b < bins.size(); ++b) data[b] = bins[b]->data();
  for (int i = 0; i < n; ++i) {
    bool ok = true;
    for (int b = 0; b < dimension && ok; ++b)
      ok = std::isfinite(data[static_cast<std::size_t>(b)][i]);
    if (ok) t.cells_.push_back(i);
  }
  t.values_.resize(dimension, static_cast<Eigen::Index>(t.cells_.size()));
  for (std::size_t c = 0; c < t.cells_.size(); ++c) {
    const int i = t.cells_[c];
    for (int b = 0; b < dimension; ++b)
      t.values_(b, static_cast<Eigen::Index>(c)) = data[static_cast<std::size_t>(b)][i];
    t.column_of_[static_cast<std::size_t>(i)] = static_cast<int>(c);
  }
  return t;
}

}  // namespace travex::learning
