#include "travex/learning/CostModelSet.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "ArrayFile.hpp"
#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"

namespace travex::learning {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormatName = "travex-cost-model";
constexpr const char* kIndexFile = "cost_model.json";

/// Doubles that may be infinite (JSON has no infinity).
json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double number(const json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    throw InvalidInput("not a number: '" + s + "'");
  }
  return j.get<double>();
}

json vectorJson(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}
Eigen::VectorXd vectorFrom(const json& j, int size, const std::string& what) {
  if (!j.is_array() || static_cast<int>(j.size()) != size)
    throw InvalidInput(what + " must be an array of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = j.at(static_cast<std::size_t>(i)).get<double>();
  if (!v.allFinite()) throw InvalidInput(what + " is not finite");
  return v;
}

json optionsJson(const GaitCostModelOptions& o) {
  return json{{"gp",
               {{"output_variance", o.gp.output_variance},
                {"length_scale", o.gp.length_scale},
                {"noise_std", o.gp.noise_std},
                {"prior_mean", o.gp.prior_mean},
                {"initial_jitter", o.gp.initial_jitter},
                {"max_jitter", o.gp.max_jitter}}},
              {"store",
               {{"sense_variance", o.store.sense_variance},
                {"initial_variance", o.store.initial_variance}}},
              {"igng",
               {{"sigma", o.igng.sigma},
                {"eps_winner", o.igng.eps_winner},
                {"eps_neighbor", o.igng.eps_neighbor},
                {"age_mature", o.igng.age_mature},
                {"age_max", o.igng.age_max},
                {"batch", o.igng.batch}}},
              {"classes",
               {{"erode_steps", o.classes.erode_steps},
                {"dilate_steps", o.classes.dilate_steps},
                {"dilate_size", o.classes.dilate_size}}},
              {"min_learning_set", o.min_learning_set},
              {"min_class_size", o.min_class_size},
              {"lattice_size", o.lattice_size},
              {"cost_max", o.cost_max},
              {"merge_identical_descriptors", o.merge_identical_descriptors},
              {"refactorise_fraction", o.refactorise_fraction},
              {"descriptor_size", o.descriptor_size}};
}

GaitCostModelOptions optionsFrom(const json& j) {
  GaitCostModelOptions o;
  const json& gp = j.at("gp");
  o.gp.output_variance = gp.at("output_variance").get<double>();
  o.gp.length_scale = gp.at("length_scale").get<double>();
  o.gp.noise_std = gp.at("noise_std").get<double>();
  o.gp.prior_mean = gp.at("prior_mean").get<double>();
  o.gp.initial_jitter = gp.at("initial_jitter").get<double>();
  o.gp.max_jitter = gp.at("max_jitter").get<double>();
  o.store.sense_variance = j.at("store").at("sense_variance").get<double>();
  o.store.initial_variance = j.at("store").at("initial_variance").get<double>();
  const json& ig = j.at("igng");
  o.igng.sigma = ig.at("sigma").get<double>();
  o.igng.eps_winner = ig.at("eps_winner").get<double>();
  o.igng.eps_neighbor = ig.at("eps_neighbor").get<double>();
  o.igng.age_mature = ig.at("age_mature").get<int>();
  o.igng.age_max = ig.at("age_max").get<int>();
  o.igng.batch = ig.at("batch").get<int>();
  o.classes.erode_steps = j.at("classes").at("erode_steps").get<int>();
  o.classes.dilate_steps = j.at("classes").at("dilate_steps").get<int>();
  o.classes.dilate_size = j.at("classes").at("dilate_size").get<int>();
  o.min_learning_set = j.at("min_learning_set").get<int>();
  o.min_class_size = j.at("min_class_size").get<int>();
  o.lattice_size = j.at("lattice_size").get<double>();
  o.cost_max = j.at("cost_max").get<double>();
  o.merge_identical_descriptors = j.at("merge_identical_descriptors").get<bool>();
  o.refactorise_fraction = j.at("refactorise_fraction").get<double>();
  o.descriptor_size = j.at("descriptor_size").get<int>();
  return o;
}

}  // namespace

