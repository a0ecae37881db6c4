#include <gtest/gtest.h>

#include <string>

#include "LearningTestHelpers.hpp"
#include "travex/core/Error.hpp"
#include "travex/learning/Igng.hpp"

using travex::GridGeometry;
using travex::Position2;
using travex::learning::DescriptorTable;
using travex::learning::Igng;
using travex::learning::kDescriptorSize;
using travex::learning::TerrainClass;
namespace lt = travex::learning::test;

namespace {

/// Three vertical stripes with noisy histograms around bins 0, 4 and 8 (pairwise distance √2).
DescriptorTable threeTerrains(std::uint64_t seed) {
  const GridGeometry g{0.05, Position2::Zero(), 90, 40};
  travex::Rng rng = travex::makeRng(seed, "descriptors");
  const auto bins = lt::makeDescriptorLayers(g, [&](int ix, int) {
    return lt::noisyHistogram(lt::pureBin(ix < 30 ? 0 : ix < 60 ? 4 : 8), 0.1, rng);
  });
  return DescriptorTable::fromLayers(g, bins);
}

Eigen::VectorXd expectedMean(int bin) {
  // E[(1 − a) e_bin + a u] with E[u] = 1/9.
  Eigen::VectorXd m = Eigen::VectorXd::Constant(kDescriptorSize, 0.1 / 9.0);
  m(bin) += 0.9;
  return m;
}

}  // namespace

TEST(Igng, ThreeSeparatedPrototypesGiveThreeMatureClassesNearThem) {
  const DescriptorTable table = threeTerrains(1);
  Igng igng(kDescriptorSize, Igng::Options());  // Table 3: σ = 2·0.4
  travex::Rng rng = travex::makeRng(5, "igng");
  igng.adaptBatch(table, rng);
  igng.adaptBatch(table, rng);
  ASSERT_EQ(igng.classes().size(), 3u);
  // Six batches of 3600 draws: each terrain's neurons win a few thousand times, so the weight of
  // the first sample in a winner, (1 − ε₁)^wins, is down to a few per cent, and what is left is
  // the moving average's noise, √(ε₁/2)·0.03, and the sample mean's, 0.03/√1200 (0.03 = rms
  // distance of a descriptor to its terrain's mean, a·√(8/90) with a = 0.1). A prototype frozen
  // at its first sample lies within 0.004 of the mean with probability P(χ²₈ < 0.15) ≈ 1e-6.
  for (int k = 0; k < 4; ++k) igng.adaptBatch(table, rng);
  const std::vector<TerrainClass> classes = igng.classes();
  ASSERT_EQ(classes.size(), 3u);
  for (int bin : {0, 4, 8}) {
    double best = 1e9;
    for (const auto& c : classes) best = std::min(best, (c.prototype - expectedMean(bin)).norm());
    EXPECT_LT(best, 0.004) << "no class near bin " << bin;
  }
  // Every class is made of mature neurons.
  for (const auto& c : classes)
    for (int id : c.neurons) {
      bool mature = false;
      for (const auto& n : igng.neurons())
        if (n.id == id) mature = n.mature;
      EXPECT_TRUE(mature);
    }
}

TEST(Igng, ClosePrototypesMergeWithSigmaTwiceTheLengthScale) {
  // Two terrains 0.28 apart in descriptor space: closer than σ = 2l = 0.8 → one class;
  // with l = 0.1 (σ = 0.2) they are two.
  const GridGeometry g{0.05, Position2::Zero(), 60, 40};
  Eigen::VectorXf a = lt::pureBin(0), b = lt::pureBin(0);
  b(0) = 0.8f;
  b(1) = 0.2f;
  travex::Rng noise = travex::makeRng(2, "descriptors");
  const auto bins = lt::makeDescriptorLayers(
      g, [&](int ix, int) { return lt::noisyHistogram(ix < 30 ? a : b, 0.02, noise); });
  const DescriptorTable table = DescriptorTable::fromLayers(g, bins);
  for (double l : {0.4, 0.1}) {
    Igng::Options o;
    o.sigma = 2.0 * l;
    Igng igng(kDescriptorSize, o);
    travex::Rng rng = travex::makeRng(3, "igng");
    for (int k = 0; k < 3; ++k) igng.adaptBatch(table, rng);
    EXPECT_EQ(igng.classes().size(), l == 0.4 ? 1u : 2u) << "l = " << l;
  }
}

