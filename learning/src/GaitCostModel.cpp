#include "travex/learning/GaitCostModel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::learning {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinPlanningCost = 1e-3;  // planners need positive per-meter costs
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string gridText(const GridGeometry& g) {
  return std::to_string(g.width) + "x" + std::to_string(g.height) + " cells of " +
         formatNumber(g.resolution) + " m at (" + formatNumber(g.origin.x()) + ", " +
         formatNumber(g.origin.y()) + ")";
}

}  // namespace

GaitCostModelOptions GaitCostModelOptions::fromParameters(const Parameters& p) {
  GaitCostModelOptions o;
  o.gp = GaussianProcessOptions::fromParameters(p);
  o.store = CostStoreOptions::fromParameters(p);
  o.igng = IgngOptions::fromParameters(p);
  o.classes = TerrainClassesOptions::fromParameters(p);
  o.min_learning_set = p.getInt("min_learning_set");
  o.min_class_size = p.getInt("min_class_size");
  o.lattice_size = p.get("lattice_size");
  o.cost_max = p.get("cost_max");
  o.merge_identical_descriptors = p.getInt("gp_merge_descriptors") != 0;
  o.refactorise_fraction = p.get("gp_refactorise_fraction");
  return o;
}

std::size_t GaitCostModel::VectorHash::operator()(const std::vector<float>& v) const {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  const auto* b = reinterpret_cast<const unsigned char*>(v.data());
  for (std::size_t i = 0; i < v.size() * sizeof(float); ++i) h = (h ^ b[i]) * 1099511628211ull;
  return static_cast<std::size_t>(h);
}

GaitCostModel::GaitCostModel(const GridGeometry& geometry, Options options, std::string name)
    : name_(std::move(name)),
      geometry_(geometry),
      options_(options),
      store_(geometry, options.store),
      gp_(options.descriptor_size, options.gp),
      igng_(options.descriptor_size, options.igng),
      terrain_(options.classes) {
  if (geometry.width <= 0 || geometry.height <= 0 || !(geometry.resolution > 0.0))
    throw InvalidConfig("cost model: the grid must have positive size and resolution");
  if (options.min_learning_set < 1) throw InvalidConfig("min_learning_set: must be at least 1");
  if (options.min_class_size < 0) throw InvalidConfig("min_class_size: must be non-negative");
  if (!(options.lattice_size > 0.0)) throw InvalidConfig("lattice_size: must be positive");
  if (!(options.cost_max > 0.0)) throw InvalidConfig("cost_max: must be positive");
  if (!(options.refactorise_fraction >= 0.0))
    throw InvalidConfig("gp_refactorise_fraction: must be non-negative");
  planning_cost_ = geometry.makeLayer();
  terrain_.restore(IntLayer::Constant(geometry.width, geometry.height, kNoClass),
                   IntLayer::Constant(geometry.width, geometry.height, kNoClass),
                   IntLayer::Constant(geometry.width, geometry.height, kNoClass),
                   IntLayer::Zero(geometry.width, geometry.height));
}

void GaitCostModel::checkDescriptors(const DescriptorTable& d) const {
  if (d.dimension() != options_.descriptor_size)
    throw InvalidInput("descriptors: " + std::to_string(d.dimension()) + " bins, the cost model '" +
                       name_ + "' expects " + std::to_string(options_.descriptor_size));
  if (!(d.geometry() == geometry_))
    throw InvalidInput("descriptors: grid " + gridText(d.geometry()) +
                       " differs from the cost model's " + gridText(geometry_));
}

const ClassState* GaitCostModel::findClass(int id) const {
  const int i = classIndex(id);
  return i < 0 ? nullptr : &classes_[static_cast<std::size_t>(i)];
}

int GaitCostModel::classIndex(int class_id) const {
  if (class_id == kNoClass) return -1;
  // Classes are sorted by id.
  const auto it = std::lower_bound(classes_.begin(), classes_.end(), class_id,
                                   [](const ClassState& c, int id) { return c.terrain.id < id; });
  if (it == classes_.end() || it->terrain.id != class_id) return -1;
  return static_cast<int>(it - classes_.begin());
}