/// Saving and restoring the private state of a GaitCostModel.
struct ModelArchive {
  static json save(const GaitCostModel& m, detail::ArrayWriter& w) {
    const GridGeometry& g = m.geometry_;
    const auto n = static_cast<std::uint64_t>(g.size());
    const auto W = static_cast<std::uint64_t>(g.width), H = static_cast<std::uint64_t>(g.height);
    w.add("store_cost", m.store_.costState().data(), n, 1);
    w.add("store_variance", m.store_.varianceState().data(), n, 1);
    w.add("store_counts", m.store_.counts().data(), W, H);
    w.add("classes_assigned", m.terrain_.assigned().data(), W, H);
    w.add("classes_learning", m.terrain_.learning().data(), W, H);
    w.add("classes_planning", m.terrain_.planning().data(), W, H);
    IntLayer described = m.terrain_.describedMask();
    if (m.has_descriptors_)
      for (int c : m.descriptors_.cells()) described.data()[c] = 1;
    w.add("described", described.data(), W, H);
    // GP learning set: one row per cell of L (cell, descriptor, target).
    const int dim = m.options_.descriptor_size;
    std::vector<int> cells;
    std::vector<float> descriptors;
    std::vector<double> targets;
    for (const auto& [cell, entry] : m.cells_) {
      cells.push_back(cell);
      const auto& d = m.groups_.at(entry.group).descriptor;
      descriptors.insert(descriptors.end(), d.begin(), d.end());
      targets.push_back(entry.y);
    }
    const auto L = static_cast<std::uint64_t>(cells.size());
    w.add("learning_cells", cells.data(), L, 1);
    w.add("learning_descriptors", descriptors.data(), static_cast<std::uint64_t>(dim), L);
    w.add("learning_targets", targets.data(), L, 1);

    json j;
    j["learned"] = m.learned_;
    j["learning_pairs"] = cells.size();
    j["learning_set_size"] = m.learning_set_size_;
    j["measurements_stored"] = m.stored_;
    j["measurements_rejected"] = m.rejected_;
    json neurons = json::array();
    for (const auto& nn : m.igng_.neurons())
      neurons.push_back({{"id", nn.id},
                         {"age", nn.age},
                         {"mature", nn.mature},
                         {"wins", nn.wins},
                         {"weight", vectorJson(nn.weight)}});
    json edges = json::array();
    for (const auto& e : m.igng_.edges()) edges.push_back({e.a, e.b, e.age});
    j["igng"] = {{"next_id", m.igng_.nextId()}, {"neurons", neurons}, {"edges", edges}};
    json classes = json::array();
    for (const auto& c : m.classes_)
      classes.push_back({{"id", c.terrain.id},
                         {"prototype", vectorJson(c.terrain.prototype)},
                         {"neurons", c.terrain.neurons},
                         {"mean", number(c.prediction.mean)},
                         {"variance", number(c.prediction.variance)},
                         {"cost", number(c.cost)},
                         {"information_gain", number(c.information_gain)},
                         {"interior_cells", c.interior_cells},
                         {"measured_cells", c.measured_cells},
                         {"pruned", c.pruned}});
    j["classes"] = classes;
    json goals = json::array();
    for (const auto& gl : m.goals_) {
      json sites = json::array();
      for (const auto& s : gl.sites) sites.push_back({s.x(), s.y()});
      goals.push_back({{"class_id", gl.class_id},
                       {"information_gain", number(gl.information_gain)},
                       {"sites", sites}});
    }
    j["goals"] = goals;
    return j;
  }

