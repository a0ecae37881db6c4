#pragma once
// Terrain class assignment (Eq. 17), erosion to the learning classes T and dilation to the
// planning classes T̂ (paper Section 4.3.3; method-notes §5 for the missing Appendix S1).

#include <map>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/learning/DescriptorTable.hpp"
#include "travex/learning/Igng.hpp"

namespace travex {
class Parameters;
}

namespace travex::learning {

/// Label of a cell without a class (∅) in class layers.
inline constexpr int kNoClass = -1;

/// Options of TerrainClasses (Table 3).
struct TerrainClassesOptions {
  int erode_steps = 2;   ///< n_erode^steps
  int dilate_steps = 3;  ///< n_dilate^steps
  int dilate_size = 2;   ///< n_dilate^size: window half-width [cells] (2 → 5×5)
  /// erode_steps, dilate_steps, dilate_size.
  static TerrainClassesOptions fromParameters(const Parameters& p);
};

/// Class layers of one grid. Labels are TerrainClass ids; kNoClass = ∅.
///
/// - assigned T*: every described cell takes its nearest prototype (Eq. 17), O(cells·classes·dim);
/// - learning T: erosion, n_erode^steps times, where a cell keeps its label only if all 8
///   neighbours carry the same label (cells outside the grid and undescribed cells count as ∅);
///   done per class with cv::erode (3×3), O(steps·classes·cells);
/// - planning T̂: dilation of T, n_dilate^steps times (synchronously), where every described ∅
///   cell with labelled cells in its (2 n_dilate^size + 1)² window takes the most frequent label
///   there; ties go to the class of higher predicted cost, then to the lower id; counts per class
///   with cv::boxFilter, O(steps·classes·cells).
class TerrainClasses {
 public:
  using Options = TerrainClassesOptions;

  explicit TerrainClasses(Options options = Options());

  /// Eq. 17 assignment and erosion (Algorithm 7 lines 7–9).
  /// @throws InvalidInput when a class prototype's size differs from the descriptor dimension.
  void update(const DescriptorTable& descriptors, const std::vector<TerrainClass>& classes);
  /// Dilation (Algorithm 10 line 2) with the classes' predicted costs for ties (by class id;
  /// a missing id counts as −∞).
  void dilate(const std::map<int, double>& class_cost);

  [[nodiscard]] const IntLayer& assigned() const { return assigned_; }
  [[nodiscard]] const IntLayer& learning() const { return learning_; }
  [[nodiscard]] const IntLayer& planning() const { return planning_; }
  [[nodiscard]] const Options& options() const { return options_; }

  /// Restores saved layers (model loading); `described` marks described cells.
  void restore(IntLayer assigned, IntLayer learning, IntLayer planning, IntLayer described);
  [[nodiscard]] const IntLayer& describedMask() const { return described_; }

  // Building blocks, also used by the tests.
  /// Eq. 17 over described cells; undescribed cells are kNoClass.
  static IntLayer assign(const DescriptorTable& descriptors,
                         const std::vector<TerrainClass>& classes);
  /// Erosion of a label layer (see the class comment).
  static IntLayer erode(const IntLayer& labels, int steps);
  /// Dilation of a label layer onto the cells with described(ix, iy) != 0.
  static IntLayer dilate(const IntLayer& labels, const IntLayer& described, int steps,
                         int half_width, const std::map<int, double>& class_cost);

 private:
  Options options_;
  IntLayer assigned_, learning_, planning_, described_;
};

}  // namespace travex::learning
