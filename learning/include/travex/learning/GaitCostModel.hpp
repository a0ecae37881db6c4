#pragma once
// The traversal cost model C^g of one gait (paper Section 4.3, Algorithms 5-10): measured costs,
// the GP regressor R, the IGNG terrain classes T, information gain, learning goals Γ_C^g and the
// planning costs ĉ_{C^g}.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Random.hpp"
#include "travex/learning/CostStore.hpp"
#include "travex/learning/DescriptorTable.hpp"
#include "travex/learning/GaussianProcess.hpp"
#include "travex/learning/Igng.hpp"
#include "travex/learning/TerrainClasses.hpp"

namespace travex {
class Parameters;
}

namespace travex::learning {

/// Options of GaitCostModel (Table 3 plus Learning.inc).
struct GaitCostModelOptions {
  GaussianProcessOptions gp;
  CostStoreOptions store;
  IgngOptions igng;
  TerrainClassesOptions classes;
  int min_learning_set = 25;   ///< n_L^min (min_learning_set)
  int min_class_size = 10;     ///< m_T (min_class_size), Eq. 24
  double lattice_size = 0.44;  ///< d_S (lattice_size) [m], Algorithm 9
  double cost_max = 20.0;      ///< c_max (cost_max), Eq. 18
  /// Merge learning pairs with bitwise-identical descriptors into one GP input with the mean
  /// target and noise σ_ε²/k (exact; method-notes §6 (i)) (gp_merge_descriptors).
  bool merge_identical_descriptors = true;
  /// learn() rebuilds the GP from scratch instead of updating it when more than this fraction of
  /// its points are added or removed at once (gp_refactorise_fraction).
  double refactorise_fraction = 0.25;
  int descriptor_size = kDescriptorSize;
  /// Every option from its parameter (cli.md names).
  static GaitCostModelOptions fromParameters(const Parameters& p);
};

/// A cost learning goal γ ∈ Γ_C^g: the sampling sites of one terrain class (Algorithm 9).
struct CostGoal {
  int class_id = -1;              ///< the terrain class T the goal samples
  double information_gain = 0.0;  ///< I_C(T) (Eq. 23); +inf while no class is certain yet
  std::vector<CellIndex> sites;   ///< candidate cells, one per lattice point at most
};

/// A terrain class with what the model knows about it.
struct ClassState {
  TerrainClass terrain;           ///< id and prototype ta(T)
  Prediction prediction;          ///< GP prediction at ta(T) (the prior before the GP exists)
  double cost = 0.0;              ///< ĉ(T) = μ̂_c(ta(T)) clamped to [1e-3, c_max] (Eq. 15, 18)
  double information_gain = 0.0;  ///< I_C(T) (Eq. 23)
  int interior_cells = 0;         ///< cells of the learning class T (eroded)
  int measured_cells = 0;         ///< |{ν : T(ν) = T} ∩ L| (Eq. 24)
  bool pruned = false;            ///< pruned by Algorithm 9 line 9 in the last identifyGoals()
};

/// Per-cell GP prediction layers for figures (paper Figure 5G, 5H). NaN = undescribed.
struct PredictionLayers {
  Layer mean;      ///< μ̂_c(ta(ν))
  Layer variance;  ///< latent σ̂_c²(ta(ν))
  Layer entropy;   ///< H (Eq. 16)
};

/// One gait's cost model.
///
/// Typical cycle (Algorithm 1 at the Table 4 rates): insertMeasurement() at 20 Hz; update() at
/// 0.1 Hz, which is learn() (Algorithm 5), cluster() (Algorithm 7), computeInformationGain()
/// (Algorithm 8), identifyGoals() (Algorithm 9) and planningCost() (Algorithm 10). The steps are
/// public so that they can also run separately.
///
/// Complexity: learn() is O(k n²) for k changed GP points (O(n³/3) when it rebuilds);
/// cluster() O(n_IGNG · neurons + cells · classes); the rest O(cells · classes).
/// Bad input (descriptor layers of the wrong number or size, non-finite costs) throws InvalidInput
/// before anything changes, so the model stays usable. Value type.
class GaitCostModel {
 public:
  using Options = GaitCostModelOptions;