double GaitCostModel::classGain(int class_id) const {
  const int i = classIndex(class_id);
  return i < 0 ? 0.0 : classes_[static_cast<std::size_t>(i)].information_gain;  // I_C(∅) = 0
}

bool GaitCostModel::insertMeasurement(const CellIndex& cell, double z) {
  if (!std::isfinite(z))
    throw InvalidInput("cost model '" + name_ + "': cost measurement at cell (" +
                       std::to_string(cell.x()) + ", " + std::to_string(cell.y()) +
                       ") is not finite");
  if (!geometry_.contains(cell)) return false;
  std::optional<Prediction> prediction;
  double gain = 0.0;
  const int linear = geometry_.linear(cell);
  if (learned_ && has_descriptors_) {
    const int col = descriptors_.columnOf(linear);
    if (col >= 0) {
      const std::size_t version = gp_version_ * 1000003u + descriptors_version_;
      if (cache_cell_ != linear || cache_version_ != version) {
        cache_prediction_ = gp_.predict(descriptors_.descriptor(col));
        cache_cell_ = linear;
        cache_version_ = version;
      }
      prediction = cache_prediction_;
    }
    gain = classGain(terrain_.learning()(cell.x(), cell.y()));
  }
  if (!CostStore::isNovel(z, prediction, gain)) {
    ++rejected_;
    return false;
  }
  store_.insert(cell, z);
  ++stored_;
  return true;
}

bool GaitCostModel::storeMeasurement(const CellIndex& cell, double z) {
  if (!std::isfinite(z))
    throw InvalidInput("cost model '" + name_ + "': cost measurement at cell (" +
                       std::to_string(cell.x()) + ", " + std::to_string(cell.y()) +
                       ") is not finite");
  if (!geometry_.contains(cell)) return false;
  store_.insert(cell, z);
  ++stored_;
  return true;
}

std::int64_t GaitCostModel::groupFor(const std::vector<float>& descriptor, int cell) {
  if (options_.merge_identical_descriptors) {
    const auto it = group_of_descriptor_.find(descriptor);
    if (it != group_of_descriptor_.end()) return it->second;
  }
  const std::int64_t id = next_group_++;
  Group g;
  g.descriptor = descriptor;
  groups_.emplace(id, std::move(g));
  if (options_.merge_identical_descriptors) group_of_descriptor_.emplace(descriptor, id);
  (void)cell;
  return id;
}

void GaitCostModel::removeFromGroup(std::int64_t group, double y) {
  Group& g = groups_.at(group);
  g.sum_y -= y;
  --g.count;
  g.dirty = true;
}

void GaitCostModel::rebuildGp() {
  std::vector<GaussianProcess::Key> keys;
  for (const auto& [id, g] : groups_)
    if (g.count > 0) keys.push_back(id);
  const auto n = static_cast<Eigen::Index>(keys.size());
  Eigen::MatrixXd X(options_.descriptor_size, n);
  Eigen::VectorXd y(n), noise(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Group& g = groups_.at(keys[static_cast<std::size_t>(i)]);
    X.col(i) = Eigen::Map<const Eigen::VectorXf>(g.descriptor.data(), options_.descriptor_size)
                   .cast<double>();
    y(i) = g.sum_y / g.count;
    noise(i) = gp_.noiseVariance() / g.count;
    g.in_gp = true;
    g.gp_count = g.count;
    g.dirty = false;
  }
  gp_.assign(keys, X, y, noise);
}

void GaitCostModel::learn(const std::vector<Layer>& descriptor_layers) {
  learn(DescriptorTable::fromLayers(geometry_, descriptor_layers, options_.descriptor_size));
}

