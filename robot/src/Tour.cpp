#include "travex/robot/Tour.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Yaml.hpp"
#include "travex/learning/CostMeasurement.hpp"
#include "travex/mapping/Render.hpp"
#include "travex/planning/CostMap.hpp"
#include "travex/planning/Footprint.hpp"
#include "travex/planning/GridPlanner.hpp"
#include "travex/robot/Bump.hpp"
#include "travex/robot/Controller.hpp"
#include "travex/robot/Simulator.hpp"

namespace travex::robot {

Navigator parseNavigator(const std::string& name) {
  if (name == "learned") return Navigator::Learned;
  if (name == "baseline") return Navigator::Baseline;
  if (name == "gait-selection") return Navigator::GaitSelection;
  if (name == "oracle") return Navigator::Oracle;
  throw InvalidConfig("--navigator: '" + name +
                      "' is not one of learned|baseline|gait-selection|oracle");
}

const char* navigatorName(Navigator n) {
  switch (n) {
    case Navigator::Learned:
      return "learned";
    case Navigator::Baseline:
      return "baseline";
    case Navigator::GaitSelection:
      return "gait-selection";
    case Navigator::Oracle:
      return "oracle";
  }
  return "?";
}

namespace {

constexpr int kNavigationVersion = 1;

void writeLayerTiff(const std::filesystem::path& file, const Layer& layer) {
  const int W = static_cast<int>(layer.rows()), H = static_cast<int>(layer.cols());
  cv::Mat img(H, W, CV_32F);
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) img.at<float>(H - 1 - iy, ix) = layer(ix, iy);
  mapping::writeImage(img, file);
}

Layer readLayerTiff(const std::filesystem::path& file, int W, int H) {
  // Checked first: OpenCV logs its own warning line for a file it cannot open.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InvalidInput(file.string() + ": missing (the model folder lacks this layer)");
  const cv::Mat img = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) throw InvalidInput(file.string() + ": missing or not a readable TIFF");
  if (img.type() != CV_32F || img.cols != W || img.rows != H)
    throw InvalidInput(file.string() + ": expected a " + std::to_string(W) + "x" +
                       std::to_string(H) + " float32 image");
  Layer l(W, H);
  for (int iy = 0; iy < H; ++iy)
    for (int ix = 0; ix < W; ++ix) l(ix, iy) = img.at<float>(H - 1 - iy, ix);
  return l;
}

}  // namespace

void NavigationModel::save(const std::filesystem::path& dir) const {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InvalidInput(dir.string() + ": cannot create folder: " + ec.message());
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "format" << YAML::Value << "travex-navigation-model"
    << YAML::Key << "version" << YAML::Value << kNavigationVersion << YAML::Key << "resolution"
    << YAML::Value << geometry.resolution << YAML::Key << "origin" << YAML::Value << YAML::Flow
    << YAML::BeginSeq << geometry.origin.x() << geometry.origin.y() << YAML::EndSeq << YAML::Key
    << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << geometry.width << geometry.height
    << YAML::EndSeq << YAML::Key << "gaits" << YAML::Value << YAML::Flow << gaits;
  if (!world.empty()) y << YAML::Key << "world" << YAML::Value << world;  // optional (version 1)
  y << YAML::EndMap;
  writeLayerTiff(dir / "passability.tif", passability);
  for (std::size_t g = 0; g < gaits.size(); ++g)
    writeLayerTiff(dir / ("cost_" + gaits[g] + ".tif"), gait_costs[g]);
  writeTextAtomically(dir / "navigation.yaml", std::string(y.c_str()) + "\n");
}

NavigationModel NavigationModel::load(const std::filesystem::path& dir) {
  const auto file = dir / "navigation.yaml";
  YAML::Node y;
  try {
    if (std::filesystem::is_directory(file)) throw YAML::BadFile(file.string());
    y = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw InvalidInput(file.string() +
                       ": no navigation model here (expected the model/ folder "
                       "of a travex explore run)");
  } catch (const YAML::Exception& e) {
    throw InvalidInput(file.string() + ": malformed YAML: " + e.what());
  } catch (const std::exception& e) {  // a stream failure (a device, an unreadable file)
    throw InvalidInput(file.string() + ": cannot be read: " + e.what());
  }
  if (const auto k = firstRepeatedKey(y))
    throw InvalidInput(file.string() + ": " + repeatedKeyMessage(*k));
  NavigationModel m;
  try {
    if (y["format"].as<std::string>() != "travex-navigation-model" ||
        y["version"].as<int>() != kNavigationVersion)
      throw InvalidInput(file.string() + ": not a travex navigation model of version " +
                         std::to_string(kNavigationVersion));
    m.geometry.resolution = y["resolution"].as<double>();
    m.geometry.origin = Position2(y["origin"][0].as<double>(), y["origin"][1].as<double>());
    m.geometry.width = y["size"][0].as<int>();
    m.geometry.height = y["size"][1].as<int>();
    m.gaits = y["gaits"].as<std::vector<std::string>>();
    if (y["world"]) m.world = y["world"].as<std::string>();
  } catch (const YAML::Exception& e) {
    throw InvalidInput(file.string() + ": missing or malformed key: " + e.what());
  }
  if (m.geometry.resolution <= 0 || m.geometry.width <= 0 || m.geometry.height <= 0 ||
      m.gaits.empty())
    throw InvalidInput(file.string() + ": bad geometry or no gaits");
  m.passability = readLayerTiff(dir / "passability.tif", m.geometry.width, m.geometry.height);
  for (const auto& g : m.gaits)
    m.gait_costs.push_back(
        readLayerTiff(dir / ("cost_" + g + ".tif"), m.geometry.width, m.geometry.height));
  return m;
}

