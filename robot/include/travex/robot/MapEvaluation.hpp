#pragma once
// Offline evaluation of a map against the simulator's ground truth (cli.md `travex evaluate
// --world`): the layer comparison of mapping/MapComparison.hpp with the world as reference, and,
// given a learned model, how each gait's learned planning cost per terrain agrees with the
// world's true relative cost 1/speed, and whether the model's cheapest gait per terrain is the
// world's (Eq. 13's choice). Also writes the evaluation folder (summary.json + PNG error maps)
// that `travex evaluate` and `travex explore` produce. Decisions: docs/decisions/evaluation.md.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "travex/mapping/MapComparison.hpp"
#include "travex/robot/Tour.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

/// One terrain's learned and true cost for one gait.
struct TerrainCostAgreement {
  int id = 0;
  std::string name;
  std::size_t cells = 0;       ///< model cells of this terrain with a finite planning cost
  double model_median = 0.0;   ///< median planning cost over those cells (NaN when none)
  double true_relative = 0.0;  ///< 1 / (max_speed · speed fraction) [s/m]; +inf when it cannot move
};

/// Learned versus true cost of one gait (cli.md `cost.<gait>`).
struct CostAgreement {
  std::string gait;
  /// Kendall's τ_b between model medians and true costs over the terrains with a model median;
  /// nullopt with fewer than two such terrains or when either side is constant.
  std::optional<double> rank_agreement;
  /// Mean |log(model/true)| after both are scaled so the cheapest terrain costs 1, over the
  /// terrains with a model median that the gait can walk (finite true cost); nullopt when none.
  std::optional<double> ratio_error;
  std::vector<TerrainCostAgreement> terrains;  ///< in the world's terrain order
};

/// Which gait the model and the world find cheapest on one terrain (Eq. 13's choice).
struct TerrainGaitChoice {
  int id = 0;
  std::string name;
  std::size_t cells = 0;  ///< model cells of this terrain with a finite cost in every gait
  /// The gaits of least model median, in the world's gait order: one, or several on a tie.
  std::vector<std::string> model_cheapest;
  /// The walkable gaits of least true cost 1/speed [s/m], in the world's gait order.
  std::vector<std::string> true_cheapest;
  /// Every gait in model_cheapest is in true_cheapest: whichever of its tied minima Eq. 13 takes,
  /// the model picks a truly cheapest gait.
  bool agree = false;
};

/// The model's gait choice against the world's, over the terrains at least one gait can walk and
/// on which every gait has a model median (`gait_choice` of summary.json). A per-gait ratio error
/// is scale-free per gait, so it cannot see a model whose gaits are ordered wrongly on a terrain;
/// this can. Model and true costs are each compared across gaits on their own scale: the model's
/// planning costs are Eq. 20 of v_max / v with one v_max for every gait, a strictly increasing
/// function of the true 1/v, so the true argmin is the same on either scale.
struct GaitChoiceAgreement {
  /// Share of the listed terrains where the choices agree; nullopt when none is listed.
  std::optional<double> agreement;
  /// The same share weighted by each terrain's `cells`; nullopt when they sum to 0.
  std::optional<double> agreement_cells;
  std::vector<TerrainGaitChoice> terrains;  ///< the terrains compared, in the world's order
};

/// The whole evaluation against a world.
struct MapEvaluation {
  mapping::MapComparison comparison;
  std::vector<CostAgreement> cost;  ///< per world gait; empty without a model
  /// The cross-gait check; nullopt without a model or in a world with a single gait.
  std::optional<GaitChoiceAgreement> gait_choice;
};

/// A world as a comparison reference: its elevation, colours and geometric passability, with its
/// bounds as the coverage footprint.
[[nodiscard]] mapping::ReferenceLayers worldReference(const World& world);

/// Per gait of the world: the model's planning cost ĉ_{C^g} per terrain (median over the model's
/// cells whose centre lies on that terrain, nearest world cell) against 1/speed.
/// @param model_source names the model in messages (e.g. its navigation.yaml)
/// @throws InvalidInput when the model lacks one of the world's gaits or does not overlap it.
[[nodiscard]] std::vector<CostAgreement> compareCosts(const NavigationModel& model,
                                                      const World& world,
                                                      const std::string& model_source);

/// The model's cheapest gait per terrain against the world's (GaitChoiceAgreement). Medians tie
/// when equal, true costs when equal within 10⁻⁹ relative. O(model cells · gaits).
/// @param cost compareCosts(model, world, model_source) of the same model and world
/// @param model_source names the model in messages (e.g. its navigation.yaml)
/// @return nullopt when the world has fewer than two gaits (there is no choice to check).
/// @throws InvalidInput as compareCosts, or when `cost` is not compareCosts' result for `world`.
[[nodiscard]] std::optional<GaitChoiceAgreement> compareGaitChoice(
    const NavigationModel& model, const World& world, const std::vector<CostAgreement>& cost,
    const std::string& model_source);

/// Compares a map with a world (and its learned model when given).
/// @param obstacle_roughness ρ_obstacle [m] for the reference's obstacle cells
/// @throws InvalidInput when map and world do not overlap, or as compareCosts.
[[nodiscard]] MapEvaluation evaluateAgainstWorld(const mapping::MapLayers& map, const World& world,
                                                 double obstacle_roughness,
                                                 const NavigationModel* model = nullptr,
                                                 const std::string& model_source = "model");

/// The `cost` object of cli.md: {gait: {rank_agreement, ratio_error, terrains: {...}}}.
[[nodiscard]] nlohmann::json costJson(const std::vector<CostAgreement>& cost);

/// The `gait_choice` object: {agreement, agreement_cells, terrains: {name: {model, true, agree,
/// cells, model_cheapest, true_cheapest}}}; `model` and `true` name the cheapest gait, null on a
/// tie (the tied gaits are in model_cheapest and true_cheapest).
[[nodiscard]] nlohmann::json gaitChoiceJson(const GaitChoiceAgreement& choice);

/// Writes the PNG error maps (mapping::writeComparisonPngs) and `dir`/summary.json = `head`
/// (e.g. map, against) merged with the comparison's keys, `cost` and `gait_choice` when there
/// are, and the PNG range, and `parameters` (the effective parameters) when `params` is given.
/// Every file atomically. @return the summary written. @throws InvalidInput when a file cannot be
/// written.
nlohmann::json writeEvaluation(const MapEvaluation& evaluation, const std::filesystem::path& dir,
                               nlohmann::json head, int scale = 1,
                               const Parameters* params = nullptr);

}  // namespace travex::robot