void GaitCostModel::learn(const DescriptorTable& descriptors) {
  checkDescriptors(descriptors);
  descriptors_ = descriptors;
  has_descriptors_ = true;
  ++descriptors_version_;

  // Learning set L: described cells with a measured cost (Algorithm 5 lines 4–6).
  std::vector<int> L;
  for (int cell : descriptors.cells())
    if (store_.has(cell)) L.push_back(cell);
  learning_set_size_ = L.size();
  if (L.size() < static_cast<std::size_t>(options_.min_learning_set)) {
    // Too few pairs: no regressor (avoids over-confident early predictors, Section 4.3.2).
    if (learned_ || !gp_.empty()) ++gp_version_;
    gp_.clear();
    cells_.clear();
    groups_.clear();
    group_of_descriptor_.clear();
    learned_ = false;
    return;
  }

  // Diff L against the bookkeeping.
  const int dim = options_.descriptor_size;
  std::vector<float> d(static_cast<std::size_t>(dim));
  std::set<int> seen;
  bool changed = false;
  for (int cell : L) {
    seen.insert(cell);
    const int col = descriptors.columnOf(cell);
    for (int b = 0; b < dim; ++b) d[static_cast<std::size_t>(b)] = descriptors.values()(b, col);
    const double y = store_.cost(cell);
    auto it = cells_.find(cell);
    if (it != cells_.end()) {
      Group& old = groups_.at(it->second.group);
      if (old.descriptor == d) {
        if (it->second.y != y) {
          old.sum_y += y - it->second.y;
          old.dirty = true;
          it->second.y = y;
          changed = true;
        }
        continue;
      }
      removeFromGroup(it->second.group, it->second.y);  // the cell's descriptor changed
      cells_.erase(it);
    }
    const std::int64_t gid = groupFor(d, cell);
    Group& g = groups_.at(gid);
    g.sum_y += y;
    ++g.count;
    g.dirty = true;
    cells_.emplace(cell, CellEntry{gid, y});
    changed = true;
  }
  for (auto it = cells_.begin(); it != cells_.end();) {
    if (seen.count(it->first)) {
      ++it;
      continue;
    }
    removeFromGroup(it->second.group, it->second.y);  // lost its descriptor
    it = cells_.erase(it);
    changed = true;
  }
  if (!changed && learned_) return;

  // Apply the group changes to the GP, or rebuild when that is cheaper.
  std::size_t structural = 0;
  for (const auto& [id, g] : groups_)
    if (g.dirty && (g.count == 0) != !g.in_gp) ++structural;  // added or removed points
  const bool rebuild = gp_.empty() || !gp_.status().ok ||
                       static_cast<double>(structural) >
                           options_.refactorise_fraction * static_cast<double>(gp_.size());
  for (auto it = groups_.begin(); it != groups_.end();) {
    Group& g = it->second;
    if (g.count == 0) {
      if (!rebuild && g.in_gp) gp_.remove(it->first);
      if (options_.merge_identical_descriptors) group_of_descriptor_.erase(g.descriptor);
      it = groups_.erase(it);
      continue;
    }
    if (!rebuild && g.dirty) {
      const double mean = g.sum_y / g.count;
      const double noise = gp_.noiseVariance() / g.count;
      if (!g.in_gp) {
        gp_.add(it->first,
                Eigen::Map<const Eigen::VectorXf>(g.descriptor.data(), dim).cast<double>(), mean,
                noise);
        g.in_gp = true;
      } else {
        if (g.gp_count != g.count) gp_.setNoiseVariance(it->first, noise);
        gp_.setTarget(it->first, mean);
      }
      g.gp_count = g.count;
      g.dirty = false;
    }
    ++it;
  }
  if (rebuild) rebuildGp();
  learned_ = true;
  ++gp_version_;
}

void GaitCostModel::cluster(const std::vector<Layer>& descriptor_layers, Rng& rng) {
  cluster(DescriptorTable::fromLayers(geometry_, descriptor_layers, options_.descriptor_size), rng);
}

