#pragma once
// What `travex explore` writes: the final map (map/), the learned models (model/, loadable by
// `travex tour`), the figures like the paper's Figures 5 and 7 (figures/) and the path (path.csv).

#include <filesystem>

#include "travex/robot/Explorer.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::robot {

/// The navigation model of an exploration: the map's passability and each gait's planning costs.
[[nodiscard]] NavigationModel navigationModel(Explorer& explorer);

/// Writes map/, model/, figures/ and path.csv under `out`, each file atomically.
/// @throws InvalidInput when a file cannot be written.
void writeExplorationOutputs(Explorer& explorer, const std::filesystem::path& out);

}  // namespace travex::robot
