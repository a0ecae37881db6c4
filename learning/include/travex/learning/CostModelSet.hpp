#pragma once
// The cost model C^G of all gaits (paper Section 4.3, Eq. 13): one GaitCostModel per gait, the
// best-gait cost and gait per cell, and saving/loading for reuse by the tour navigator.

#include <filesystem>
#include <string>
#include <vector>

#include "travex/core/Grid.hpp"
#include "travex/core/Random.hpp"
#include "travex/learning/CostMeasurement.hpp"
#include "travex/learning/GaitCostModel.hpp"

namespace travex::learning {

/// Eq. 20 at the gait's top speed: c_high·tanh((v_max / max_speed) / c_high), the cost of the
/// gait on ideal terrain. Decision (docs/decisions/learning.md, "Prior mean per gait"): this is
/// each gait's GP prior mean, so a gait the robot has not measured, or a terrain far from its
/// measurements, is predicted at what the gait costs at best, not at the fast gait's 1.
/// @throws InvalidConfig unless all three are positive and finite.
[[nodiscard]] double idealGaitCost(double v_max, double max_speed, double cost_high);

/// The models of all gaits over one grid.
///
/// Saved folder (format "travex-cost-model", version kFormatVersion): `cost_model.json` (grid,
/// options, gait names, per gait: the GP prior mean, IGNG network, classes with their predictions,
/// costs and gains, goals, status) and `gait_<i>.bin` (checksummed arrays: per-cell measured cost,
/// variance and count, class layers T*, T, T̂, the described mask, and the GP learning set — cells,
/// descriptors, targets). Loading rebuilds each GP from its learning set and restores the planning
/// costs exactly from T̂ and the saved class costs.
class CostModelSet {
 public:
  static constexpr int kFormatVersion = 1;

  /// @param gait_names the world's gaits in GaitId order (world.yaml; the first is the default).
  /// @param prior_means per gait, the GP prior mean (its cost before and away from any
  ///        measurement); empty = `options.gp.prior_mean` for every gait. See
  ///        idealGaitCost().
  /// @throws InvalidConfig for an empty or duplicate gait list, or prior means that are not one
  ///         positive finite value per gait.
  CostModelSet(std::vector<std::string> gait_names, const GridGeometry& geometry,
               GaitCostModel::Options options, std::vector<double> prior_means = {});

  [[nodiscard]] std::size_t size() const { return models_.size(); }
  [[nodiscard]] const std::vector<std::string>& gaitNames() const { return names_; }
  [[nodiscard]] const GridGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const GaitCostModel::Options& options() const { return options_; }
  /// The GP prior mean of each gait's model.
  [[nodiscard]] std::vector<double> priorMeans() const;
  /// @throws InvalidInput for an unknown gait id.
  [[nodiscard]] GaitCostModel& model(GaitId gait);
  [[nodiscard]] const GaitCostModel& model(GaitId gait) const;

  /// Routes a measurement to its gait's model (GaitCostModel::insertMeasurement).
  /// @throws InvalidInput for an unknown gait or a non-finite cost.
  [[nodiscard]] bool insertMeasurement(const CostObservation& observation);

  /// GaitCostModel::update for every gait, in gait order, drawing from `rng`.
  void update(const DescriptorTable& descriptors, Rng& rng, const Layer* site_mask = nullptr);

  /// GaitCostModel::classify for every gait.
  void classify(const DescriptorTable& descriptors);

  /// Eq. 13: ĉ(ν) = min_g ĉ_{C^g}(ν) over the gaits' planning costs (NaN where every gait is NaN).
  [[nodiscard]] Layer bestCost();
  /// argmin of Eq. 13 per cell (ties: the lower gait id); -1 where every gait is NaN.
  [[nodiscard]] IntLayer bestGait();

  /// Algorithm 1 lines 23–24 for the cost models: every gait has a regressor and no goals.
  [[nodiscard]] bool finished() const;
  /// Number of cost goals over all gaits.
  [[nodiscard]] std::size_t goalCount() const;

  /// Writes the folder (created if missing), each file atomically.
  /// @throws InvalidInput when it cannot be written.
  void save(const std::filesystem::path& dir) const;
  /// Reads a saved folder. @throws InvalidInput naming the file for a missing, truncated or
  /// corrupt file or another format version; nothing in memory is touched.
  static CostModelSet load(const std::filesystem::path& dir);

 private:
  std::vector<std::string> names_;
  GridGeometry geometry_;
  GaitCostModel::Options options_;
  std::vector<GaitCostModel> models_;
};

}  // namespace travex::learning