void GaitCostModel::cluster(const DescriptorTable& descriptors, Rng& rng) {
  checkDescriptors(descriptors);
  descriptors_ = descriptors;
  has_descriptors_ = true;
  ++descriptors_version_;
  igng_.adaptBatch(descriptors, rng);  // Algorithm 7 lines 2–6
  const std::vector<TerrainClass> classes = igng_.classes();
  terrain_.update(descriptors, classes);  // lines 7–9
  // Keep what is known about surviving classes until computeInformationGain() refreshes it.
  std::vector<ClassState> next;
  for (const auto& c : classes) {
    const ClassState* old = findClass(c.id);
    ClassState s = old ? *old : ClassState();
    s.terrain = c;
    next.push_back(std::move(s));
  }
  classes_ = std::move(next);
  // The goals stay until identifyGoals() replaces them: an empty goal set means "finished".
  ++classes_version_;
  planning_dirty_ = true;
}

void GaitCostModel::classify(const DescriptorTable& descriptors) {
  checkDescriptors(descriptors);
  if (classes_.empty()) return;
  descriptors_ = descriptors;
  has_descriptors_ = true;
  ++descriptors_version_;
  std::vector<TerrainClass> classes;
  classes.reserve(classes_.size());
  for (const auto& c : classes_) classes.push_back(c.terrain);
  terrain_.update(descriptors, classes);  // Eq. 17 and erosion, as in cluster()
  planning_dirty_ = true;
}

void GaitCostModel::refreshPredictions() {
  if (predicted_gp_version_ == gp_version_ && predicted_classes_version_ == classes_version_)
    return;
  const auto k = static_cast<Eigen::Index>(classes_.size());
  Eigen::MatrixXd P(options_.descriptor_size, k);
  for (Eigen::Index i = 0; i < k; ++i)
    P.col(i) = classes_[static_cast<std::size_t>(i)].terrain.prototype;
  Eigen::VectorXd mean, variance;
  if (learned_) {
    // The prototypes are the GP's registered query points: between IGNG rounds their predictions
    // follow appends and target changes in O(n k) instead of O(n² k).
    if (query_classes_version_ != classes_version_) {
      gp_.setQueryPoints(P);
      query_classes_version_ = classes_version_;
    }
    gp_.predictQueries(mean, variance);
  } else {
    mean = Eigen::VectorXd::Constant(k, options_.gp.prior_mean);
    variance = Eigen::VectorXd::Constant(k, options_.gp.output_variance);
  }
  for (Eigen::Index i = 0; i < k; ++i) {
    ClassState& c = classes_[static_cast<std::size_t>(i)];
    c.prediction = Prediction{mean(i), variance(i), gp_.noiseVariance()};
    c.cost = std::clamp(mean(i), kMinPlanningCost, options_.cost_max);  // Eq. 15 at ta(T)
  }
  predicted_gp_version_ = gp_version_;
  predicted_classes_version_ = classes_version_;
  planning_dirty_ = true;
}

void GaitCostModel::computeInformationGain() {
  refreshPredictions();
  for (auto& c : classes_) {
    c.interior_cells = 0;
    c.measured_cells = 0;
    c.pruned = false;
  }
  const IntLayer& T = terrain_.learning();
  for (Eigen::Index i = 0; i < T.size(); ++i) {
    const int ci = classIndex(T.data()[i]);
    if (ci < 0) continue;
    ClassState& c = classes_[static_cast<std::size_t>(ci)];
    ++c.interior_cells;
    const int linear = static_cast<int>(i);
    if (store_.has(linear) && has_descriptors_ && descriptors_.described(linear))
      ++c.measured_cells;
  }
  // Eq. 24: the largest prototype variance among classes with more than m_T measured cells.
  double var_gt = -1.0;
  for (const auto& c : classes_)
    if (c.interior_cells > 0 && c.measured_cells > options_.min_class_size)
      var_gt = std::max(var_gt, c.prediction.variance);
  const double tiny = 1e-300;
  for (auto& c : classes_) {
    if (c.interior_cells == 0) {
      c.information_gain = 0.0;  // not represented on the eroded grid
    } else if (!learned_ || var_gt < 0.0) {
      c.information_gain = kInf;  // H_GT = −∞: nothing is certain yet
    } else {
      // Eq. 23 with H monotone in σ²: H(σ²_T) − H(σ²_GT) = ½ ln(σ²_T / σ²_GT).
      c.information_gain = std::max(
          0.5 * std::log(std::max(c.prediction.variance, tiny) / std::max(var_gt, tiny)), 0.0);
    }
  }
  goals_.clear();
}

