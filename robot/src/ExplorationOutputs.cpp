#include "travex/robot/ExplorationOutputs.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/mapping/ColorQuantizer.hpp"
#include "travex/mapping/GridIO.hpp"
#include "travex/mapping/Render.hpp"
#include "travex/robot/Figures.hpp"
#include "travex/robot/MapEvaluation.hpp"

namespace travex::robot {

namespace fs = std::filesystem;
using json = nlohmann::json;

NavigationModel navigationModel(Explorer& explorer) {
  NavigationModel m;
  m.geometry = explorer.grid().geometry();
  m.passability = explorer.grid().passability();
  m.world = explorer.site().name;
  auto& models = explorer.models();
  for (std::size_t g = 0; g < models.size(); ++g) {
    m.gaits.push_back(models.gaitNames()[g]);
    m.gait_costs.push_back(models.model(static_cast<GaitId>(g)).planningCost());
  }
  return m;
}

namespace {

namespace fig = figures;

/// Whether `l` is a layer of the grid `g` (a layer of a run that ended before its first update is
/// empty).
bool fits(const Layer& l, const GridGeometry& g) {
  return l.rows() == g.width && l.cols() == g.height;
}

/// The title suffix of a gain panel that shows an earlier update than the last.
std::string at(Seconds t, const std::string& what) {
  return " at t = " + formatNumber(t, 4) + " s, the last " + what + " with any gain";
}

/// map/: the final map laid out as `travex map` writes it (octree, grid/, renderings).
void writeMapFolder(const Explorer& explorer, const Layer& spatial_gain, const fs::path& map_dir,
                    int s) {
  const auto& grid = explorer.grid();
  const GridGeometry& g = grid.geometry();
  explorer.octree().write(map_dir / "octomap.ot");
  std::vector<std::pair<std::string, const Layer*>> extra{{"information_gain", &spatial_gain}};
  mapping::saveGrid(grid, map_dir / "grid", Eigen::Vector3d::Zero(), "map", extra);
  mapping::writeGridPngs(grid, map_dir, explorer.parameters().get("obstacle_roughness"), s);
  // map/summary.json with the map keys of `travex map`'s summary but its wall time, time_s:
  // that is summary.json's wall_time_s, and would make map/ differ between runs of a seed.
  std::size_t known = 0, passable = 0;
  float zmin = std::numeric_limits<float>::infinity(), zmax = -zmin;
  for (int i = 0; i < grid.elevation().size(); ++i) {
    const float z = grid.elevation().data()[i];
    if (!std::isfinite(z)) continue;
    ++known;
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
    if (grid.passability().data()[i] >= 0.5f) ++passable;
  }
  // The inputs are the simulated sensor's frames: `travex map`'s keys, counted the same way
  // (a point outside the map's grid is rejected under "range", as --bounds rejects it).
  const ExplorationResult& r = explorer.result();
  const SensorSpec& sensor = explorer.site().sensor;
  nlohmann::json j{{"inputs",
                    {std::string(explorer.hasWorld() ? "simulated " : "robot's ") +
                     (sensor.type == SensorType::Pinhole ? "pinhole camera" : "ring sensor") +
                     (explorer.hasWorld() ? ", world " : ", site ") + explorer.site().name}},
                   {"frames", r.frames},
                   {"points_in", r.points_sensed},
                   {"points_used", r.points_in_grid},
                   {"points_rejected",
                    {{"nan", 0},
                     {"no_return", 0},
                     {"range", r.points_sensed - r.points_in_grid},
                     {"outlier", 0}}},
                   {"resolution", g.resolution},
                   {"local_origin", {0.0, 0.0, 0.0}},
                   {"cells_known", known},
                   {"area_known_m2", static_cast<double>(known) * g.resolution * g.resolution},
                   {"elevation_min", known ? zmin : 0.f},
                   {"elevation_max", known ? zmax : 0.f},
                   {"passable_fraction", known ? static_cast<double>(passable) / known : 0.0},
                   {"octree_nodes", explorer.octree().nodeCount()},
                   {"parameters", explorer.parameters().toJson()}};
  writeTextAtomically(map_dir / "summary.json", j.dump(2) + "\n");
}

/// figures/: the paper's Figure 5/7 panels, each titled and with its colour scale or legend.
void writeFigures(const Explorer& explorer, const NavigationModel& nav, const Layer& spatial_gain,
                  const fs::path& f, int s) {
  const auto& grid = explorer.grid();
  const GridGeometry& g = grid.geometry();
  const auto& models = explorer.models();
  const double c_max = explorer.parameters().get("cost_max");
  const cv::Mat color = fig::rgb(grid.colorR(), grid.colorG(), grid.colorB());

  const std::vector<std::string>& gait_names = models.gaitNames();
  const float cmax = static_cast<float>(c_max);
  const fig::ColorBar cost_bar{1.f, cmax, mapping::Colormap::Viridis, ""};
  const auto with_range = [](const Layer& l, const std::string& unit) {
    const auto [lo, hi] = fig::finiteRange(l);
    return fig::ColorBar{lo, hi > lo ? hi : lo + 1.f, mapping::Colormap::Viridis, unit};
  };
  const cv::Mat dominant = mapping::renderDominantDescriptor(grid);
  {
    std::vector<fig::Swatch> bins;
    for (int b = 0; b < mapping::kDescriptorBins; ++b) {
      const Rgb8 c = mapping::ColorQuantizer::prototypeColor(b);
      bins.push_back({cv::Vec3b(c.b, c.g, c.r), mapping::ColorQuantizer::prototypeName(b)});
    }
    bins.push_back(fig::unknownSwatch("not described"));
    fig::writePng(
        f / "dominant_color.png",
        fig::annotate(fig::upscale(dominant, s),
                      {"Dominant descriptor colour (9-bin histogram, Fig. 5B)", {}, bins}));
  }
  // The merged cost and best gait the final model gives a tour (Eq. 12-13, over every gait's
  // model), on the valid robot positions of the last map update. For proposed and greedy this is
  // the cost the explorer planned on; spatial-only plans on its reactive gait's cost alone.
  const Layer& valid = explorer.validPositions();
  if (valid.rows() == g.width && valid.cols() == g.height) {
    const planning::CostMap cm = planning::CostMap::fromGaitCosts(
        nav.gait_costs, valid, g, planning::CostMapOptions::fromParameters(explorer.parameters()));
    fig::writePng(f / "planning_cost.png",
                  fig::annotate(fig::upscale(fig::colorize(cm.planningCost(), 1.f, cmax), s),
                                {"Merged planning cost (Eq. 12; 1 = walking at v_max)",
                                 cost_bar,
                                 {fig::unknownSwatch("not a valid robot position")}}));
    std::vector<fig::Swatch> sw = fig::gaitSwatches(gait_names);
    sw.push_back({fig::gaitColor(-1), "no prediction"});
    fig::writePng(f / "selected_gait.png",
                  fig::annotate(fig::upscale(fig::gaits(cm.bestGait()), s),
                                {"Selected gait: cheapest predicted cost (Eq. 13)", {}, sw}));
  }
  {
    // The last update in which some cell still gained anything: at the end of a finished run
    // every gain is zero, which shows nothing. The map's information_gain layer keeps the final
    // update.
    const Layer& informative = explorer.lastInformativeGain();
    const bool has_informative = fits(informative, g);
    const Layer& gain = has_informative ? informative : spatial_gain;
    const std::string title = "Spatial information gain I_model (Eq. 11)" +
                              (has_informative ? at(explorer.lastInformativeGainTime(), "update")
                                               : std::string(" of the last update"));
    fig::writePng(f / "information_gain.png",
                  fig::annotate(fig::upscale(fig::colorize(gain), s),
                                {title, with_range(gain, "(sum of I_cell)"), {}}));
  }
  for (std::size_t gi = 0; gi < models.size(); ++gi) {
    const auto& m = models.model(static_cast<GaitId>(gi));
    const std::string n = gait_names[gi];
    fig::writePng(
        f / ("measured_cost_" + n + ".png"),
        fig::annotate(
            fig::upscale(fig::overlay(dominant, m.measuredCost(), 1.f, cmax), s),
            {"Measured cost, " + n + " gait (Eq. 20; 1 = v_max), over the dominant colour",
             cost_bar,
             {}}));
    fig::writePng(f / ("clusters_" + n + ".png"),
                  fig::annotate(fig::upscale(fig::labels(m.planningClasses()), s),
                                {"Terrain classes (IGNG clusters), " + n + " gait",
                                 {},
                                 {{fig::gaitColor(-1), "no class"}}}));
    fig::writePng(f / ("cost_prediction_" + n + ".png"),
                  fig::annotate(fig::upscale(fig::colorize(m.planningCostLayer(), 1.f, cmax), s),
                                {"Predicted cost, " + n + " gait (GP mean; 1 = walking at v_max)",
                                 cost_bar,
                                 {fig::unknownSwatch("not described")}}));
    const auto pred = m.predictCells();
    fig::writePng(f / ("gp_uncertainty_" + n + ".png"),
                  fig::annotate(fig::upscale(fig::colorize(pred.variance), s),
                                {"GP predictive variance, " + n + " gait",
                                 with_range(pred.variance, "cost^2"),
                                 {fig::unknownSwatch("not described")}}));
    // As information_gain.png: the last learning round after which some class still gained.
    const Layer& kept = explorer.lastInformativeCostGain(static_cast<GaitId>(gi));
    const bool has_kept = fits(kept, g);
    const Layer gain = has_kept ? kept : m.informationGainLayer();
    const std::string title =
        "Cost information gain per class, " + n + " gait (Eq. 23)" +
        (has_kept ? "," + at(explorer.lastInformativeCostGainTime(static_cast<GaitId>(gi)), "round")
                  : std::string());
    fig::writePng(
        f / ("cost_information_gain_" + n + ".png"),
        fig::annotate(fig::upscale(fig::colorize(gain), s),
                      {title, with_range(gain, "nats"), {fig::unknownSwatch("not described")}}));
  }
  cv::Mat path_img = fig::upscale(color, s);
  fig::drawPath(path_img, g, s, explorer.trajectory());
  {
    std::vector<fig::Swatch> sw = fig::gaitSwatches(gait_names);
    sw.push_back({cv::Vec3b(255, 255, 255), "start"});
    fig::writePng(
        f / "exploration_path.png",
        fig::annotate(path_img, {"Exploration path over the map colour (" +
                                     std::string(explorationMethodName(explorer.options().method)) +
                                     ", line colour = gait)",
                                 {},
                                 sw}));
  }
}

/// path.csv: the trajectory every 0.5 s, at the times the poses were taken.
void writePathCsv(const Explorer& explorer, const fs::path& file) {
  const auto& models = explorer.models();
  std::ostringstream csv;
  csv << "t_s,x_m,y_m,gait\n";
  const auto& tr = explorer.trajectory();
  const auto& times = explorer.trajectoryTimes();
  for (std::size_t i = 0; i < tr.size(); ++i)
    csv << times[i] << "," << tr[i].first.x() << "," << tr[i].first.y() << ","
        << models.gaitNames()[static_cast<std::size_t>(tr[i].second)] << "\n";
  writeTextAtomically(file, csv.str());
}

/// evaluation/: the final map against the world it explored (cli.md `travex evaluate`), with
/// the learned model's per-gait costs against the true ones.
void writeEvaluationFolder(const Explorer& explorer, const NavigationModel& nav,
                           const fs::path& dir, int s) {
  const auto& grid = explorer.grid();
  // A map with no known cell, or none inside the world (a run whose localisation noise threw every
  // point off the world), has nothing to compare: the exploration itself succeeded, so its
  // evaluation says why it was skipped instead of failing the run after the other outputs.
  // An explorer on a robot has no ground truth to compare with: its evaluation says so.
  const json head = {{"map", "map"}, {"against", "world"}, {"world", explorer.site().name}};
  std::optional<MapEvaluation> ev;
  std::string skipped = "no world: the exploration ran on a robot, not in the simulator";
  if (explorer.hasWorld()) {
    try {
      ev = evaluateAgainstWorld(mapping::MapLayers::fromGrid(grid), explorer.world(),
                                explorer.parameters().get("obstacle_roughness"), &nav, "model");
    } catch (const InvalidInput& e) {
      skipped = e.what();
    }
  }
  if (ev) {
    writeEvaluation(*ev, dir, head, s, &explorer.parameters());
  } else {
    json j = head;
    j["skipped"] = skipped;
    j["parameters"] = explorer.parameters().toJson();
    writeTextAtomically(dir / "summary.json", j.dump(2) + "\n");
  }
}

}  // namespace

void writeExplorationOutputs(Explorer& explorer, const fs::path& out) {
  // The one step that changes the explorer: each model's planning cost is brought up to date
  // (Algorithm 10, cached); everything after reads the explorer only.
  const NavigationModel nav = navigationModel(explorer);
  const Explorer& e = explorer;
  const GridGeometry& g = e.grid().geometry();
  const int s = fig::defaultScale(g);
  // The spatial information gain of the last identification (Eq. 11); a run that ended before
  // the first one (0.33 Hz, Table 4) has none, which the map and the figure show as unknown.
  const Layer& last_gain = e.spatialGoals().informationGain();
  const Layer spatial_gain =
      fits(last_gain, g) ? last_gain : g.makeLayer(std::numeric_limits<float>::quiet_NaN());

  // model/: what `travex tour --model` loads, and the full cost models.
  nav.save(out / "model");
  e.models().save(out / "model" / "cost_model");
  writeMapFolder(e, spatial_gain, out / "map", s);
  writeFigures(e, nav, spatial_gain, out / "figures", s);
  writePathCsv(e, out / "path.csv");
  writeEvaluationFolder(e, nav, out / "evaluation", s);
}

}  // namespace travex::robot
