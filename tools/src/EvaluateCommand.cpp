// travex evaluate --map DIR (--world DIR | --reference CLOUD...): offline map quality, exactly as
// cli.md's `travex evaluate` section says. Every input is read and validated before anything
// is written; each output file is written atomically.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "Command.hpp"
#include "Common.hpp"
#include "PoseFlag.hpp"
#include "WorldParams.hpp"
#include "travex/core/Error.hpp"
#include "travex/mapping/CloudGrid.hpp"
#include "travex/mapping/GridIO.hpp"
#include "travex/mapping/MapComparison.hpp"
#include "travex/robot/MapEvaluation.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The grid/ folder of a map folder (`travex map` output, an explore run's map/), DIR itself
/// when it is a grid/ folder, or DIR/map/grid for a whole explore run. @throws InvalidInput
/// naming --map.
fs::path gridFolder(const std::string& dir) {
  const fs::path d(dir);
  if (fs::exists(d / "grid" / "grid.yaml")) return d / "grid";
  if (fs::exists(d / "grid.yaml")) return d;
  if (fs::exists(d / "map" / "grid" / "grid.yaml")) return d / "map" / "grid";  // an explore run
  if (!fs::exists(d)) throw InvalidInput("--map " + dir + ": no such folder");
  throw InvalidInput("--map " + dir +
                     ": no map here (expected grid/grid.yaml, as travex map and travex explore "
                     "write it)");
}

class EvaluateCommand : public Command {
 public:
  std::string name() const override { return "evaluate"; }
  std::string description() const override {
    return "Offline map quality against a world's ground truth or a reference scan (coverage, "
           "elevation error, passability, colour, learned costs)";
  }

  void configure(CLI::App& app) override {
    app.add_option("--map", map_, "map folder (travex map / explore output, or its grid/)")
        ->required();
    auto* w = app.add_option("--world", world_, "world folder: compare with its ground truth");
    auto* r = app.add_option("--reference", references_,
                             "reference clouds (e.g. a terrestrial scan), gridded at the map's "
                             "cells with the rules of travex map");
    w->excludes(r);
    app.add_option("--model", model_,
                   "learned model folder (an explore run's model/): per-gait cost agreement; "
                   "needs --world");
    app.add_option("--transform", transform_,
                   "reference → map frame x,y,z,qw,qx,qy,qz, applied after the clouds' own poses");
    app.add_option("--noise-model", noise_model_,
                   "height noise of the reference clouds, as travex map --noise-model: auto "
                   "(organized frames: depth camera D435, others: constant scan_variance), "
                   "depth, constant")
        ->check(CLI::IsMember({"auto", "depth", "constant"}));
    app.add_option("--max-range", max_range_,
                   "drop reference points farther than this from their sensor [m], as travex map "
                   "--max-range cropped the map's");
    addSensorOriginFlag(app, sensor_origin_,
                        ", as travex map --sensor-origin; the map frame is the evaluated map's "
                        "(after --transform), and the reference is gridded without ray casting, "
                        "so the origin moves only the --max-range crop");
    opts_.add(app, "out/evaluate", false);
  }