  /// @param name the gait's name (for messages and saving).
  /// @throws InvalidConfig for out-of-range options.
  GaitCostModel(const GridGeometry& geometry, Options options, std::string name = "");

  /// Algorithm 5 line 3 ("insertIfNovel"): stores z (Eq. 20 cost) at `cell` and its
  /// 8-neighbourhood (Eq. 22) when novel (CostStore::isNovel with the GP prediction at the cell's
  /// descriptor and the gain of its learning class). A cell without a descriptor, or a model
  /// without a GP, stores every measurement.
  /// @return whether it was stored (false also for a cell outside the grid).
  /// @throws InvalidInput for a non-finite z.
  [[nodiscard]] bool insertMeasurement(const CellIndex& cell, double z);

  /// Stores z at `cell` and its 8-neighbourhood (Eq. 22) without the novelty test (e.g. to replay
  /// recorded measurements). @return false for a cell outside the grid.
  /// @throws InvalidInput for a non-finite z.
  [[nodiscard]] bool storeMeasurement(const CellIndex& cell, double z);

  /// Algorithm 5 lines 4–8: learning set L = cells with a descriptor and a measured cost (one pair
  /// per cell); the GP is (re)learned when |L| ≥ n_L^min, incrementally where possible, and
  /// dropped while |L| < n_L^min.
  /// @throws InvalidInput when the descriptors do not fit the model's grid or size.
  void learn(const DescriptorTable& descriptors);
  void learn(const std::vector<Layer>& descriptor_layers);

  /// Algorithm 7: one IGNG batch from the described cells (draws from `rng`), Eq. 17 assignment
  /// and erosion to the learning classes.
  /// @throws InvalidInput when the descriptors do not fit the model's grid or size.
  void cluster(const DescriptorTable& descriptors, Rng& rng);
  void cluster(const std::vector<Layer>& descriptor_layers, Rng& rng);

  /// Eq. 17 assignment and erosion of the map's current cells to the classes of the last
  /// cluster() round, without learning: no IGNG batch, no GP change, the goals kept. The planning
  /// costs (Algorithm 10) then cover the cells mapped since that round. Decision
  /// (docs/decisions/learning.md, "Classifying between learning rounds"): learning runs at
  /// 0.1 Hz (Table 4) but planning at 1 Hz, and a cell first seen after the last round would
  /// otherwise cost c_max as an undescribed cell; on courtyard-large the robot then routed
  /// around whatever it had seen last. Nothing changes while no class exists.
  /// @throws InvalidInput when the descriptors do not fit the model's grid or size.
  void classify(const DescriptorTable& descriptors);

  /// Algorithm 8 (Eqs. 23–24): I_C(T) = max(½ ln(σ̂²_T / σ̂²_GT), 0) for every class represented
  /// on the eroded grid, σ̂²_GT the largest prototype variance among classes with more than m_T
  /// measured cells; +inf for every class while no class qualifies or no GP exists yet.
  void computeInformationGain();

  /// Algorithm 9: for each point of the lattice of size d_S, the closest cell within √2/2·d_S
  /// that is an interior (eroded) cell of a class with I_C > 0, has no measured cost and, when
  /// `site_mask` is given, has a finite mask value > 0.5 (e.g. valid robot positions); classes with
  /// gain but no site are pruned for this round (I_C := 0).
  /// @return Γ_C^g, one goal per informative class, ordered by class id.
  const std::vector<CostGoal>& identifyGoals(const Layer* site_mask = nullptr);

  /// Algorithm 10 (Eq. 18): dilates the learning classes to the planning classes and returns the
  /// per-meter cost per cell: ĉ(T̂(ν)) where T̂(ν) ≠ ∅, c_max on described cells without a class,
  /// NaN on undescribed cells. Recomputed only when something changed.
  const Layer& planningCost();

  /// learn, cluster, computeInformationGain, identifyGoals, planningCost.
  void update(const DescriptorTable& descriptors, Rng& rng, const Layer* site_mask = nullptr);

