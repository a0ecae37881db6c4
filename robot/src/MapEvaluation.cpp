#include "travex/robot/MapEvaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"

namespace travex::robot {

namespace fs = std::filesystem;
using nlohmann::json;

mapping::ReferenceLayers worldReference(const World& world) {
  mapping::ReferenceLayers r;
  r.name = world.folder().empty() ? world.name() : world.folder().string();
  r.geometry = world.geometry();
  r.elevation = world.elevation();
  const GridGeometry& g = r.geometry;
  r.color_r = g.makeLayer();
  r.color_g = g.makeLayer();
  r.color_b = g.makeLayer();
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      const Rgb8 c = world.color(ix, iy);
      r.color_r(ix, iy) = c.r;
      r.color_g(ix, iy) = c.g;
      r.color_b(ix, iy) = c.b;
    }
  r.passability = world.passability();
  const Bounds& b = world.bounds();
  r.footprint_box =
      Eigen::AlignedBox2d(Eigen::Vector2d(b.xmin, b.ymin), Eigen::Vector2d(b.xmax, b.ymax));
  return r;
}

namespace {

/// The world terrain (index) under each model cell's centre (linear index), -1 outside the world.
/// @throws InvalidInput when no model cell lies on the world.
std::vector<int> modelCellTerrains(const NavigationModel& model, const World& world,
                                   const std::string& model_source) {
  const GridGeometry& mg = model.geometry;
  const GridGeometry& wg = world.geometry();
  std::vector<int> terrain_of(static_cast<std::size_t>(mg.size()), -1);
  bool any = false;
  for (int iy = 0; iy < mg.height; ++iy)
    for (int ix = 0; ix < mg.width; ++ix)
      if (const auto c = wg.cellAt(mg.center(ix, iy))) {
        terrain_of[static_cast<std::size_t>(mg.linear(ix, iy))] =
            world.terrainIndex()(c->x(), c->y());
        any = true;
      }
  if (!any)
    throw InvalidInput(model_source + ": the model's grid does not overlap the world " +
                       world.name());
  return terrain_of;
}

/// The model's cost layer of world gait `gait`. @throws InvalidInput when it has none.
const Layer& modelCostLayer(const NavigationModel& model, const Gait& gait,
                            const std::string& model_source) {
  const auto it = std::find(model.gaits.begin(), model.gaits.end(), gait.name);
  if (it == model.gaits.end())
    throw InvalidInput(model_source + ": the model has no cost layer for the world's gait '" +
                       gait.name + "'");
  return model.gait_costs[static_cast<std::size_t>(it - model.gaits.begin())];
}

}  // namespace

std::vector<CostAgreement> compareCosts(const NavigationModel& model, const World& world,
                                        const std::string& model_source) {
  const GridGeometry& mg = model.geometry;
  const auto& terrains = world.terrains();
  const std::vector<int> terrain_of = modelCellTerrains(model, world, model_source);

  std::vector<CostAgreement> out;
  for (std::size_t g = 0; g < world.gaits().size(); ++g) {
    const Gait& gait = world.gaits()[g];
    const Layer& cost = modelCostLayer(model, gait, model_source);
    CostAgreement a;
    a.gait = gait.name;
    std::vector<std::vector<double>> values(terrains.size());
    for (int i = 0; i < mg.size(); ++i) {
      const int t = terrain_of[static_cast<std::size_t>(i)];
      const float v = cost.data()[i];
      if (t >= 0 && std::isfinite(v)) values[static_cast<std::size_t>(t)].push_back(v);
    }
    for (std::size_t t = 0; t < terrains.size(); ++t) {
      TerrainCostAgreement tc;
      tc.id = terrains[t].id;
      tc.name = terrains[t].name;
      auto& v = values[t];
      tc.cells = v.size();
      tc.model_median = std::numeric_limits<double>::quiet_NaN();
      if (!v.empty()) {
        // Median: the mean of the two middle values for an even count.
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        tc.model_median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
      }
      const double speed = gait.max_speed * terrains[t].speed[g];
      tc.true_relative = speed > 0 ? 1.0 / speed : std::numeric_limits<double>::infinity();
      a.terrains.push_back(tc);
    }
    // Kendall's τ and the scaled ratio over the terrains the model has a cost for and the gait
    // can walk. An unwalkable terrain (speed 0: walls, boxes) is an obstacle of the geometry,
    // which passability scores; the cost model gives its top whatever class it looks like, so
    // its infinite true cost would only pull τ down (docs/decisions/evaluation.md).
    std::vector<double> m, tr;
    double m_min = std::numeric_limits<double>::infinity(), t_min = m_min;
    for (const auto& tc : a.terrains) {
      if (!std::isfinite(tc.model_median) || !std::isfinite(tc.true_relative)) continue;
      m.push_back(tc.model_median);
      tr.push_back(tc.true_relative);
      m_min = std::min(m_min, tc.model_median);
      t_min = std::min(t_min, tc.true_relative);
    }
    const double tau = mapping::kendallTau(m, tr);
    if (std::isfinite(tau)) a.rank_agreement = tau;
    double sum = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < m.size(); ++k) {
      if (!(m[k] > 0) || !(m_min > 0)) continue;
      sum += std::abs(std::log((m[k] / m_min) / (tr[k] / t_min)));
      ++n;
    }
    if (n > 0) a.ratio_error = sum / n;
    out.push_back(std::move(a));
  }
  return out;
}