  static GaitCostModel load(const json& j, const detail::ArrayReader& r, const GridGeometry& g,
                            const GaitCostModelOptions& options, const std::string& name) {
    GaitCostModel m(g, options, name);
    const auto n = static_cast<std::uint64_t>(g.size());
    const auto W = static_cast<std::uint64_t>(g.width), H = static_cast<std::uint64_t>(g.height);
    m.store_ = CostStore::fromState(g, options.store, r.f64("store_cost", n, 1),
                                    r.f64("store_variance", n, 1), r.i32("store_counts", W, H));
    auto layer = [&](const std::string& key) {
      const std::vector<int> v = r.i32(key, W, H);
      return IntLayer(Eigen::Map<const IntLayer>(v.data(), g.width, g.height));
    };
    m.terrain_.restore(layer("classes_assigned"), layer("classes_learning"),
                       layer("classes_planning"), layer("described"));

    const int dim = options.descriptor_size;
    const json& ig = j.at("igng");
    std::vector<Igng::Neuron> neurons;
    for (const auto& nj : ig.at("neurons")) {
      Igng::Neuron nn;
      nn.id = nj.at("id").get<int>();
      nn.age = nj.at("age").get<int>();
      nn.mature = nj.at("mature").get<bool>();
      nn.wins = nj.at("wins").get<std::int64_t>();
      nn.weight = vectorFrom(nj.at("weight"), dim, "IGNG neuron weight");
      neurons.push_back(std::move(nn));
    }
    std::vector<Igng::Edge> edges;
    for (const auto& ej : ig.at("edges"))
      edges.push_back(Igng::Edge{ej.at(0).get<int>(), ej.at(1).get<int>(), ej.at(2).get<int>()});
    m.igng_ = Igng::fromState(dim, options.igng, std::move(neurons), std::move(edges),
                              ig.at("next_id").get<int>());

    std::set<int> ids;
    for (const auto& cj : j.at("classes")) {
      ClassState c;
      c.terrain.id = cj.at("id").get<int>();
      if (!ids.insert(c.terrain.id).second ||
          (!m.classes_.empty() && c.terrain.id < m.classes_.back().terrain.id))
        throw InvalidInput("classes must have increasing ids");
      c.terrain.prototype = vectorFrom(cj.at("prototype"), dim, "class prototype");
      c.terrain.neurons = cj.at("neurons").get<std::vector<int>>();
      c.prediction = Prediction{number(cj.at("mean")), number(cj.at("variance")),
                                options.gp.noise_std * options.gp.noise_std};
      c.cost = number(cj.at("cost"));
      if (!std::isfinite(c.cost)) throw InvalidInput("class cost is not finite");
      c.information_gain = number(cj.at("information_gain"));
      c.interior_cells = cj.at("interior_cells").get<int>();
      c.measured_cells = cj.at("measured_cells").get<int>();
      c.pruned = cj.at("pruned").get<bool>();
      m.classes_.push_back(std::move(c));
    }
    for (const auto& gj : j.at("goals")) {
      CostGoal gl;
      gl.class_id = gj.at("class_id").get<int>();
      gl.information_gain = number(gj.at("information_gain"));
      for (const auto& sj : gj.at("sites")) {
        const CellIndex c(sj.at(0).get<int>(), sj.at(1).get<int>());
        if (!g.contains(c)) throw InvalidInput("goal site outside the grid");
        gl.sites.push_back(c);
      }
      m.goals_.push_back(std::move(gl));
    }

    // The GP from its learning set (merging as learn() does).
    const std::size_t L = j.at("learning_pairs").get<std::size_t>();
    const std::vector<int> lc = r.i32("learning_cells", L, 1);
    const std::vector<float> ld = r.f32("learning_descriptors", static_cast<std::uint64_t>(dim), L);
    const std::vector<double> ly = r.f64("learning_targets", L, 1);
    std::vector<float> d(static_cast<std::size_t>(dim));
    for (std::size_t i = 0; i < L; ++i) {
      if (lc[i] < 0 || lc[i] >= g.size() || m.cells_.count(lc[i]))
        throw InvalidInput("learning set cell out of range or repeated");
      if (!std::isfinite(ly[i])) throw InvalidInput("learning set target is not finite");
      std::copy(ld.begin() + static_cast<std::ptrdiff_t>(i * dim),
                ld.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim), d.begin());
      for (float v : d)
        if (!std::isfinite(v)) throw InvalidInput("learning set descriptor is not finite");
      const std::int64_t gid = m.groupFor(d, lc[i]);
      auto& grp = m.groups_.at(gid);
      grp.sum_y += ly[i];
      ++grp.count;
      m.cells_.emplace(lc[i], GaitCostModel::CellEntry{gid, ly[i]});
    }
    m.learned_ = j.at("learned").get<bool>();
    if (m.learned_) m.rebuildGp();
    m.learning_set_size_ = j.at("learning_set_size").get<std::size_t>();
    m.stored_ = j.at("measurements_stored").get<std::size_t>();
    m.rejected_ = j.at("measurements_rejected").get<std::size_t>();
    // The saved class predictions and costs stand until something changes.
    m.predicted_gp_version_ = m.gp_version_;
    m.predicted_classes_version_ = m.classes_version_;
    m.fillPlanningLayer();
    m.planning_dirty_ = false;
    return m;
  }
};