NavigationModel trueNavigationModel(const World& world, const Parameters& params) {
  const double v_max = params.get("v_max");
  const double c_high = params.get("cost_high");
  const auto c_max = static_cast<float>(params.get("cost_max"));
  NavigationModel m;
  m.geometry = world.geometry();
  m.passability = world.passability();
  const GridGeometry& g = m.geometry;
  for (std::size_t gi = 0; gi < world.gaits().size(); ++gi) {
    m.gaits.push_back(world.gaits()[gi].name);
    Layer cost(g.width, g.height);
    for (int iy = 0; iy < g.height; ++iy)
      for (int ix = 0; ix < g.width; ++ix) {
        const double v = world.speed(static_cast<GaitId>(gi), ix, iy);
        // Eq. 20 of the relative cost v_max / v, then Algorithm 10's cap. A terrain the gait
        // cannot walk (a wall, a box) has no cost: it is an obstacle of the geometry, and a
        // cost there would push every path away from walls through the c_loss transform.
        cost(ix, iy) = v > 0.0 ? std::min(static_cast<float>(learning::CostMeasurement::transform(
                                              v_max / v, c_high)),
                                          c_max)
                               : kUnknown;
      }
    m.gait_costs.push_back(std::move(cost));
  }
  return m;
}

TourOptions TourOptions::fromParameters(const Parameters& p) {
  TourOptions o;
  o.segment_timeout = p.get("tour_segment_timeout");
  return o;
}

void checkTourInputs(const World& world, const Tour& tour, Navigator navigator,
                     const NavigationModel* model) {
  if (navigator == Navigator::Oracle && model != nullptr)
    throw InvalidConfig("--navigator oracle plans on the world's true costs and takes no --model");
  if (navigator != Navigator::Baseline && navigator != Navigator::Oracle && model == nullptr)
    throw InvalidConfig(std::string("--navigator ") + navigatorName(navigator) + " needs --model");
  if (model && model->gaits.size() != world.gaits().size())
    throw InvalidInput("--model: the model has " + std::to_string(model->gaits.size()) +
                       " gaits, the world " + std::to_string(world.gaits().size()));
  if (model)
    for (std::size_t g = 0; g < model->gaits.size(); ++g)
      if (model->gaits[g] != world.gaits()[g].name)
        throw InvalidInput("--model: gait '" + model->gaits[g] + "' is not the world's gait '" +
                           world.gaits()[g].name + "'");
  if (tour.points.size() < 2)
    throw InvalidInput("tour '" + tour.name + "' has fewer than 2 points");
  // A model learned on another world plans on a map that may not hold the tour: its waypoints
  // would fail one by one as "not reached" (exit 0), which reads like a bad model, not a
  // mismatched one.
  if (model)
    for (std::size_t k = 0; k < tour.points.size(); ++k)
      if (!model->geometry.cellAt(tour.points[k])) {
        const GridGeometry& mg = model->geometry;
        std::ostringstream msg;
        msg << "--model: its map (x " << mg.origin.x() << ".." << mg.origin.x() + mg.sizeX()
            << " m, y " << mg.origin.y() << ".." << mg.origin.y() + mg.sizeY()
            << " m) does not hold waypoint " << k << " (" << tour.points[k].x() << ", "
            << tour.points[k].y() << ") of tour '" << tour.name << "' of world " << world.name()
            << ": was it learned on another world?";
        throw InvalidInput(msg.str());
      }
}

