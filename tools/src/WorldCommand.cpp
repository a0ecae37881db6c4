// travex world --from CLOUD... --terrain-rules FILE --out WORLD: a simulation world
// (world-format.md) built from real clouds, exactly as cli.md's `travex world` section says. The
// rules file and every cloud are read and validated before anything is written; each output file
// is written atomically.

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "Command.hpp"
#include "Common.hpp"
#include "PoseFlag.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/mapping/CloudGrid.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/robot/TerrainRules.hpp"
#include "travex/robot/WorldBuilder.hpp"

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class WorldCommand : public Command {
 public:
  std::string name() const override { return "world"; }
  std::string description() const override {
    return "Build a simulation world (world-format.md) from real clouds and a terrain rules file";
  }

  void configure(CLI::App& app) override {
    std::string formats;
    for (const auto& ext : perception::cloudFormats())
      if (ext != ".laz") formats += (formats.empty() ? "" : " ") + ext;
    formats += "; .laz needs LASzip, which Debian 12 lacks: decompress it first";
    app.add_option("--from", inputs_, "point clouds: " + formats + " (several are fused)")
        ->required();
    app.add_option("--terrain-rules", rules_,
                   "YAML rules: gaits, robot, terrains with speeds and colour/descriptor "
                   "conditions, default (cli.md)")
        ->required();
    app.add_option("--resolution", resolution_, "cell size of the world [m] (parameter cell_size)");
    app.add_option("--bounds", bounds_, "crop xmin,ymin,xmax,ymax [m] in the (shifted) map frame");
    app.add_option("--pose", pose_,
                   "sensor pose in the map frame x,y,z,qw,qx,qy,qz, replacing the clouds' own "
                   "(as travex map --pose)");
    addSensorOriginFlag(app, sensor_origin_);
    app.add_option("--max-range", max_range_, "drop points farther than this from the sensor [m]");
    app.add_option("--noise-model", noise_model_,
                   "height noise: auto (organized frames: depth camera D435, others: constant "
                   "scan_variance), depth, constant (as travex map --noise-model)")
        ->check(CLI::IsMember({"auto", "depth", "constant"}));
    app.add_option("--name", world_name_, "world name in world.yaml (default: the --out folder's)");
    app.add_option("--fill-distance", fill_distance_,
                   "reach of the hole interpolation [m] (default 0.15; 0 = no filling): a hole "
                   "is filled when it lies between measured cells at most this far away in two "
                   "opposite directions, else it becomes an obstacle");
    app.add_option("--max-cells", max_cells_, "refuse worlds with more cells (default 2e7)");
    opts_.add(app, "", false);
  }

  int run() override {
    const auto t0 = std::chrono::steady_clock::now();
    // 1. Flags and the rules file, before any cloud is read.
    const robot::TerrainRules rules = robot::TerrainRules::load(rules_);
    Parameters params = opts_.resolve(rules.profile, {}, rules.parameters, rules_);
    if (resolution_) {
      if (!(std::isfinite(*resolution_) && *resolution_ > 0.0))
        throw InvalidConfig("--resolution: must be a positive number of metres, got " +
                            formatNumber(*resolution_));
      params.set("cell_size", *resolution_, "--resolution");
    }
    if (!(std::isfinite(fill_distance_) && fill_distance_ >= 0.0))
      throw InvalidConfig("--fill-distance: must be a non-negative number of metres");
    if (!(max_cells_ > 0.0)) throw InvalidConfig("--max-cells: must be positive");
    if (fill_distance_ > 0.0 && fill_distance_ < params.get("cell_size"))
      std::cerr << "travex world: note: --fill-distance " << formatNumber(fill_distance_)
                << " m is less than a cell (" << formatNumber(params.get("cell_size"))
                << " m): no hole is filled, every one becomes a wall\n";
    mapping::CloudGridOptions o;
    o.cell_size = params.get("cell_size");
    o.max_cells = max_cells_;
    o.progress = opts_.showProgress();
    o.noise_model = noise_model_;
    if (pose_) o.T_map_sensor = parsePoseFlag(*pose_, "--pose");
    o.sensor_origin = parseSensorOriginFlag(sensor_origin_);
    if (max_range_) {
      if (!(std::isfinite(*max_range_) && *max_range_ > 0.0))
        throw InvalidConfig("--max-range: must be a positive number of metres");
      o.max_range = *max_range_;
    }
    if (bounds_) {
      const auto b = parseNumberList(*bounds_, 4, "--bounds");
      if (!(b[0] < b[2] && b[1] < b[3]))
        throw InvalidConfig("--bounds: need xmin < xmax and ymin < ymax, got " + *bounds_);
      o.bounds = Eigen::AlignedBox2d(Eigen::Vector2d(b[0], b[1]), Eigen::Vector2d(b[2], b[3]));
    }
    const fs::path out_path(opts_.out);
    std::string name = world_name_;
    if (name.empty())
      name = (out_path.has_filename() ? out_path : out_path.parent_path()).filename().string();
    if (name.empty()) name = "world";

    // 2. Grid the clouds with the rules of `travex map`, then build and validate the world.
    std::vector<fs::path> paths(inputs_.begin(), inputs_.end());
    const mapping::GriddedClouds gridded = mapping::gridClouds(paths, params, o);
    robot::WorldBuildOptions wo;
    wo.name = name;
    wo.fill_distance = fill_distance_;
    wo.obstacle_roughness = params.get("obstacle_roughness");
    wo.hist_radius = params.get("hist_radius");
    wo.local_origin = gridded.local_origin;
    robot::WorldBuildReport rep;
    const robot::World world = robot::buildWorld(gridded.grid, rules, wo, &rep);

    // 3. Outputs: the world folder, then summary.json.
    const fs::path out = opts_.outDir();
    world.save(out);
    // Previews, as the shipped worlds have beside their folders: what the rules made of the
    // scan (relative traversability per cell, obstacles black, the bounds in red) is easier to
    // check there than in terrain.png's ids. Extra files in a world folder are read by nothing.
    world.writeColorPreview(out / "preview-color.png");
    world.writeTraversabilityPreview(out / "preview-traversability.png");
    const GridGeometry& g = world.geometry();
    json terrains = json::array();
    for (std::size_t i = 0; i < rules.rules.size(); ++i)
      terrains.push_back({{"id", rules.rules[i].terrain.id},
                          {"name", rules.rules[i].terrain.name},
                          {"cells", rep.terrain_cells[i]}});
    json j;
    j["world"] = world.name();
    j["inputs"] = inputs_;
    j["terrain_rules"] = rules_;
    j["points_in"] = gridded.records;
    j["points_used"] = gridded.points_used;
    j["local_origin"] = {gridded.local_origin.x(), gridded.local_origin.y(), 0.0};
    j["resolution"] = g.resolution;
    j["origin"] = {g.origin.x(), g.origin.y()};
    j["size"] = {g.width, g.height};
    j["cells"] = g.size();
    j["cells_measured"] = rep.cells_measured;
    j["cells_filled"] = rep.cells_filled;
    j["cells_obstacle"] = rep.cells_obstacle;
    j["cells_colorless"] = rep.cells_colorless;
    j["noise_model"] = gridded.noise_model;
    j["fill_distance"] = fill_distance_;
    j["terrains"] = terrains;
    j["elevation_scale"] = rep.elevation_scale;
    j["elevation_offset"] = rep.elevation_offset;
    j["start"] = {world.start().position.x(), world.start().position.y(), world.start().yaw};
    j["bounds"] = {world.bounds().xmin, world.bounds().ymin, world.bounds().xmax,
                   world.bounds().ymax};
    j["previews"] = {"preview-color.png", "preview-traversability.png"};
    j["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    writeSummary(out, j, params);
    std::cout << "travex world: " << world.name() << " " << g.width << " x " << g.height
              << " cells of " << g.resolution << " m (" << rep.cells_measured << " measured, "
              << rep.cells_filled << " filled, " << rep.cells_obstacle << " obstacle holes); wrote "
              << out.string() << "\n";
    return 0;
  }

 private:
  std::vector<std::string> inputs_;
  std::string rules_, world_name_;
  std::string noise_model_ = "auto";
  std::optional<double> resolution_, max_range_;
  std::optional<std::string> bounds_, pose_, sensor_origin_;
  double fill_distance_ = 0.15;
  double max_cells_ = 2e7;
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::WorldCommand;
TRAVEX_REGISTER_COMMAND(WorldCommand)