double idealGaitCost(double v_max, double max_speed, double cost_high) {
  if (!(v_max > 0.0) || !(max_speed > 0.0) || !(cost_high > 0.0) || !std::isfinite(v_max) ||
      !std::isfinite(max_speed) || !std::isfinite(cost_high))
    throw InvalidConfig("ideal gait cost: v_max, max_speed and cost_high must be positive");
  return CostMeasurement::transform(v_max / max_speed, cost_high);  // Eq. 20
}

CostModelSet::CostModelSet(std::vector<std::string> gait_names, const GridGeometry& geometry,
                           GaitCostModel::Options options, std::vector<double> prior_means)
    : names_(std::move(gait_names)), geometry_(geometry), options_(options) {
  if (names_.empty()) throw InvalidConfig("cost models: the world has no gaits");
  std::set<std::string> unique(names_.begin(), names_.end());
  if (unique.size() != names_.size()) throw InvalidConfig("cost models: duplicate gait names");
  if (!prior_means.empty() && prior_means.size() != names_.size())
    throw InvalidConfig("cost models: " + std::to_string(prior_means.size()) + " prior means for " +
                        std::to_string(names_.size()) + " gaits");
  for (std::size_t g = 0; g < names_.size(); ++g) {
    GaitCostModel::Options o = options;
    if (!prior_means.empty()) {
      if (!(prior_means[g] > 0.0) || !std::isfinite(prior_means[g]))
        throw InvalidConfig("cost models: gait '" + names_[g] + "' has prior mean " +
                            formatNumber(prior_means[g]) + "; it must be positive");
      o.gp.prior_mean = prior_means[g];
    }
    models_.emplace_back(geometry, o, names_[g]);
  }
}

std::vector<double> CostModelSet::priorMeans() const {
  std::vector<double> p;
  for (const auto& m : models_) p.push_back(m.options().gp.prior_mean);
  return p;
}

GaitCostModel& CostModelSet::model(GaitId gait) {
  if (gait < 0 || gait >= static_cast<GaitId>(models_.size()))
    throw InvalidInput("cost models: unknown gait id " + std::to_string(gait));
  return models_[static_cast<std::size_t>(gait)];
}
const GaitCostModel& CostModelSet::model(GaitId gait) const {
  return const_cast<CostModelSet*>(this)->model(gait);
}

bool CostModelSet::insertMeasurement(const CostObservation& o) {
  return model(o.gait).insertMeasurement(o.cell, o.cost);
}

void CostModelSet::update(const DescriptorTable& descriptors, Rng& rng, const Layer* site_mask) {
  for (auto& m : models_) m.update(descriptors, rng, site_mask);
}

void CostModelSet::classify(const DescriptorTable& descriptors) {
  for (auto& m : models_) m.classify(descriptors);
}

Layer CostModelSet::bestCost() {
  Layer best = geometry_.makeLayer();
  for (auto& m : models_) {
    const Layer& c = m.planningCost();
    best = (best.isNaN() || c < best).select(c, best);  // Eq. 13; NaN in c never wins
  }
  return best;
}

IntLayer CostModelSet::bestGait() {
  IntLayer gait = IntLayer::Constant(geometry_.width, geometry_.height, -1);
  Layer best = geometry_.makeLayer();
  for (std::size_t g = 0; g < models_.size(); ++g) {
    const Layer& c = models_[g].planningCost();
    for (Eigen::Index i = 0; i < c.size(); ++i) {
      const float v = c.data()[i];
      if (std::isnan(v)) continue;
      if (gait.data()[i] < 0 || v < best.data()[i]) {  // strict: ties keep the lower gait id
        best.data()[i] = v;
        gait.data()[i] = static_cast<int>(g);
      }
    }
  }
  return gait;
}