TourResult driveTour(std::shared_ptr<const World> world, const Tour& tour, Navigator navigator,
                     const NavigationModel* model, const Parameters& params, std::uint64_t seed) {
  checkTourInputs(*world, tour, navigator, model);
  const TourOptions options = TourOptions::fromParameters(params);
  const auto cm_options = planning::CostMapOptions::fromParameters(params);
  // The per-gait costs the navigator plans and picks gaits with: the model's, or the truth's.
  std::optional<NavigationModel> truth;
  if (navigator == Navigator::Oracle) truth = trueNavigationModel(*world, params);
  const NavigationModel* costs = truth ? &*truth : model;

  // The map the navigator plans on: the model's, or the world's true geometry.
  GridGeometry g;
  Layer valid;
  if (model) {
    g = model->geometry;
    // The tour's waypoints are valid robot positions of the world (world-format.md), so their
    // footprints count as known: an exploration need not have mapped the few cells a waypoint at
    // the edge of the bounds reaches outside them (3 of 25 learned models missed one on
    // courtyard-small tour2, whose segment then failed with "goal invalid").
    std::vector<CellIndex> waypoints;
    for (const auto& q : tour.points) waypoints.push_back(g.cellOf(q));
    valid =
        planning::validRobotPositions(model->passability, g, params.get("robot_radius"), waypoints);
  } else {
    g = world->geometry();
    valid = world->validPositions();
  }
  // Cells found blocked on the way (see below) are obstacles for the rest of the tour.
  Layer passability = model ? model->passability : Layer();
  std::vector<CellIndex> waypoint_cells;
  for (const auto& q : tour.points) waypoint_cells.push_back(g.cellOf(q));
  const auto makeCostMap = [&](const Layer& v) {
    return navigator == Navigator::Learned || navigator == Navigator::Oracle
               ? planning::CostMap::fromGaitCosts(costs->gait_costs, v, g, cm_options)
               : planning::CostMap::flat(v, g, cm_options);
  };
  planning::CostMap cost_map = makeCostMap(valid);
  auto planner = std::make_unique<planning::GridPlanner>(cost_map);

  const Position2 d = tour.points[1] - tour.points[0];
  const Pose2 start{tour.points[0], std::atan2(d.y(), d.x())};
  Simulator sim(world, seed, SimulatorOptions::fromParameters(params), start);
  Controller controller(sim, Controller::Options::fromParameters(params));
  if (navigator == Navigator::Baseline)
    controller.useReactiveGaits();
  else
    controller.useCostModel(costs->gait_costs, g);

  TourResult r;
  Ticker trajectory_tick(2.0);
  for (std::size_t i = 1; i < tour.points.size(); ++i) {
    const Seconds t0 = sim.now();
    const CellIndex target = g.cellOf(tour.points[i]);
    bool reached = false;
    for (int attempt = 0; attempt <= options.replans && !reached; ++attempt) {
      const CellIndex from = g.cellOf(sim.pose().position);
      if ((from == target).all()) {
        reached = true;
        break;
      }
      const planning::PathResult path = planner->aStar(from, target);
      if (!path.found()) {
        r.reason =
            std::string("segment ") + std::to_string(i) + ": " + planning::toString(path.status);
        break;
      }
      std::vector<Position2> points;
      for (const auto& c : path.cells) points.push_back(g.center(c));
      controller.follow(points);
      Seconds blocked_since = -1.0;
      bool bumped = false;
      while (sim.now() - t0 < options.segment_timeout) {
        controller.update();
        sim.step();
        if (trajectory_tick.due(sim.now()))
          r.trajectory.emplace_back(sim.pose().position, sim.gait());
        if (controller.pathFinished()) break;
        // As the explorer does (docs/decisions/explorer.md): a model's map can miss an obstacle
        // edge (a box whose top was never seen leaves the ring of cells the world's step rule
        // makes obstacles looking passable). Pushing against it for 2 s marks the cells it
        // touches as obstacles and replans the segment.
        if (model && sim.motionState() == MotionState::Blocked) {
          if (blocked_since < 0.0) blocked_since = sim.now();
          if (sim.now() - blocked_since >= 2.0) {
            const Pose2 q = sim.pose();
            for (const auto& c : bumpedCells(sim, g, params.get("robot_radius")))
              passability(c.x(), c.y()) = 0.0f;
            std::vector<CellIndex> known = waypoint_cells;
            known.push_back(g.cellOf(q.position));  // where it stands is known
            valid =
                planning::validRobotPositions(passability, g, params.get("robot_radius"), known);
            cost_map = makeCostMap(valid);
            planner = std::make_unique<planning::GridPlanner>(cost_map);
            ++r.bumps;
            bumped = true;
            break;
          }
        } else {
          blocked_since = -1.0;
        }
      }
      if (bumped) {
        controller.stop();
        --attempt;  // a bump is not one of the replans of a path that ended short
        if (r.bumps > 200) {
          r.reason =
              "segment " + std::to_string(i) + ": blocked " + std::to_string(r.bumps) + " times";
          break;
        }
        continue;
      }
      reached = (g.cellOf(sim.pose().position) == target).all();
      if (sim.now() - t0 >= options.segment_timeout) {
        r.reason = "segment " + std::to_string(i) + ": not reached within " +
                   formatNumber(options.segment_timeout) + " s";
        break;
      }
    }
    if (!reached) {
      if (r.reason.empty())
        r.reason = "segment " + std::to_string(i) + ": path ended short of the waypoint";
      r.reached = false;
      r.failed_segment = static_cast<int>(i) - 1;
      break;
    }
    r.segments.push_back(sim.now() - t0);
  }
  controller.stop();
  for (Seconds s : r.segments) r.total += s;
  r.path_length = controller.pathLength();
  r.stuck_events = controller.stuckEvents();
  return r;
}

}  // namespace travex::robot
