#include "travex/robot/ExplorationOutputs.hpp"

#include <sstream>

#include "travex/core/AtomicFile.hpp"
#include "travex/mapping/ColorQuantizer.hpp"
#include "travex/robot/Figures.hpp"

namespace travex::robot {

namespace fs = std::filesystem;

NavigationModel navigationModel(Explorer& explorer) {
  NavigationModel m;
  m.geometry = explorer.grid().geometry();
  m.passability = explorer.grid().passability();
  auto& models = explorer.models();
  for (std::size_t g = 0; g < models.size(); ++g) {
    m.gaits.push_back(models.gaitNames()[g]);
    m.gait_costs.push_back(models.model(static_cast<GaitId>(g)).planningCost());
  }
  return m;
}

namespace {

/// Dominant descriptor colour: the prototype colour of the largest bin (paper Figure 5A/7A).
cv::Mat dominantColor(const mapping::ElevationGrid& grid) {
  const GridGeometry& g = grid.geometry();
  IntLayer bin = IntLayer::Constant(g.width, g.height, -1);
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      float best = 0.f;
      for (int k = 0; k < mapping::kDescriptorBins; ++k) {
        const float v = grid.descriptor(k)(ix, iy);
        if (std::isfinite(v) && v > best) {
          best = v;
          bin(ix, iy) = k;
        }
      }
    }
  cv::Mat img(g.height, g.width, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix)
      if (bin(ix, iy) >= 0) {
        const Rgb8 c = mapping::ColorQuantizer::prototypeColor(bin(ix, iy));
        img.at<cv::Vec3b>(g.height - 1 - iy, ix) = cv::Vec3b(c.b, c.g, c.r);
      }
  return img;
}

}  // namespace

void writeExplorationOutputs(Explorer& explorer, const fs::path& out) {
  namespace fig = figures;
  const auto& grid = explorer.grid();
  const GridGeometry& g = grid.geometry();
  const int s = fig::defaultScale(g);
  auto& models = explorer.models();
  const double c_max = explorer.parameters().get("cost_max");

  // model/: what `travex tour --model` loads, and the full cost models.
  const NavigationModel nav = navigationModel(explorer);
  nav.save(out / "model");
  models.save(out / "model" / "cost_model");

  // map/: renderings of the final map.
  const cv::Mat color = fig::rgb(grid.colorR(), grid.colorG(), grid.colorB());
  fig::writePng(out / "map" / "color.png", fig::upscale(color, s));
  fig::writePng(out / "map" / "elevation.png", fig::upscale(fig::colorize(grid.elevation()), s));
  fig::writePng(out / "map" / "roughness.png",
                fig::upscale(fig::colorize(grid.roughness(), 0.f, 0.3f), s));
  fig::writePng(out / "map" / "passability.png",
                fig::upscale(fig::colorize(grid.passability(), 0.f, 1.f, 0 /*AUTUMN*/), s));

  // figures/: the paper's Figure 5/7 panels.
  const fs::path f = out / "figures";
  const cv::Mat dominant = dominantColor(grid);
  fig::writePng(f / "dominant_color.png", fig::upscale(dominant, s));
  const planning::CostMap& cm = explorer.costMap();
  if (cm.geometry().width == g.width && cm.geometry().height == g.height) {
    fig::writePng(
        f / "planning_cost.png",
        fig::upscale(fig::colorize(cm.planningCost(), 1.f, static_cast<float>(c_max)), s));
    if (!cm.isFlat())
      fig::writePng(f / "selected_gait.png", fig::upscale(fig::gaits(cm.bestGait()), s));
  }
  fig::writePng(f / "information_gain.png",
                fig::upscale(fig::colorize(explorer.spatialGoals().informationGain()), s));
  for (std::size_t gi = 0; gi < models.size(); ++gi) {
    const auto& m = models.model(static_cast<GaitId>(gi));
    const std::string n = models.gaitNames()[gi];
    fig::writePng(
        f / ("measured_cost_" + n + ".png"),
        fig::upscale(fig::overlay(dominant, m.measuredCost(), 1.f, static_cast<float>(c_max)), s));
    fig::writePng(f / ("clusters_" + n + ".png"),
                  fig::upscale(fig::labels(m.planningClasses()), s));
    fig::writePng(
        f / ("cost_prediction_" + n + ".png"),
        fig::upscale(fig::colorize(m.planningCostLayer(), 1.f, static_cast<float>(c_max)), s));
    const auto pred = m.predictCells();
    fig::writePng(f / ("gp_uncertainty_" + n + ".png"),
                  fig::upscale(fig::colorize(pred.variance), s));
    fig::writePng(f / ("cost_information_gain_" + n + ".png"),
                  fig::upscale(fig::colorize(m.informationGainLayer()), s));
  }
  cv::Mat path_img = fig::upscale(color, s);
  fig::drawPath(path_img, g, s, explorer.trajectory());
  fig::writePng(f / "exploration_path.png", path_img);

  // path.csv: the trajectory every 0.5 s.
  std::ostringstream csv;
  csv << "t_s,x_m,y_m,gait\n";
  const auto& tr = explorer.trajectory();
  for (std::size_t i = 0; i < tr.size(); ++i)
    csv << 0.5 * static_cast<double>(i) << "," << tr[i].first.x() << "," << tr[i].first.y() << ","
        << models.gaitNames()[static_cast<std::size_t>(tr[i].second)] << "\n";
  writeTextAtomically(out / "path.csv", csv.str());
}

}  // namespace travex::robot