std::optional<GaitChoiceAgreement> compareGaitChoice(const NavigationModel& model,
                                                     const World& world,
                                                     const std::vector<CostAgreement>& cost,
                                                     const std::string& model_source) {
  const auto& gaits = world.gaits();
  const auto& terrains = world.terrains();
  if (gaits.size() < 2) return std::nullopt;  // one gait: Eq. 13 has nothing to choose
  if (cost.size() != gaits.size())
    throw InvalidInput("compareGaitChoice: " + std::to_string(cost.size()) +
                       " cost agreements for " + std::to_string(gaits.size()) + " gaits");
  for (const auto& a : cost)
    if (a.terrains.size() != terrains.size())
      throw InvalidInput("compareGaitChoice: gait '" + a.gait + "' has " +
                         std::to_string(a.terrains.size()) + " terrains, the world " +
                         std::to_string(terrains.size()));

  // Per terrain, the model cells where every gait has a finite cost: where Eq. 13 compares them.
  std::vector<const Layer*> layers;
  for (const Gait& gait : gaits) layers.push_back(&modelCostLayer(model, gait, model_source));
  const std::vector<int> terrain_of = modelCellTerrains(model, world, model_source);
  std::vector<std::size_t> cells(terrains.size(), 0);
  for (std::size_t i = 0; i < terrain_of.size(); ++i) {
    if (terrain_of[i] < 0) continue;
    const bool all = std::all_of(layers.begin(), layers.end(), [i](const Layer* l) {
      return std::isfinite(l->data()[static_cast<Eigen::Index>(i)]);
    });
    if (all) ++cells[static_cast<std::size_t>(terrain_of[i])];
  }

  GaitChoiceAgreement out;
  std::size_t agreeing = 0, cells_all = 0, cells_agreeing = 0;
  for (std::size_t t = 0; t < terrains.size(); ++t) {
    // Both sides are compared across gaits on their own scale: the model's Eq. 20 of v_max / v
    // (one v_max for every gait) is strictly increasing in the true 1/v, so the argmins match.
    double m_min = std::numeric_limits<double>::infinity(), t_min = m_min;
    bool modelled = true;
    for (const auto& a : cost) {
      const TerrainCostAgreement& tc = a.terrains[t];
      if (!std::isfinite(tc.model_median)) modelled = false;
      m_min = std::min(m_min, tc.model_median);
      t_min = std::min(t_min, tc.true_relative);
    }
    if (!modelled || !std::isfinite(t_min)) continue;  // a gait without a median, or a wall
    TerrainGaitChoice c;
    c.id = terrains[t].id;
    c.name = terrains[t].name;
    c.cells = cells[t];
    for (std::size_t g = 0; g < gaits.size(); ++g) {
      const TerrainCostAgreement& tc = cost[g].terrains[t];
      if (tc.model_median == m_min) c.model_cheapest.push_back(gaits[g].name);
      // Speeds equal in exact arithmetic (0.05 · 0.25 and 0.0125 · 1) may differ by an ulp.
      if (tc.true_relative <= t_min * (1.0 + 1e-9)) c.true_cheapest.push_back(gaits[g].name);
    }
    c.agree = std::all_of(
        c.model_cheapest.begin(), c.model_cheapest.end(), [&c](const std::string& gait) {
          return std::find(c.true_cheapest.begin(), c.true_cheapest.end(), gait) !=
                 c.true_cheapest.end();
        });
    agreeing += c.agree ? 1 : 0;
    cells_all += c.cells;
    cells_agreeing += c.agree ? c.cells : 0;
    out.terrains.push_back(std::move(c));
  }
  if (!out.terrains.empty())
    out.agreement = static_cast<double>(agreeing) / static_cast<double>(out.terrains.size());
  if (cells_all > 0)
    out.agreement_cells = static_cast<double>(cells_agreeing) / static_cast<double>(cells_all);
  return out;
}

