#include <gtest/gtest.h>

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
  const std::vector<TerrainClass> classes = igng.classes();
  ASSERT_EQ(classes.size(), 3u);
  for (int bin : {0, 4, 8}) {
    double best = 1e9;
    for (const auto& c : classes) best = std::min(best, (c.prototype - expectedMean(bin)).norm());
    EXPECT_LT(best, 0.05) << "no class near bin " << bin;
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

TEST(Igng, StateRoundTripAndValidation) {
  const DescriptorTable table = threeTerrains(8);
  Igng igng;
  travex::Rng rng = travex::makeRng(1, "igng");
  igng.adaptBatch(table, rng);
  const Igng copy =
      Igng::fromState(kDescriptorSize, igng.options(), igng.neurons(), igng.edges(), igng.nextId());
  EXPECT_EQ(copy.classes().size(), igng.classes().size());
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
