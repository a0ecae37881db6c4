#include "travex/learning/Igng.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::learning {

IgngOptions IgngOptions::fromParameters(const Parameters& p) {
  IgngOptions o;
  o.sigma = 2.0 * p.get("gp_length_scale");  // σ^IGNG = 2 l (Section 4.3.3)
  o.eps_winner = p.get("igng_eps_winner");
  o.eps_neighbor = p.get("igng_eps_neighbor");
  o.age_mature = p.getInt("igng_age_mature");
  o.age_max = p.getInt("igng_age_max");
  o.batch = p.getInt("igng_batch");
  return o;
}

Igng::Igng(int dimension, Options options) : dimension_(dimension), options_(options) {
  if (dimension <= 0) throw InvalidConfig("Igng: dimension must be positive");
  if (!(options.sigma > 0.0))
    throw InvalidConfig("gp_length_scale: IGNG sigma = 2 l must be positive");
  if (options.eps_winner < 0.0 || options.eps_winner > 1.0)
    throw InvalidConfig("igng_eps_winner: must lie in [0, 1]");
  if (options.eps_neighbor < 0.0 || options.eps_neighbor > 1.0)
    throw InvalidConfig("igng_eps_neighbor: must lie in [0, 1]");
  if (options.age_mature < 0) throw InvalidConfig("igng_age_mature: must be non-negative");
  if (options.age_max < 0) throw InvalidConfig("igng_age_max: must be non-negative");
  if (options.batch < 1) throw InvalidConfig("igng_batch: must be positive");
}

int Igng::addNeuron(const Eigen::Ref<const Eigen::VectorXd>& x) {
  Neuron n;
  n.id = next_id_++;
  n.weight = x;
  neurons_.push_back(std::move(n));
  return static_cast<int>(neurons_.size()) - 1;
}

int Igng::indexOfId(int id) const {
  for (std::size_t i = 0; i < neurons_.size(); ++i)
    if (neurons_[i].id == id) return static_cast<int>(i);
  return -1;
}

Igng::Edge* Igng::findEdge(int a, int b) {
  if (a > b) std::swap(a, b);
  for (auto& e : edges_)
    if (e.a == a && e.b == b) return &e;
  return nullptr;
}

std::size_t Igng::matureCount() const {
  return static_cast<std::size_t>(
      std::count_if(neurons_.begin(), neurons_.end(), [](const Neuron& n) { return n.mature; }));
}

void Igng::adapt(const Eigen::Ref<const Eigen::VectorXd>& x) {
  if (x.size() != dimension_)
    throw InvalidInput("Igng: descriptor has " + std::to_string(x.size()) + " values, expected " +
                       std::to_string(dimension_));
  if (!x.allFinite()) throw InvalidInput("Igng: descriptor is not finite");
  // s₁, s₂: nearest and second-nearest neuron over all neurons (ties: the older neuron).
  int s1 = -1, s2 = -1;
  double d1 = std::numeric_limits<double>::infinity(), d2 = d1;
  for (std::size_t i = 0; i < neurons_.size(); ++i) {
    const double d = (neurons_[i].weight - x).squaredNorm();
    if (d < d1) {
      s2 = s1;
      d2 = d1;
      s1 = static_cast<int>(i);
      d1 = d;
    } else if (d < d2) {
      s2 = static_cast<int>(i);
      d2 = d;
    }
  }
  const double sigma2 = options_.sigma * options_.sigma;
  // Step 1: nothing close: a new embryo at x.
  if (s1 < 0 || d1 > sigma2) {
    addNeuron(x);
    return;
  }
  // Step 2: only one close neuron: a new embryo at x linked to s₁.
  if (s2 < 0 || d2 > sigma2) {
    const int s1_id = neurons_[static_cast<std::size_t>(s1)].id;
    const int n = addNeuron(x);
    const int n_id = neurons_[static_cast<std::size_t>(n)].id;
    edges_.push_back(Edge{std::min(s1_id, n_id), std::max(s1_id, n_id), 0});
    return;
  }
  // Step 3.
  Neuron& w1 = neurons_[static_cast<std::size_t>(s1)];
  const int id1 = w1.id;
  const int id2 = neurons_[static_cast<std::size_t>(s2)].id;
  ++w1.wins;
  // (a) age the edges of s₁; (b) warp s₁ and its topological neighbours.
  w1.weight += options_.eps_winner * (x - w1.weight);
  for (auto& e : edges_) {
    if (e.a != id1 && e.b != id1) continue;
    ++e.age;
    const int other = e.a == id1 ? e.b : e.a;
    Neuron& nb = neurons_[static_cast<std::size_t>(indexOfId(other))];
    nb.weight += options_.eps_neighbor * (x - nb.weight);
  }
  // (c) refresh (or create) the edge s₁–s₂.
  if (Edge* e = findEdge(id1, id2))
    e->age = 0;
  else
    edges_.push_back(Edge{std::min(id1, id2), std::max(id1, id2), 0});
  // (d) drop edges older than a_max.
  edges_.erase(std::remove_if(edges_.begin(), edges_.end(),
                              [&](const Edge& e) { return e.age > options_.age_max; }),
               edges_.end());
  // (e) drop mature neurons left without edges (embryos stay: step 1 creates them edgeless).
  std::set<int> linked;
  for (const auto& e : edges_) {
    linked.insert(e.a);
    linked.insert(e.b);
  }
  neurons_.erase(std::remove_if(neurons_.begin(), neurons_.end(),
                                [&](const Neuron& n) { return n.mature && !linked.count(n.id); }),
                 neurons_.end());
  // (f) age the neighbours of s₁; an embryo older than a_mature matures.
  for (const auto& e : edges_) {
    if (e.a != id1 && e.b != id1) continue;
    Neuron& nb = neurons_[static_cast<std::size_t>(indexOfId(e.a == id1 ? e.b : e.a))];
    ++nb.age;
    if (!nb.mature && nb.age > options_.age_mature) nb.mature = true;
  }
}