MapEvaluation evaluateAgainstWorld(const mapping::MapLayers& map, const World& world,
                                   double obstacle_roughness, const NavigationModel* model,
                                   const std::string& model_source) {
  mapping::ComparisonOptions o;
  o.obstacle_roughness = obstacle_roughness;
  MapEvaluation e;
  e.comparison = mapping::compareMaps(map, worldReference(world), o);
  if (model) {
    e.cost = compareCosts(*model, world, model_source);
    e.gait_choice = compareGaitChoice(*model, world, e.cost, model_source);
  }
  return e;
}

namespace {
/// A terrain's key in `terrains`: its name, and its id too when an earlier terrain has the name
/// (world-format.md does not make names unique; each terrain keeps its own entry).
std::string terrainKey(const json& terrains, const std::string& name, int id) {
  return terrains.contains(name) ? name + " (id " + std::to_string(id) + ")" : name;
}
}  // namespace

json costJson(const std::vector<CostAgreement>& cost) {
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j = json::object();
  for (const auto& a : cost) {
    json t = json::object();
    for (const auto& tc : a.terrains)
      t[terrainKey(t, tc.name, tc.id)] = {{"id", tc.id},
                                          {"cells", tc.cells},
                                          {"model_median", num(tc.model_median)},
                                          {"true_relative", num(tc.true_relative)}};
    j[a.gait] = {{"rank_agreement", opt(a.rank_agreement)},
                 {"ratio_error", opt(a.ratio_error)},
                 {"terrains", t}};
  }
  return j;
}

json gaitChoiceJson(const GaitChoiceAgreement& choice) {
  auto opt = [](const std::optional<double>& v) { return v ? json(*v) : json(nullptr); };
  // The single cheapest gait, null on a tie (the list names the tied gaits).
  auto single = [](const std::vector<std::string>& v) {
    return v.size() == 1 ? json(v.front()) : json(nullptr);
  };
  json t = json::object();
  for (const auto& c : choice.terrains)
    t[terrainKey(t, c.name, c.id)] = {{"id", c.id},
                                      {"cells", c.cells},
                                      {"model", single(c.model_cheapest)},
                                      {"true", single(c.true_cheapest)},
                                      {"agree", c.agree},
                                      {"model_cheapest", c.model_cheapest},
                                      {"true_cheapest", c.true_cheapest}};
  return {{"agreement", opt(choice.agreement)},
          {"agreement_cells", opt(choice.agreement_cells)},
          {"terrains", t}};
}

json writeEvaluation(const MapEvaluation& evaluation, const fs::path& dir, json head, int scale,
                     const Parameters* params) {
  const double range = mapping::writeComparisonPngs(evaluation.comparison, dir, 0.0, scale);
  json j = std::move(head);
  j.update(mapping::comparisonJson(evaluation.comparison));
  if (!evaluation.cost.empty()) j["cost"] = costJson(evaluation.cost);
  if (evaluation.gait_choice) j["gait_choice"] = gaitChoiceJson(*evaluation.gait_choice);
  j["elevation_error_png_range_m"] = range;
  if (params) j["parameters"] = params->toJson();
  writeTextAtomically(dir / "summary.json", j.dump(2) + "\n");
  return j;
}

}  // namespace travex::robot
