#pragma once
// Offline evaluation of a map against the simulator's ground truth (cli.md `travex evaluate
// --world`): the layer comparison of mapping/MapComparison.hpp with the world as reference, and,
// given a learned model, how each gait's learned planning cost per terrain agrees with the
// world's true relative cost 1/speed. Also writes the evaluation folder (summary.json + PNG
// error maps) that `travex evaluate` and `travex explore` produce. Decisions:
// docs/decisions/evaluation.md.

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

/// The whole evaluation against a world.
struct MapEvaluation {
  mapping::MapComparison comparison;
  std::vector<CostAgreement> cost;  ///< per world gait; empty without a model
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

/// Compares a map with a world (and its learned model when given).
/// @param obstacle_roughness ρ_obstacle [m] for the reference's obstacle cells
/// @throws InvalidInput when map and world do not overlap, or as compareCosts.
[[nodiscard]] MapEvaluation evaluateAgainstWorld(const mapping::MapLayers& map, const World& world,
                                                 double obstacle_roughness,
                                                 const NavigationModel* model = nullptr,
                                                 const std::string& model_source = "model");

/// The `cost` object of cli.md: {gait: {rank_agreement, ratio_error, terrains: {...}}}.
[[nodiscard]] nlohmann::json costJson(const std::vector<CostAgreement>& cost);

/// Writes the PNG error maps (mapping::writeComparisonPngs) and `dir`/summary.json = `head`
/// (e.g. map, against) merged with the comparison's keys, `cost` when there is one, and the
/// PNG range, and `parameters` (the effective parameters) when `params` is given. Every file
/// atomically. @return the summary written. @throws InvalidInput when a file cannot be written.
nlohmann::json writeEvaluation(const MapEvaluation& evaluation, const std::filesystem::path& dir,
                               nlohmann::json head, int scale = 1,
                               const Parameters* params = nullptr);

}  // namespace travex::robot
