#include "WorldParams.hpp"

namespace travex::tools {

std::pair<std::shared_ptr<const robot::World>, Parameters> loadWorldWithParameters(
    const std::string& world_dir, const CommonOptions& opts) {
  auto world = std::make_shared<const robot::World>(robot::World::load(world_dir));
  const std::string source = world_dir + "/world.yaml";
  Parameters params = opts.resolve(std::string(profileName(world->profile())),
                                   world->impliedParameters(), world->parameters(), source);
  // The world's geometric truth depends on ρ_obstacle: reload when it was overridden.
  if (params.get("obstacle_roughness") != world->obstacleRoughness())
    world = std::make_shared<const robot::World>(
        robot::World::load(world_dir, params.get("obstacle_roughness")));
  return {world, params};
}

}  // namespace travex::tools