  int run() override {
    const auto t0 = std::chrono::steady_clock::now();
    // 1. Flags, before any file is read.
    if (world_.empty() && references_.empty())
      throw InvalidConfig("--world or --reference: one of them is required");
    if (model_ && world_.empty())
      throw InvalidConfig("--model: needs --world (the true costs come from the world)");
    if (max_range_ && !world_.empty())
      throw InvalidConfig("--max-range: applies to --reference clouds only");
    if (max_range_ && !(std::isfinite(*max_range_) && *max_range_ > 0.0))
      throw InvalidConfig("--max-range: must be a positive number of metres");
    if (transform_ && !world_.empty())
      throw InvalidConfig("--transform: applies to --reference clouds only");
    if (noise_model_ && !world_.empty())
      throw InvalidConfig("--noise-model: applies to --reference clouds only");
    if (sensor_origin_ && !world_.empty())
      throw InvalidConfig("--sensor-origin: applies to --reference clouds only");
    std::optional<Eigen::Affine3d> transform;
    if (transform_) transform = parsePoseFlag(*transform_, "--transform");
    const std::optional<Position3> sensor_origin = parseSensorOriginFlag(sensor_origin_);

    // 2. Inputs: the map, then the reference (world or clouds).
    const fs::path grid_folder = gridFolder(map_);
    const mapping::LoadedGrid grid = mapping::loadGrid(grid_folder);
    mapping::MapLayers map = mapping::MapLayers::fromLoaded(grid);
    json head{{"map", map_}};
    robot::MapEvaluation evaluation;
    Parameters params;
    if (!world_.empty()) {
      auto [world, p] = loadWorldWithParameters(world_, opts_);
      params = p;
      // Both in one frame: a map's local origin places it back; a world written by
      // `travex world` records its own under extra.local_origin (older and hand-made worlds
      // have none: unshifted).
      map.geometry.origin += grid.local_origin.head<2>() - worldLocalOrigin(*world);
      std::optional<robot::NavigationModel> model;
      const std::string model_source =
          model_ ? (fs::path(*model_) / "navigation.yaml").string() : std::string();
      if (model_) model = robot::NavigationModel::load(*model_);
      evaluation = withModelWorld("evaluate", model ? model->world : "", world->name(), [&] {
        return robot::evaluateAgainstWorld(map, *world, params.get("obstacle_roughness"),
                                           model ? &*model : nullptr, model_source);
      });
      head["against"] = "world";
      head["world"] = world_;
      if (model_) head["model"] = *model_;
    } else {
      params = opts_.resolve();
      params.set("cell_size", grid.geometry.resolution, "--map grid resolution");
      mapping::CloudGridOptions o;
      o.cell_size = grid.geometry.resolution;
      o.T_out_map = transform;
      if (noise_model_) o.noise_model = *noise_model_;
      if (max_range_) o.max_range = *max_range_;
      o.sensor_origin = sensor_origin;
      o.output_origin = grid.local_origin;
      o.lattice_origin = grid.geometry.origin;  // the reference on the map's own cells
      o.progress = opts_.showProgress();
      std::vector<fs::path> paths(references_.begin(), references_.end());
      const mapping::GriddedClouds ref = mapping::gridClouds(paths, params, o);
      mapping::ReferenceLayers r;
      r.name = references_.front();
      r.geometry = ref.grid.geometry();
      r.elevation = ref.grid.elevation();
      r.color_r = ref.grid.colorR();
      r.color_g = ref.grid.colorG();
      r.color_b = ref.grid.colorB();
      r.passability = ref.grid.passability();
      mapping::ComparisonOptions co;
      co.obstacle_roughness = params.get("obstacle_roughness");
      evaluation.comparison = mapping::compareMaps(map, r, co);
      head["against"] = "reference";
      head["reference"] = references_;
      head["reference_points_in"] = ref.records;
      head["reference_points_used"] = ref.points_used;
      head["reference_noise_model"] = ref.noise_model;
      if (transform_) head["transform"] = *transform_;
      if (max_range_) head["reference_max_range_m"] = *max_range_;
      // As `travex map`'s summary `sensor_origin` says where its rays came from.
      head["reference_sensor_origin"] = sensor_origin ? "--sensor-origin" : "recorded";
      if (sensor_origin)
        head["reference_sensor_origin_m"] = {sensor_origin->x(), sensor_origin->y(),
                                             sensor_origin->z()};
      noteNoiseModel(grid_folder, ref.noise_model);
    }

    // 3. Outputs: PNG error maps, then summary.json.
    const fs::path out = opts_.outDir();
    const GridGeometry& g = evaluation.comparison.geometry;
    const int scale = std::clamp(512 / std::max(g.width, g.height), 1, 8);
    head["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const json j = robot::writeEvaluation(evaluation, out, head, scale, &params);
    const auto& c = evaluation.comparison;
    std::cout << "travex evaluate: coverage " << c.coverage << ", elevation RMSE "
              << c.elevation.rmse << " m (mean " << c.elevation.mean << " m) over "
              << c.elevation.cells << " cells, resampling "
              << mapping::resamplingName(c.resampling);
    if (const auto& gc = evaluation.gait_choice) {
      const auto agree = std::count_if(gc->terrains.begin(), gc->terrains.end(),
                                       [](const robot::TerrainGaitChoice& t) { return t.agree; });
      std::cout << "; the model picks the cheapest gait on " << agree << " of "
                << gc->terrains.size() << " terrains";
    }
    std::cout << "; wrote " << out.string() << "\n";
    return 0;
  }

 private:
  /// A map made with another noise model than the reference's weights its points differently,
  /// so the two differ even on the same cloud: says so on stderr when the map's summary.json
  /// (beside its grid/) records the one `travex map` used.
  void noteNoiseModel(const fs::path& grid_folder, const std::string& reference_model) const {
    std::error_code ec;
    const fs::path grid_dir = fs::canonical(grid_folder, ec);  // `--map .` inside grid/, too
    if (ec) return;
    const fs::path summary = grid_dir.parent_path() / "summary.json";
    if (!fs::is_regular_file(summary, ec)) return;
    std::ifstream f(summary);
    const json j = json::parse(f, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("noise_model") || !j["noise_model"].is_string()) return;
    const std::string map_model = j["noise_model"].get<std::string>();
    if (map_model == reference_model) return;
    std::cerr << "travex evaluate: note: the map was made with the " << map_model
              << " noise model, the reference is gridded with the " << reference_model
              << " one (--noise-model " << (noise_model_ ? *noise_model_ : "auto") << ")";
    if (map_model == "depth" || map_model == "constant")
      std::cerr << "; give --noise-model " << map_model << " to grid it as the map";
    std::cerr << "\n";
  }

  static Eigen::Vector2d worldLocalOrigin(const robot::World& w) {
    const YAML::Node& e = w.spec().extra;
    if (e && e.IsMap() && e["local_origin"] && e["local_origin"].IsSequence() &&
        e["local_origin"].size() >= 2) {
      try {
        return Eigen::Vector2d(e["local_origin"][0].as<double>(),
                               e["local_origin"][1].as<double>());
      } catch (const YAML::Exception&) {
        throw InvalidInput(w.folder().string() +
                           "/world.yaml: extra.local_origin is not [x, y, z]");
      }
    }
    return Eigen::Vector2d::Zero();
  }

  std::string map_, world_;
  std::vector<std::string> references_;
  std::optional<std::string> model_, transform_, noise_model_, sensor_origin_;
  std::optional<double> max_range_;
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::EvaluateCommand;
TRAVEX_REGISTER_COMMAND(EvaluateCommand)