  // Status.
  [[nodiscard]] const std::string& name() const { return name_; }
  /// The GP exists ("R^g ≠ ∅", Algorithm 1 line 24).
  [[nodiscard]] bool learned() const { return learned_; }
  [[nodiscard]] std::size_t learningSetSize() const { return learning_set_size_; }
  [[nodiscard]] std::size_t goalCount() const { return goals_.size(); }
  [[nodiscard]] const std::vector<CostGoal>& goals() const { return goals_; }
  [[nodiscard]] const std::vector<ClassState>& classes() const { return classes_; }
  /// Measurements stored / rejected as not novel by insertMeasurement().
  [[nodiscard]] std::size_t measurementsStored() const { return stored_; }
  [[nodiscard]] std::size_t measurementsRejected() const { return rejected_; }
  [[nodiscard]] const GaussianProcess& regressor() const { return gp_; }
  [[nodiscard]] const Igng& igng() const { return igng_; }
  [[nodiscard]] const CostStore& store() const { return store_; }
  [[nodiscard]] const TerrainClasses& terrainClasses() const { return terrain_; }
  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const Options& options() const { return options_; }
  /// The cached planning costs of the last planningCost() (or of a loaded model).
  [[nodiscard]] const Layer& planningCostLayer() const { return planning_cost_; }
  /// The class state of class `id`, or nullptr.
  [[nodiscard]] const ClassState* findClass(int id) const;

  // Layers for figures (paper Figure 5).
  [[nodiscard]] const Layer& measuredCost() const { return store_.costLayer(); }
  [[nodiscard]] const Layer& measuredVariance() const { return store_.varianceLayer(); }
  [[nodiscard]] const IntLayer& assignedClasses() const { return terrain_.assigned(); }
  [[nodiscard]] const IntLayer& learningClasses() const { return terrain_.learning(); }
  [[nodiscard]] const IntLayer& planningClasses() const { return terrain_.planning(); }
  /// GP prediction per described cell at its own descriptor (costly: O(unique descriptors · n²)).
  [[nodiscard]] PredictionLayers predictCells() const;
  /// I_C(T(ν)) per cell: the class gain on learning-class cells, 0 on other described cells, NaN
  /// on undescribed cells.
  [[nodiscard]] Layer informationGainLayer() const;

 private:
  friend struct ModelArchive;

  /// A GP input: one cell, or all cells with one identical descriptor.
  struct Group {
    std::vector<float> descriptor;
    double sum_y = 0.0;
    int count = 0;
    bool in_gp = false;
    bool dirty = false;
    int gp_count = 0;  ///< count when last written to the GP
  };
  struct CellEntry {
    std::int64_t group = 0;
    double y = 0.0;
  };
  struct VectorHash {
    std::size_t operator()(const std::vector<float>& v) const;
  };

  void checkDescriptors(const DescriptorTable& d) const;
  std::int64_t groupFor(const std::vector<float>& descriptor, int cell);
  void removeFromGroup(std::int64_t group, double y);
  void rebuildGp();
  void refreshPredictions();
  void fillPlanningLayer();  ///< Eq. 18 from T̂ and the class costs
  double classGain(int class_id) const;
  int classIndex(int class_id) const;

  std::string name_;
  GridGeometry geometry_;
  Options options_;
  CostStore store_;
  GaussianProcess gp_;
  Igng igng_;
  TerrainClasses terrain_;
  DescriptorTable descriptors_;
  bool has_descriptors_ = false;
  std::size_t descriptors_version_ = 0;

  // Learning set bookkeeping (cell → group → GP point).
  std::map<int, CellEntry> cells_;
  std::map<std::int64_t, Group> groups_;
  std::unordered_map<std::vector<float>, std::int64_t, VectorHash> group_of_descriptor_;
  std::int64_t next_group_ = 0;
  bool learned_ = false;
  std::size_t learning_set_size_ = 0;

  std::vector<ClassState> classes_;
  std::vector<CostGoal> goals_;
  Layer planning_cost_;
  std::size_t gp_version_ = 0, classes_version_ = 0;
  std::size_t predicted_gp_version_ = ~std::size_t{0}, predicted_classes_version_ = ~std::size_t{0};
  std::size_t query_classes_version_ = ~std::size_t{0};
  bool planning_dirty_ = true;
  std::size_t stored_ = 0, rejected_ = 0;

  // One-entry prediction cache for insertMeasurement (the robot stays on a cell for many samples).
  mutable int cache_cell_ = -1;
  mutable std::size_t cache_version_ = 0;
  mutable Prediction cache_prediction_;
};

}  // namespace travex::learning
