#pragma once
// Incremental growing neural gas (Prudent & Ennaji 2005) clustering terrain descriptors into
// terrain classes (paper Section 4.3.3, Algorithm 7; method-notes §4).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "travex/core/Random.hpp"
#include "travex/learning/DescriptorTable.hpp"

namespace travex {
class Parameters;
}

namespace travex::learning {

/// Options of Igng (Table 3).
struct IgngOptions {
  double sigma = 0.8;          ///< σ^IGNG = 2 l, the insertion (vigilance) distance
  double eps_winner = 1e-3;    ///< ε₁ (igng_eps_winner)
  double eps_neighbor = 1e-5;  ///< ε_nb (igng_eps_neighbor)
  int age_mature = 100;        ///< a_mature (igng_age_mature)
  int age_max = 50;            ///< a_max (igng_age_max)
  int batch = 5000;            ///< n_IGNG (igng_batch)
  /// igng_* parameters and σ = 2 · gp_length_scale.
  static IgngOptions fromParameters(const Parameters& p);
};

/// A terrain class T: a prototype ta(T) in descriptor space.
struct TerrainClass {
  int id = -1;                ///< stable id: the id of the class's leading neuron
  Eigen::VectorXd prototype;  ///< ta(T)
  std::vector<int> neurons;   ///< ids of the mature neurons merged into the class
};

/// The IGNG network: neurons (prototype, age, embryo/mature) and aged edges; persistent between
/// adaptation batches.
///
/// adapt() is method-notes §4's step: nearest neuron s₁ over all neurons, a new embryo when
/// ‖x − w_s₁‖ > σ, a new embryo linked to s₁ when the second nearest is farther than σ, otherwise
/// edge ageing, winner/neighbour warps, edge refresh, old-edge and isolated-mature-neuron removal
/// and neighbour ageing with maturation. Embryos are never removed for isolation (that would undo
/// step 1). O(neurons · dimension + edges) per step; deterministic (ties go to the older neuron).
///
/// classes(): each mature neuron is a class prototype, except that mature neurons within σ of a
/// stronger one are merged into its class (docs/decisions/learning.md): IGNG always grows a second
/// neuron inside every cluster (step 2), so without the merge every terrain would be two classes,
/// and classes closer than σ = 2l are not separable by the GP anyway (Section 4.3.3).
class Igng {
 public:
  using Options = IgngOptions;

  struct Neuron {
    int id = 0;
    Eigen::VectorXd weight;  ///< prototype in descriptor space
    int age = 0;
    bool mature = false;
    std::int64_t wins = 0;  ///< times this neuron was the winner s₁ (class-merge priority)
  };
  struct Edge {
    int a = 0, b = 0;  ///< neuron ids, a < b
    int age = 0;
  };

  /// @throws InvalidConfig for a non-positive dimension or σ, or negative rates or ages.
  explicit Igng(int dimension = kDescriptorSize, Options options = Options());

  /// One adaptation step with input x. @throws InvalidInput for a wrong-size or non-finite x.
  void adapt(const Eigen::Ref<const Eigen::VectorXd>& x);
  /// Algorithm 7 lines 2–6: adapts with a batch of min(n_IGNG, |A|) descriptors drawn without
  /// replacement (uniformIndex partial shuffle) from all described cells of `descriptors`.
  /// @throws InvalidInput when the descriptor dimension differs from the network's.
  void adaptBatch(const DescriptorTable& descriptors, Rng& rng);

  /// The terrain classes: mature neurons, merged within σ (see the class comment), sorted by id.
  [[nodiscard]] std::vector<TerrainClass> classes() const;

  [[nodiscard]] const std::vector<Neuron>& neurons() const { return neurons_; }
  [[nodiscard]] const std::vector<Edge>& edges() const { return edges_; }
  [[nodiscard]] int dimension() const { return dimension_; }
  [[nodiscard]] const Options& options() const { return options_; }
  [[nodiscard]] int nextId() const { return next_id_; }
  [[nodiscard]] std::size_t matureCount() const;

  /// Restores a saved network. @throws InvalidInput for inconsistent state (wrong weight sizes,
  /// non-finite weights, duplicate ids, edges between unknown neurons, ids ≥ next_id).
  static Igng fromState(int dimension, Options options, std::vector<Neuron> neurons,
                        std::vector<Edge> edges, int next_id);

 private:
  int addNeuron(const Eigen::Ref<const Eigen::VectorXd>& x);  ///< returns index
  int indexOfId(int id) const;
  Edge* findEdge(int a, int b);

  int dimension_;
  Options options_;
  std::vector<Neuron> neurons_;
  std::vector<Edge> edges_;
  int next_id_ = 0;
};

}  // namespace travex::learning