TEST(Igng, SameSeedGivesTheSameClasses) {
  const DescriptorTable table = threeTerrains(4);
  auto run = [&](std::uint64_t seed) {
    Igng igng;
    travex::Rng rng = travex::makeRng(seed, "igng");
    igng.adaptBatch(table, rng);
    return igng;
  };
  const Igng a = run(9), b = run(9), c = run(10);
  ASSERT_EQ(a.neurons().size(), b.neurons().size());
  for (std::size_t i = 0; i < a.neurons().size(); ++i) {
    EXPECT_EQ(a.neurons()[i].id, b.neurons()[i].id);
    EXPECT_EQ(a.neurons()[i].weight, b.neurons()[i].weight);  // bitwise
    EXPECT_EQ(a.neurons()[i].age, b.neurons()[i].age);
  }
  const auto ca = a.classes(), cb = b.classes();
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) EXPECT_EQ(ca[i].prototype, cb[i].prototype);
  // Another seed draws another batch: the network differs in its details.
  bool differs = a.neurons().size() != c.neurons().size();
  for (std::size_t i = 0; !differs && i < a.neurons().size(); ++i)
    differs = a.neurons()[i].weight != c.neurons()[i].weight;
  EXPECT_TRUE(differs);
}

TEST(Igng, NetworkPersistsBetweenBatches) {
  const DescriptorTable table = threeTerrains(6);
  Igng igng;
  travex::Rng rng = travex::makeRng(1, "igng");
  igng.adaptBatch(table, rng);
  const auto first = igng.classes();
  igng.adaptBatch(table, rng);
  const auto second = igng.classes();
  ASSERT_EQ(first.size(), second.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(first[i].id, second[i].id);                                // stable ids
    EXPECT_LT((first[i].prototype - second[i].prototype).norm(), 0.02);  // slow warps (ε₁ = 1e-3)
  }
}

TEST(Igng, StepsFollowTheInsertionRules) {
  Igng::Options o;
  o.sigma = 0.5;
  o.age_mature = 2;
  Igng igng(2, o);
  igng.adapt(Eigen::Vector2d(0, 0));  // step 1: embryo
  ASSERT_EQ(igng.neurons().size(), 1u);
  EXPECT_TRUE(igng.edges().empty());
  igng.adapt(Eigen::Vector2d(0.1, 0));  // step 2: embryo linked to s₁
  ASSERT_EQ(igng.neurons().size(), 2u);
  ASSERT_EQ(igng.edges().size(), 1u);
  igng.adapt(Eigen::Vector2d(3, 3));  // far: a new edgeless embryo
  EXPECT_EQ(igng.neurons().size(), 3u);
  EXPECT_EQ(igng.edges().size(), 1u);
  for (int k = 0; k < 3; ++k) igng.adapt(Eigen::Vector2d(0.02, 0));  // step 3: adapt, age
  EXPECT_EQ(igng.neurons().size(), 3u);
  EXPECT_TRUE(igng.neurons()[1].mature);  // neighbour of the winner aged past a_mature = 2
  EXPECT_FALSE(igng.neurons()[2].mature);
  EXPECT_NEAR(igng.neurons()[0].weight.x(), 0.02 * (1 - std::pow(1 - 1e-3, 3)), 1e-12);
  EXPECT_THROW(igng.adapt(Eigen::Vector3d(0, 0, 0)), travex::InvalidInput);
}