const std::vector<CostGoal>& GaitCostModel::identifyGoals(const Layer* site_mask) {
  goals_.clear();
  if (site_mask && (site_mask->rows() != geometry_.width || site_mask->cols() != geometry_.height))
    throw InvalidInput("cost model '" + name_ + "': site mask size differs from the grid");
  if (classes_.empty()) return goals_;
  const IntLayer& T = terrain_.learning();
  const double d = geometry_.resolution;
  const double dS = options_.lattice_size;
  const double r = std::sqrt(2.0) / 2.0 * dS;
  const double r2 = r * r;
  const int nx = static_cast<int>(std::ceil(geometry_.sizeX() / dS - 1e-9));
  const int ny = static_cast<int>(std::ceil(geometry_.sizeY() / dS - 1e-9));
  std::vector<std::vector<CellIndex>> sites(classes_.size());
  std::vector<std::set<int>> taken(classes_.size());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const Position2 p = geometry_.origin + Position2((i + 0.5) * dS, (j + 0.5) * dS);
      const int x0 =
          std::max(0, static_cast<int>(std::floor((p.x() - r - geometry_.origin.x()) / d)));
      const int x1 = std::min(geometry_.width - 1,
                              static_cast<int>(std::floor((p.x() + r - geometry_.origin.x()) / d)));
      const int y0 =
          std::max(0, static_cast<int>(std::floor((p.y() - r - geometry_.origin.y()) / d)));
      const int y1 = std::min(geometry_.height - 1,
                              static_cast<int>(std::floor((p.y() + r - geometry_.origin.y()) / d)));
      int best = -1, best_class = -1;
      double best_d2 = r2;  // strictly closer than √2/2·d_S
      for (int iy = y0; iy <= y1; ++iy)
        for (int ix = x0; ix <= x1; ++ix) {
          const double d2 = (geometry_.center(ix, iy) - p).squaredNorm();
          if (d2 >= best_d2) continue;
          const int ci = classIndex(T(ix, iy));
          if (ci < 0 || !(classes_[static_cast<std::size_t>(ci)].information_gain > 0.0)) continue;
          const int linear = geometry_.linear(ix, iy);
          if (store_.has(linear)) continue;  // c(ν') = ∅ only
          if (site_mask) {
            const float m = (*site_mask)(ix, iy);
            if (!(m > 0.5f)) continue;
          }
          best = linear;
          best_class = ci;
          best_d2 = d2;
        }
      if (best >= 0 && taken[static_cast<std::size_t>(best_class)].insert(best).second)
        sites[static_cast<std::size_t>(best_class)].push_back(geometry_.fromLinear(best));
    }
  for (std::size_t c = 0; c < classes_.size(); ++c) {
    ClassState& s = classes_[c];
    if (!(s.information_gain > 0.0)) continue;
    if (sites[c].empty()) {
      // Algorithm 9 line 9: a class with gain and no site left is too small to learn.
      s.pruned = true;
      s.information_gain = 0.0;
      continue;
    }
    goals_.push_back(CostGoal{s.terrain.id, s.information_gain, std::move(sites[c])});
  }
  return goals_;
}

const Layer& GaitCostModel::planningCost() {
  refreshPredictions();
  if (!planning_dirty_) return planning_cost_;
  std::map<int, double> cost;
  for (const auto& c : classes_) cost[c.terrain.id] = c.cost;
  terrain_.dilate(cost);  // Algorithm 10 line 2
  fillPlanningLayer();
  planning_dirty_ = false;
  return planning_cost_;
}

