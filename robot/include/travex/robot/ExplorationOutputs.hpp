#pragma once
// What `travex explore` writes: the final map (map/), the learned models (model/, loadable by
// `travex tour`), the figures like the paper's Figures 5 and 7 (figures/) and the path (path.csv).

#include <filesystem>

#include "travex/robot/Explorer.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::robot {

/// The navigation model of an exploration: the map's passability and each gait's planning costs.
/// Takes the explorer non-const because it brings each gait model's cached planning cost
/// (Algorithm 10) up to date first; nothing else of the explorer changes.
[[nodiscard]] NavigationModel navigationModel(Explorer& explorer);

/// Writes model/, map/, figures/, path.csv and evaluation/ under `out`, each file atomically.
/// Non-const only through navigationModel(); it may be called during a run as well as after one.
/// @throws InvalidInput when a file cannot be written.
void writeExplorationOutputs(Explorer& explorer, const std::filesystem::path& out);

}  // namespace travex::robot
