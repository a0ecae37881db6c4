// travex tour: drives a benchmark tour of a world with a navigator (paper Table 5).

#include <chrono>
#include <iostream>
#include <sstream>

#include "Command.hpp"
#include "Common.hpp"
#include "WorldParams.hpp"
#include "travex/robot/Figures.hpp"
#include "travex/robot/Tour.hpp"

namespace travex::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class TourCommand : public Command {
 public:
  std::string name() const override { return "tour"; }
  std::string description() const override {
    return "Drive a benchmark tour of a world with the learned, baseline, gait-selection or "
           "oracle navigator";
  }
  void configure(CLI::App& app) override {
    app.add_option("--world", world_, "world folder (world-format.md)")->required();
    app.add_option("--tour", tour_, "tour name in world.yaml")->required();
    app.add_option("--model", model_, "model/ folder of a travex explore run");
    app.add_option("--navigator", navigator_,
                   "learned|baseline|gait-selection|oracle (default: learned with --model, else "
                   "baseline; oracle plans on the world's true costs, without --model)");
    opts_.add(app, "out/tour");
  }
  int run() override {
    // Without --navigator: learned when a model is given, else the model-free baseline.
    const auto nav = robot::parseNavigator(
        navigator_.empty() ? (model_.empty() ? "baseline" : "learned") : navigator_);
    auto [world, params] = loadWorldWithParameters(world_, opts_);
    const robot::Tour& tour = [&]() -> const robot::Tour& {
      try {
        return world->tour(tour_);
      } catch (const InvalidInput& e) {
        throw InvalidConfig(std::string("--tour: ") + e.what());
      }
    }();
    if (nav == robot::Navigator::Oracle && !model_.empty())
      throw InvalidConfig(
          "--model: the oracle navigator plans on the world's true costs; drop --model");
    std::optional<robot::NavigationModel> model;
    if (!model_.empty()) model = robot::NavigationModel::load(model_);
    const bool model_free = nav == robot::Navigator::Baseline || nav == robot::Navigator::Oracle;
    if (!model_free && !model)
      throw InvalidConfig(std::string("--navigator ") + robot::navigatorName(nav) +
                          " needs --model");
    // All that driveTour refuses is refused before --out is touched: a model of other gaits, or
    // one whose map misses a waypoint, used to be refused after outDir() had removed the
    // previous run's summary.json. Named as withModelWorld names it below.
    try {
      robot::checkTourInputs(*world, tour, nav, model ? &*model : nullptr);
    } catch (const InvalidInput& e) {
      if (!model || model->world.empty() || model->world == world->name()) throw;
      throw InvalidInput(std::string(e.what()) + " (the model was learned on world '" +
                         model->world + "')");
    }
    const fs::path out = opts_.outDir();
    // A model from another world: its extent may overlap this world's by chance.
    const robot::TourResult r =
        withModelWorld("tour", model ? model->world : "", world->name(), [&] {
          return robot::driveTour(world, tour, nav, model ? &*model : nullptr, params, opts_.seed);
        });

    // The tour's path over the world's colour.
    writeFigure(*world, tour, nav, r, out / "tour_path.png");

    json j{{"world", world->name()},
           {"world_digest", world->digest()},
           {"tour", tour.name},
           {"navigator", robot::navigatorName(nav)},
           {"seed", opts_.seed},
           {"segments_s", r.segments},
           {"total_s", r.total},
           {"path_length_m", r.path_length},
           {"stuck_events", r.stuck_events},
           {"bumps", r.bumps},
           {"reached", r.reached}};
    if (!r.reached) {
      j["failed_segment"] = r.failed_segment + 1;
      j["reason"] = r.reason;
    }
    if (model) j["model"] = model_;
    writeSummary(out, j, params);
    std::cout << "tour " << tour.name << " (" << robot::navigatorName(nav)
              << "): " << (r.reached ? "reached" : "not reached: " + r.reason) << ", " << r.total
              << " s\n";
    return 0;
  }

 private:
  static void writeFigure(const robot::World& w, const robot::Tour& tour, robot::Navigator nav,
                          const robot::TourResult& r, const fs::path& file) {
    const GridGeometry& g = w.geometry();
    cv::Mat img(g.height, g.width, CV_8UC3);
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix) {
        const Rgb8 c = w.color(ix, iy);
        img.at<cv::Vec3b>(g.height - 1 - iy, ix) = cv::Vec3b(c.b, c.g, c.r);
      }
    const int s = robot::figures::defaultScale(g);
    img = robot::figures::upscale(img, s);
    robot::figures::drawPath(img, g, s, r.trajectory);
    std::vector<CellIndex> wp;
    for (const auto& p : tour.points) wp.push_back(g.cellOf(p));
    robot::figures::drawCells(img, g, s, wp, cv::Scalar(255, 120, 0));
    std::vector<std::string> gait_names;
    for (const auto& gait : w.gaits()) gait_names.push_back(gait.name);
    std::vector<robot::figures::Swatch> sw = robot::figures::gaitSwatches(gait_names);
    sw.push_back({cv::Vec3b(255, 120, 0), "waypoint"});
    sw.push_back({cv::Vec3b(255, 255, 255), "start"});
    std::ostringstream title;
    title << "Tour " << tour.name << ", " << robot::navigatorName(nav) << " navigator: " << r.total
          << " s" << (r.reached ? "" : " (not reached)") << " (line colour = gait)";
    robot::figures::writePng(file, robot::figures::annotate(img, {title.str(), {}, sw}));
  }

  std::string world_, tour_, model_, navigator_;
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::TourCommand;
TRAVEX_REGISTER_COMMAND(TourCommand)
