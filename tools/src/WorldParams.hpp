#pragma once
// Loading a world for a subcommand with the parameter precedence of cli.md: profile (flag, else
// the world's) < values the world implies < the world's `parameters:` < --config < --set.

#include <memory>
#include <string>
#include <utility>

#include "Common.hpp"
#include "travex/robot/World.hpp"

namespace travex::tools {

/// @throws InvalidInput for a bad world, InvalidConfig for a bad parameter.
std::pair<std::shared_ptr<const robot::World>, Parameters> loadWorldWithParameters(
    const std::string& world_dir, const CommonOptions& opts);

}  // namespace travex::tools