bool CostModelSet::finished() const {
  for (const auto& m : models_)
    if (!m.learned() || m.goalCount() != 0) return false;
  return true;
}

std::size_t CostModelSet::goalCount() const {
  std::size_t n = 0;
  for (const auto& m : models_) n += m.goalCount();
  return n;
}

void CostModelSet::save(const fs::path& dir) const {
  json index;
  index["format"] = kFormatName;
  index["version"] = kFormatVersion;
  index["geometry"] = {{"resolution", geometry_.resolution},
                       {"origin", {geometry_.origin.x(), geometry_.origin.y()}},
                       {"width", geometry_.width},
                       {"height", geometry_.height}};
  index["options"] = optionsJson(options_);
  json gaits = json::array();
  for (std::size_t g = 0; g < models_.size(); ++g) {
    detail::ArrayWriter w;
    json state = ModelArchive::save(models_[g], w);
    const std::string file = "gait_" + std::to_string(g) + ".bin";
    w.write(dir / file);
    gaits.push_back({{"name", names_[g]},
                     {"file", file},
                     {"prior_mean", models_[g].options().gp.prior_mean},
                     {"model", state}});
  }
  index["gaits"] = gaits;
  writeTextAtomically(dir / kIndexFile, index.dump(1) + "\n");  // written last
}

CostModelSet CostModelSet::load(const fs::path& dir) {
  const fs::path index_file = dir / kIndexFile;
  std::ifstream in(index_file);
  if (!in) throw InvalidInput(index_file.string() + ": cannot read the cost model");
  json index;
  try {
    index = json::parse(in);
  } catch (const json::exception& e) {
    throw InvalidInput(index_file.string() + ": corrupt JSON (" + e.what() + ")");
  }
  try {
    if (!index.is_object() || index.value("format", std::string()) != kFormatName)
      throw InvalidInput("not a travex cost model (format must be '" + std::string(kFormatName) +
                         "')");
    const int version = index.at("version").get<int>();
    if (version != kFormatVersion)
      throw InvalidInput("cost model format version " + std::to_string(version) +
                         ", this travex reads version " + std::to_string(kFormatVersion));
    GridGeometry g;
    const json& gj = index.at("geometry");
    g.resolution = gj.at("resolution").get<double>();
    g.origin = Position2(gj.at("origin").at(0).get<double>(), gj.at("origin").at(1).get<double>());
    g.width = gj.at("width").get<int>();
    g.height = gj.at("height").get<int>();
    if (g.width <= 0 || g.height <= 0 || !(g.resolution > 0.0) ||
        static_cast<double>(g.width) * g.height > 4e8)
      throw InvalidInput("bad grid geometry");
    const GaitCostModelOptions options = optionsFrom(index.at("options"));
    std::vector<std::string> names;
    std::vector<double> priors;  // per gait since the prior-mean decision; else the shared one
    for (const auto& gait : index.at("gaits")) {
      names.push_back(gait.at("name").get<std::string>());
      priors.push_back(gait.contains("prior_mean") ? gait.at("prior_mean").get<double>()
                                                   : options.gp.prior_mean);
    }
    CostModelSet set(names, g, options, priors);
    std::size_t k = 0;
    for (const auto& gait : index.at("gaits")) {
      const fs::path file = dir / gait.at("file").get<std::string>();
      const detail::ArrayReader reader(file);  // throws naming the .bin file
      try {
        set.models_[k] =
            ModelArchive::load(gait.at("model"), reader, g, set.models_[k].options(), names[k]);
      } catch (const InvalidInput& e) {
        throw InvalidInput(file.string() + ": " + e.what());
      }
      ++k;
    }
    return set;
  } catch (const json::exception& e) {
    throw InvalidInput(index_file.string() + ": " + e.what());
  } catch (const InvalidConfig& e) {
    throw InvalidInput(index_file.string() + ": " + e.what());
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    if (msg.find(dir.string()) != std::string::npos) throw;
    throw InvalidInput(index_file.string() + ": " + msg);
  }
}

}  // namespace travex::learning
