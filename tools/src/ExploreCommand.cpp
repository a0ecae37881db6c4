// travex explore: the exploration of the paper (Algorithm 1) in the simulator on a world.

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>

#include "Command.hpp"
#include "Common.hpp"
#include "WorldParams.hpp"
#include "travex/core/AtomicFile.hpp"
#include "travex/core/Progress.hpp"
#include "travex/robot/ExplorationOutputs.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/Figures.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class ExploreCommand : public Command {
 public:
  std::string name() const override { return "explore"; }
  std::string description() const override {
    return "Explore a world in the simulator while learning the map and per-gait cost models "
           "(Algorithm 1)";
  }
  void configure(CLI::App& app) override {
    app.add_option("--world", world_, "world folder (world-format.md)")->required();
    app.add_option("--method", method_, "proposed|greedy|spatial-only");
    app.add_option("--max-time", max_time_, "simulated-time bound [s]")->check(decimalNumber());
    opts_.add(app, "out/explore");
  }
  int run() override {
    const auto t0 = std::chrono::steady_clock::now();
    const auto method = robot::parseExplorationMethod(method_);
    auto [world, params] = loadWorldWithParameters(world_, opts_);
    if (max_time_) params.set("max_time", *max_time_, "--max-time");
    // The explorer checks what the parameters make of this world (its map's size) before --out
    // is created, so a refusal leaves no folder behind; --out is then made before the long run.
    robot::Explorer explorer(world, params, robot::ExplorerOptions::fromParameters(params, method),
                             opts_.seed);
    const fs::path out = opts_.outDir();
    // The simulated clock, not a percentage of --max-time: a run usually ends long before it.
    Progress bar("explore " + world->name() + ", simulated s", 0.0, opts_.showProgress());
    const robot::ExplorationResult r = explorer.run([&](Seconds t) { bar.update(t); });
    bar.finish();
    robot::writeExplorationOutputs(explorer, out);

    const auto& gaits = world->gaits();
    json cost_goals = json::object(), gait_time = json::object();
    for (std::size_t g = 0; g < gaits.size(); ++g) {
      cost_goals[gaits[g].name] = r.cost_goals_reached[g];
      gait_time[gaits[g].name] = g < r.gait_time.size() ? r.gait_time[g] : 0.0;
    }
    json j{{"world", world->name()},
           {"world_digest", world->digest()},
           {"method", robot::explorationMethodName(method)},
           {"seed", opts_.seed},
           {"finished", r.finished},
           {"reason", r.reason},
           {"exploration_time_s", r.exploration_time},
           {"path_length_m", r.path_length},
           {"explored_area_m2", r.explored_area_m2},
           {"goals_reached", {{"spatial", r.spatial_goals_reached}, {"cost", cost_goals}}},
           {"gait_time_s", gait_time},
           {"stuck_events", r.stuck_events},
           {"retired_spatial_goals", r.retired_goals},
           {"replans", r.replans},
           {"dropped_sites", r.dropped_sites},
           {"unsampleable_sites", r.unsampleable_sites},
           {"bumps", r.bumps},
           {"relocalisations", r.relocalisations},
           {"drop_reasons", r.drop_reasons}};
    json learned = json::object();
    for (std::size_t g = 0; g < gaits.size(); ++g) {
      const auto& m = explorer.models().model(static_cast<GaitId>(g));
      learned[gaits[g].name] = {{"learned", m.learned()},
                                {"learning_set", m.learningSetSize()},
                                {"classes", m.classes().size()},
                                {"goals", m.goalCount()}};
    }
    j["models"] = learned;
    j["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeSummary(out, j, params);
    std::cout << "explore " << world->name() << " (" << robot::explorationMethodName(method)
              << ", seed " << opts_.seed << "): " << (r.finished ? "finished" : "not finished")
              << " (" << r.reason << ") after " << r.exploration_time << " s simulated; outputs in "
              << out.string() << "\n";
    return 0;
  }

 private:
  std::string world_, method_ = "proposed";
  std::optional<double> max_time_;
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::ExploreCommand;
TRAVEX_REGISTER_COMMAND(ExploreCommand)
