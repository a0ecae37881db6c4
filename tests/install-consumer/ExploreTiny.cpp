// Explores a world folder with the proposed method (Algorithm 1) through an installed travex and
// prints what the exploration did and learned, one `key value` per line, for
// RunInstallConsumer.cmake. Usage: explore_tiny WORLD_DIR

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "travex/core/Parameters.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/World.hpp"

namespace {

/// Median of `cost` over the cells of terrain `id` in the world's ground truth; NaN if none.
double medianOver(const travex::Layer& cost, const travex::robot::World& world, int id) {
  const travex::IntLayer& ids = world.terrainIds();
  if (ids.rows() != cost.rows() || ids.cols() != cost.cols())
    throw std::runtime_error("the map's grid is not the world's");
  std::vector<double> v;
  for (Eigen::Index i = 0; i < cost.size(); ++i)
    if (ids(i) == id && std::isfinite(cost(i))) v.push_back(cost(i));
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: explore_tiny WORLD_DIR\n";
    return 2;
  }
  try {
    const std::string dir = argv[1];
    auto world = std::make_shared<const travex::robot::World>(travex::robot::World::load(dir));
    // The parameters `travex explore` gives a world without flags: its profile, the values its
    // own keys imply, then its `parameters:` node.
    travex::Parameters params(world->profile());
    for (const auto& [name, value] : world->impliedParameters()) params.set(name, value, "world");
    params.applyYaml(world->parameters(), dir + "/world.yaml");
    const auto options = travex::robot::ExplorerOptions::fromParameters(
        params, travex::robot::ExplorationMethod::Proposed);
    travex::robot::Explorer explorer(world, params, options, 1);
    const travex::robot::ExplorationResult r = explorer.run();
    // The fast gait's learned planning cost (Eq. 12) on tiny's terrains 0 (pavement), 1 (turf).
    const travex::Layer& fast = explorer.models().model(0).planningCost();
    const double pavement = medianOver(fast, *world, 0), turf = medianOver(fast, *world, 1);
    std::cout << "finished " << (r.finished ? 1 : 0) << "\n"
              << "reason " << r.reason << "\n"
              << "exploration_time_s " << r.exploration_time << "\n"
              << "frames " << r.frames << "\n"
              << "path_length_m " << r.path_length << "\n"
              << "explored_area_m2 " << r.explored_area_m2 << "\n"
              << "fast_cost_pavement " << pavement << "\n"
              << "fast_cost_turf " << turf << "\n"
              << "fast_cost_turf_over_pavement " << turf / pavement << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "explore_tiny: " << e.what() << "\n";
    return 1;
  }
}