void GaitCostModel::fillPlanningLayer() {
  const IntLayer& P = terrain_.planning();
  const IntLayer& described = terrain_.describedMask();
  planning_cost_ = geometry_.makeLayer();
  for (Eigen::Index i = 0; i < P.size(); ++i) {
    const int linear = static_cast<int>(i);
    const bool is_described =
        described.data()[i] != 0 || (has_descriptors_ && descriptors_.described(linear));
    const int ci = classIndex(P.data()[i]);
    if (ci >= 0)
      planning_cost_.data()[i] = static_cast<float>(classes_[static_cast<std::size_t>(ci)].cost);
    else if (is_described)
      planning_cost_.data()[i] = static_cast<float>(options_.cost_max);  // Eq. 18, T̂ = ∅
    else
      planning_cost_.data()[i] = kNaN;
  }
}

void GaitCostModel::update(const DescriptorTable& descriptors, Rng& rng, const Layer* site_mask) {
  learn(descriptors);
  cluster(descriptors, rng);
  computeInformationGain();
  identifyGoals(site_mask);
  planningCost();
}

PredictionLayers GaitCostModel::predictCells() const {
  PredictionLayers out{geometry_.makeLayer(), geometry_.makeLayer(), geometry_.makeLayer()};
  if (!has_descriptors_ || descriptors_.empty()) return out;
  // Predict once per distinct descriptor.
  const int dim = options_.descriptor_size;
  std::unordered_map<std::vector<float>, int, VectorHash> unique;
  std::vector<int> column_of_cell(descriptors_.size());
  std::vector<int> first_cell;
  std::vector<float> d(static_cast<std::size_t>(dim));
  for (std::size_t j = 0; j < descriptors_.size(); ++j) {
    for (int b = 0; b < dim; ++b)
      d[static_cast<std::size_t>(b)] = descriptors_.values()(b, static_cast<Eigen::Index>(j));
    const auto [it, inserted] = unique.emplace(d, static_cast<int>(first_cell.size()));
    if (inserted) first_cell.push_back(static_cast<int>(j));
    column_of_cell[j] = it->second;
  }
  Eigen::MatrixXd U(dim, static_cast<Eigen::Index>(first_cell.size()));
  for (std::size_t u = 0; u < first_cell.size(); ++u)
    U.col(static_cast<Eigen::Index>(u)) = descriptors_.descriptor(first_cell[u]);
  Eigen::VectorXd mean, variance;
  if (learned_) {
    gp_.predict(U, mean, &variance);
  } else {
    mean = Eigen::VectorXd::Constant(U.cols(), options_.gp.prior_mean);
    variance = Eigen::VectorXd::Constant(U.cols(), options_.gp.output_variance);
  }
  for (std::size_t j = 0; j < descriptors_.size(); ++j) {
    const int cell = descriptors_.cells()[j];
    const auto u = static_cast<Eigen::Index>(column_of_cell[j]);
    out.mean.data()[cell] = static_cast<float>(mean(u));
    out.variance.data()[cell] = static_cast<float>(variance(u));
    out.entropy.data()[cell] = static_cast<float>(Prediction{0.0, variance(u), 0.0}.entropy());
  }
  return out;
}

Layer GaitCostModel::informationGainLayer() const {
  Layer out = geometry_.makeLayer();
  const IntLayer& T = terrain_.learning();
  const IntLayer& described = terrain_.describedMask();
  for (Eigen::Index i = 0; i < out.size(); ++i) {
    const int linear = static_cast<int>(i);
    const int ci = classIndex(T.data()[i]);
    if (ci >= 0)
      out.data()[i] = static_cast<float>(classes_[static_cast<std::size_t>(ci)].information_gain);
    else if (described.data()[i] != 0 || (has_descriptors_ && descriptors_.described(linear)))
      out.data()[i] = 0.0f;
  }
  return out;
}

}  // namespace travex::learning