TEST(Igng, OldEdgesAndIsolatedMatureNeuronsAreDeletedButEdgelessEmbryosStay) {
  // method-notes §4 by hand, σ = 0.5, a_max = 2, ε₁ = 1e-3, ε_nb = 1e-5:
  //   (0, 0)     step 1: embryo 0.
  //   (0.1, 0)   step 2: s₁ = 0, no s₂ within σ: embryo 1, edge 0–1 (age 0).
  //   (−0.45, 0) step 2: s₁ = 0 (0.45), s₂ = 1 (0.55 > σ): embryo 2, edge 0–2 (age 0).
  //   (0.03, 0) ×3, step 3 with s₁ = 0, s₂ = 1: (a) ages edges 0–1 and 0–2, (b) warps 0 by ε₁ and
  //   its neighbours 1, 2 by ε_nb, (c) resets 0–1, (d) deletes 0–2 once its age reaches 3 > a_max,
  //   (e) deletes neuron 2 if it is mature and so isolated, (f) ages neighbours 1 (and 2).
  // Neurons 1 and 2 are aged by (f) in every step-3 round: ages 1, 2, 3, so with a_mature = 1 they
  // mature in the second round (age 2 > 1) and neuron 2 is isolated and mature after the third.
  const double eps1 = 1e-3, eps_nb = 1e-5;
  for (int a_mature : {1, 100}) {
    SCOPED_TRACE("a_mature = " + std::to_string(a_mature));
    Igng::Options o;
    o.sigma = 0.5;
    o.age_max = 2;
    o.age_mature = a_mature;
    o.eps_winner = eps1;
    o.eps_neighbor = eps_nb;
    Igng igng(2, o);
    igng.adapt(Eigen::Vector2d(0, 0));
    igng.adapt(Eigen::Vector2d(0.1, 0));
    igng.adapt(Eigen::Vector2d(-0.45, 0));
    ASSERT_EQ(igng.neurons().size(), 3u);
    ASSERT_EQ(igng.edges().size(), 2u);
    const Eigen::Vector2d x(0.03, 0);
    double w0 = 0.0, w1 = 0.1, w2 = -0.45;  // x-coordinates by hand
    const auto edgeAge = [&](int a, int b) {
      for (const auto& e : igng.edges())
        if (e.a == a && e.b == b) return e.age;
      return -1;
    };
    for (int round = 1; round <= 3; ++round) {
      igng.adapt(x);
      w0 += eps1 * (x.x() - w0);
      w1 += eps_nb * (x.x() - w1);
      w2 += eps_nb * (x.x() - w2);
      ASSERT_GE(igng.neurons().size(), 2u);
      EXPECT_NEAR(igng.neurons()[0].weight.x(), w0, 1e-15);
      EXPECT_NEAR(igng.neurons()[1].weight.x(), w1, 1e-15) << "round " << round;
      EXPECT_EQ(igng.neurons()[0].weight.y(), 0.0);
      EXPECT_EQ(igng.neurons()[1].weight.y(), 0.0);
      EXPECT_EQ(edgeAge(0, 1), 0);              // (c)
      EXPECT_EQ(igng.neurons()[1].age, round);  // (f)
      EXPECT_EQ(igng.neurons()[1].mature, round > a_mature);
      EXPECT_EQ(igng.neurons()[0].age, 0);  // never a neighbour of a winner
      EXPECT_FALSE(igng.neurons()[0].mature);
      if (round < 3) {
        EXPECT_EQ(edgeAge(0, 2), round);  // (a); not older than a_max yet
        ASSERT_EQ(igng.neurons().size(), 3u);
        EXPECT_NEAR(igng.neurons()[2].weight.x(), w2, 1e-15);
      }
    }
    // (d): edge 0–2 reached age 3 > a_max and is gone.
    ASSERT_EQ(igng.edges().size(), 1u);
    EXPECT_EQ(igng.edges()[0].a, 0);
    EXPECT_EQ(igng.edges()[0].b, 1);
    if (a_mature == 1) {
      // (e): neuron 2 matured and lost its only edge: deleted.
      ASSERT_EQ(igng.neurons().size(), 2u);
      EXPECT_EQ(igng.neurons()[0].id, 0);
      EXPECT_EQ(igng.neurons()[1].id, 1);
    } else {
      // An isolated embryo stays (method-notes §4 (e)).
      ASSERT_EQ(igng.neurons().size(), 3u);
      EXPECT_EQ(igng.neurons()[2].id, 2);
      EXPECT_FALSE(igng.neurons()[2].mature);
      EXPECT_EQ(igng.neurons()[2].age, 2);  // aged by (f) in rounds 1 and 2 only
      // Warped by (b) in all three rounds: in the third, (b) comes before (d) deletes 0–2.
      EXPECT_NEAR(igng.neurons()[2].weight.x(), w2, 1e-15);
    }
    EXPECT_EQ(igng.nextId(), 3);
  }
  // The first-round neighbour position, written out: 0.1 + ε_nb (0.03 − 0.1) = 0.0999993.
  Igng::Options o;
  o.sigma = 0.5;
  Igng igng(2, o);
  for (const Eigen::Vector2d& x : {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0),
                                   Eigen::Vector2d(-0.45, 0), Eigen::Vector2d(0.03, 0)})
    igng.adapt(x);
  EXPECT_NEAR(igng.neurons()[1].weight.x(), 0.0999993, 1e-15);
  EXPECT_NEAR(igng.neurons()[0].weight.x(), 0.00003, 1e-15);
}