void Igng::adaptBatch(const DescriptorTable& descriptors, Rng& rng) {
  if (descriptors.dimension() != dimension_)
    throw InvalidInput("Igng: descriptors have " + std::to_string(descriptors.dimension()) +
                       " bins, expected " + std::to_string(dimension_));
  const std::size_t n = descriptors.size();
  if (n == 0) return;
  const std::size_t draw = std::min<std::size_t>(n, static_cast<std::size_t>(options_.batch));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  // Partial Fisher–Yates: the first `draw` entries are a uniform sample without replacement.
  for (std::size_t i = 0; i < draw; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(uniformIndex(rng, n - i));
    std::swap(order[i], order[j]);
  }
  Eigen::VectorXd x(dimension_);
  for (std::size_t i = 0; i < draw; ++i) {
    x = descriptors.values().col(order[i]).cast<double>();
    adapt(x);
  }
}

std::vector<TerrainClass> Igng::classes() const {
  std::vector<const Neuron*> mature;
  for (const auto& n : neurons_)
    if (n.mature) mature.push_back(&n);
  // Stronger neurons (more wins; then older) lead; a neuron within σ of a leader joins it.
  std::stable_sort(mature.begin(), mature.end(), [](const Neuron* a, const Neuron* b) {
    return a->wins != b->wins ? a->wins > b->wins : a->id < b->id;
  });
  std::vector<std::vector<const Neuron*>> groups;
  const double sigma2 = options_.sigma * options_.sigma;
  for (const Neuron* n : mature) {
    int best = -1;
    double best_d = sigma2;
    for (std::size_t g = 0; g < groups.size(); ++g) {
      const double d = (groups[g].front()->weight - n->weight).squaredNorm();
      if (d <= best_d) {
        best_d = d;
        best = static_cast<int>(g);
      }
    }
    if (best < 0)
      groups.push_back({n});
    else
      groups[static_cast<std::size_t>(best)].push_back(n);
  }
  std::vector<TerrainClass> out;
  for (const auto& g : groups) {
    TerrainClass c;
    c.id = g.front()->id;
    // Prototype: win-weighted mean of the members (a member that never won weighs like one win).
    c.prototype = Eigen::VectorXd::Zero(dimension_);
    double total = 0.0;
    for (const Neuron* n : g) {
      const double w = static_cast<double>(std::max<std::int64_t>(n->wins, 1));
      c.prototype += w * n->weight;
      total += w;
      c.neurons.push_back(n->id);
    }
    c.prototype /= total;
    std::sort(c.neurons.begin(), c.neurons.end());
    out.push_back(std::move(c));
  }
  std::sort(out.begin(), out.end(),
            [](const TerrainClass& a, const TerrainClass& b) { return a.id < b.id; });
  return out;
}

Igng Igng::fromState(int dimension, Options options, std::vector<Neuron> neurons,
                     std::vector<Edge> edges, int next_id) {
  Igng g(dimension, options);
  std::set<int> ids;
  for (const auto& n : neurons) {
    if (n.weight.size() != dimension || !n.weight.allFinite())
      throw InvalidInput("IGNG state: neuron " + std::to_string(n.id) + " has a bad weight");
    if (n.id < 0 || n.id >= next_id || !ids.insert(n.id).second)
      throw InvalidInput("IGNG state: bad or duplicate neuron id " + std::to_string(n.id));
  }
  for (auto& e : edges) {
    if (e.a > e.b) std::swap(e.a, e.b);
    if (!ids.count(e.a) || !ids.count(e.b) || e.a == e.b)
      throw InvalidInput("IGNG state: edge between unknown neurons");
  }
  g.neurons_ = std::move(neurons);
  g.edges_ = std::move(edges);
  g.next_id_ = next_id;
  return g;
}

}  // namespace travex::learning
