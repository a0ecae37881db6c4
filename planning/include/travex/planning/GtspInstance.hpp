#pragma once
// An instance of the (asymmetric) Generalized Travelling Salesman Problem (paper Section 4.1):
// n nodes with a cost matrix w(i, j), partitioned into m disjoint, non-empty sets; a tour visits
// exactly one node of every set and returns to its first node. The GTSPLIB text reader is
// readGtsplib().
//
// Weights are held as double. GTSPLIB weights are integers, and sums of integers below 2^53 are
// exact in double, so tour costs of GTSPLIB instances are exact integers (integral() says so).

#include <filesystem>
#include <string>
#include <vector>

namespace travex::planning {

/// A GTSP instance: value type (rule of zero), immutable after construction.
///
/// Invariants: nodeCount() ≥ 1, setCount() ≥ 1, every node in exactly one set, every set
/// non-empty, every weight finite. The diagonal w(i, i) is stored but no tour uses it.
/// Memory: n² doubles (8.5 MB for 1032 nodes).
class GtspInstance {
 public:
  GtspInstance() = default;

  /// @param name    instance name (free text)
  /// @param n       number of nodes, ≥ 1
  /// @param weights row-major n × n matrix, weights[i·n + j] = w(i, j) (cost of the arc i → j)
  /// @param sets    the partition: each set a list of 0-based node ids
  /// @throws InvalidInput when the sizes do not match, a weight is not finite, a set is empty, or
  ///         a node is in no set, in two sets, or out of range (the message names the problem).
  GtspInstance(std::string name, int n, std::vector<double> weights,
               std::vector<std::vector<int>> sets);

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] int nodeCount() const { return n_; }
  [[nodiscard]] int setCount() const { return static_cast<int>(sets_.size()); }

  /// Cost of the arc from → to. Unchecked (assert only).
  [[nodiscard]] double cost(int from, int to) const {
    return weights_[static_cast<std::size_t>(from) * static_cast<std::size_t>(n_) +
                    static_cast<std::size_t>(to)];
  }
  /// Row `from` of the matrix (n entries).
  [[nodiscard]] const double* row(int from) const {
    return weights_.data() + static_cast<std::size_t>(from) * static_cast<std::size_t>(n_);
  }
  [[nodiscard]] const std::vector<double>& weights() const { return weights_; }

  [[nodiscard]] const std::vector<std::vector<int>>& sets() const { return sets_; }
  [[nodiscard]] const std::vector<int>& set(int s) const {
    return sets_[static_cast<std::size_t>(s)];
  }
  /// The set that holds `node`.
  [[nodiscard]] int setOf(int node) const { return set_of_[static_cast<std::size_t>(node)]; }

  /// True when every weight is an integer (then tour costs are exact integers).
  [[nodiscard]] bool integral() const { return integral_; }
  /// True when w(i, j) = w(j, i) for all i ≠ j.
  [[nodiscard]] bool symmetric() const { return symmetric_; }

  /// Closed-tour cost Σ w(t_k, t_{k+1 mod size}); a tour of one node has no arcs and costs 0.
  [[nodiscard]] double tourCost(const std::vector<int>& tour) const;

  /// True when `tour` holds valid node ids, exactly one node of every set.
  [[nodiscard]] bool isTour(const std::vector<int>& tour) const;

 private:
  std::string name_;
  int n_ = 0;
  std::vector<double> weights_;
  std::vector<std::vector<int>> sets_;
  std::vector<int> set_of_;
  bool integral_ = true;
  bool symmetric_ = true;
};

/// Reads a GTSPLIB text file: TYPE GTSP or AGTSP (TYPE TSP/ATSP with GTSP_SETS and a
/// GTSP_SET_SECTION, as 207si1032's header has, reads as GTSP; text after the first word of TYPE
/// is ignored); EDGE_WEIGHT_TYPE EUC_2D (TSPLIB rounding nint(√(dx² + dy²))) or EXPLICIT with
/// EDGE_WEIGHT_FORMAT FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW (and their
/// _COL twins, which hold the same numbers in the transposed order); GTSP_SET_SECTION lines
/// `k v1 v2 … -1` with 1-based ids. The instance's name is the NAME field, else the file stem.
/// Node ids in the returned instance are 0-based (file id − 1); set k is index k − 1.
/// @throws InvalidInput naming the file and the problem: unreadable file, missing or bad
///         DIMENSION, unsupported TYPE / EDGE_WEIGHT_TYPE / EDGE_WEIGHT_FORMAT, a missing section,
///         a non-numeric or truncated section, a node in two sets or in none, an empty set, a set
///         count that disagrees with GTSP_SETS.
[[nodiscard]] GtspInstance readGtsplib(const std::filesystem::path& file);

}  // namespace travex::planning