namespace {

void expectSameNetwork(const Igng& a, const Igng& b) {
  ASSERT_EQ(a.neurons().size(), b.neurons().size());
  for (std::size_t i = 0; i < a.neurons().size(); ++i) {
    const auto &na = a.neurons()[i], &nb = b.neurons()[i];
    EXPECT_EQ(na.id, nb.id);
    EXPECT_EQ(na.weight, nb.weight);  // bitwise
    EXPECT_EQ(na.age, nb.age);
    EXPECT_EQ(na.mature, nb.mature);
    EXPECT_EQ(na.wins, nb.wins);
  }
  ASSERT_EQ(a.edges().size(), b.edges().size());
  for (std::size_t i = 0; i < a.edges().size(); ++i) {
    EXPECT_EQ(a.edges()[i].a, b.edges()[i].a);
    EXPECT_EQ(a.edges()[i].b, b.edges()[i].b);
    EXPECT_EQ(a.edges()[i].age, b.edges()[i].age);
  }
  EXPECT_EQ(a.nextId(), b.nextId());
  const auto ca = a.classes(), cb = b.classes();
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].id, cb[i].id);
    EXPECT_EQ(ca[i].prototype, cb[i].prototype);
    EXPECT_EQ(ca[i].neurons, cb[i].neurons);
  }
}

}  // namespace

TEST(Igng, StateRoundTripAndValidation) {
  const DescriptorTable table = threeTerrains(8);
  Igng igng;
  travex::Rng rng = travex::makeRng(1, "igng");
  igng.adaptBatch(table, rng);
  Igng copy =
      Igng::fromState(kDescriptorSize, igng.options(), igng.neurons(), igng.edges(), igng.nextId());
  ASSERT_FALSE(igng.edges().empty());
  ASSERT_GT(igng.matureCount(), 0u);
  expectSameNetwork(copy, igng);
  // Restored, it keeps adapting exactly like the original.
  travex::Rng r1 = travex::makeRng(2, "more"), r2 = travex::makeRng(2, "more");
  igng.adaptBatch(table, r1);
  copy.adaptBatch(table, r2);
  expectSameNetwork(copy, igng);

  // A batch leaves every edge at age 0 (each cluster's two neurons refresh their edge), so also
  // round-trip the small network of the test above after two step-3 rounds: edge 0–2 at age 2 =
  // a_max, neurons aged 0, 2, 2, the last two mature. One more round deletes 0–2 and neuron 2 in
  // both, which needs the ages, maturity and edge list restored exactly.
  {
    Igng::Options o;
    o.sigma = 0.5;
    o.age_max = 2;
    o.age_mature = 1;
    Igng small(2, o);
    for (const Eigen::Vector2d& x :
         {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0), Eigen::Vector2d(-0.45, 0),
          Eigen::Vector2d(0.03, 0), Eigen::Vector2d(0.03, 0)})
      small.adapt(x);
    ASSERT_EQ(small.edges().size(), 2u);
    Igng small_copy = Igng::fromState(2, o, small.neurons(), small.edges(), small.nextId());
    expectSameNetwork(small_copy, small);
    small.adapt(Eigen::Vector2d(0.03, 0));
    small_copy.adapt(Eigen::Vector2d(0.03, 0));
    EXPECT_EQ(small.neurons().size(), 2u);
    expectSameNetwork(small_copy, small);
  }
  auto neurons = igng.neurons();
  neurons[0].weight = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(
      Igng::fromState(kDescriptorSize, igng.options(), neurons, igng.edges(), igng.nextId()),
      travex::InvalidInput);
  auto edges = igng.edges();
  edges.push_back(Igng::Edge{0, 99999, 0});
  EXPECT_THROW(
      Igng::fromState(kDescriptorSize, igng.options(), igng.neurons(), edges, igng.nextId()),
      travex::InvalidInput);
}
