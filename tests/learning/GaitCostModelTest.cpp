#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "LearningTestHelpers.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/learning/GaitCostModel.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::IntLayer;
using travex::Layer;
using travex::Position2;
using travex::learning::CostGoal;
using travex::learning::DescriptorTable;
using travex::learning::GaitCostModel;
using travex::learning::kNoClass;
namespace lt = travex::learning::test;

namespace {

GaitCostModel::Options paperOptions() {
  return GaitCostModel::Options::fromParameters(travex::Parameters(travex::Profile::Small));
}

/// The robot walks along row iy from ix0 to ix1 (inclusive), one measurement per cell.
int walkRow(GaitCostModel& m, int iy, int ix0, int ix1, double z) {
  int stored = 0;
  for (int ix = ix0; ix <= ix1; ++ix) stored += m.insertMeasurement(CellIndex(ix, iy), z) ? 1 : 0;
  return stored;
}

const travex::learning::ClassState* classAt(const GaitCostModel& m, int ix, int iy) {
  return m.findClass(m.assignedClasses()(ix, iy));
}

/// Every site is an interior cell of an informative class, unmeasured, and within √2/2·d_S of a
/// lattice point.
void expectValidSites(const GaitCostModel& m) {
  const GridGeometry& g = m.geometry();
  const double dS = m.options().lattice_size;
  for (const CostGoal& goal : m.goals()) {
    EXPECT_GT(goal.information_gain, 0.0);
    EXPECT_FALSE(goal.sites.empty());
    for (const CellIndex& s : goal.sites) {
      EXPECT_EQ(m.learningClasses()(s.x(), s.y()), goal.class_id);
      EXPECT_FALSE(m.store().has(s));
      const Position2 c = g.center(s) - g.origin;
      const Position2 lattice((std::floor(c.x() / dS) + 0.5) * dS,
                              (std::floor(c.y() / dS) + 0.5) * dS);
      EXPECT_LT((c - lattice).norm(), std::sqrt(2.0) / 2.0 * dS + 1e-12);
    }
  }
}

}  // namespace

TEST(GaitCostModel, TwoTerrainLearningScenario) {
  const DescriptorTable table = lt::twoTerrainTable();
  GaitCostModel fast(table.geometry(), paperOptions(), "fast");
  travex::Rng rng = travex::makeRng(1, "learning/fast");
  const double z_gray = lt::transformedCost(1.0);    // pavement at full speed
  const double z_green = lt::transformedCost(0.03);  // turf with the fast gait: 18.6

  // 1. Nothing measured: no regressor, both classes informative, goals on both.
  fast.update(table, rng);
  EXPECT_FALSE(fast.learned());
  ASSERT_EQ(fast.classes().size(), 2u);
  const int gray = classAt(fast, 10, 10)->terrain.id;
  const int green = classAt(fast, 70, 10)->terrain.id;
  ASSERT_NE(gray, green);
  EXPECT_EQ(fast.goalCount(), 2u);
  for (const auto& c : fast.classes()) EXPECT_TRUE(std::isinf(c.information_gain));
  expectValidSites(fast);
  // Planning cost before learning: the prior (the flat baseline's ideal cost) on classed cells.
  EXPECT_NEAR(fast.planningCost()(10, 10), fast.options().gp.prior_mean, 1e-6);

  // 2. Sample the gray terrain only.
  for (int iy : {8, 20, 32, 44}) EXPECT_EQ(walkRow(fast, iy, 4, 34, z_gray), 31);
  fast.update(table, rng);
  ASSERT_TRUE(fast.learned());
  EXPECT_GE(fast.learningSetSize(), 25u);
  EXPECT_EQ(fast.findClass(gray)->information_gain, 0.0);
  EXPECT_GT(fast.findClass(green)->information_gain, 0.5);
  ASSERT_EQ(fast.goalCount(), 1u);
  EXPECT_EQ(fast.goals()[0].class_id, green);
  expectValidSites(fast);
  // Goals cover the green interior: one site per lattice point with an unmeasured green cell.
  EXPECT_GE(fast.goals()[0].sites.size(), 40u);
  for (const CellIndex& s : fast.goals()[0].sites) EXPECT_TRUE(lt::isGreen(s.x()));
  // The learned gray cost, the green one is still the prior.
  EXPECT_NEAR(fast.findClass(gray)->cost, z_gray, 0.01);
  // Novelty: a repeated gray measurement is no longer stored, an erroneous one is.
  const std::size_t stored = fast.measurementsStored();
  EXPECT_FALSE(fast.insertMeasurement(CellIndex(20, 54), z_gray));
  EXPECT_TRUE(fast.insertMeasurement(CellIndex(20, 55), z_gray + 3.0));
  EXPECT_EQ(fast.measurementsStored(), stored + 1);

  // 3. Sample the green terrain: every class certain, no goals left.
  for (int iy : {8, 20, 32, 44}) walkRow(fast, iy, 45, 75, z_green);
  fast.update(table, rng);
  for (const auto& c : fast.classes()) EXPECT_EQ(c.information_gain, 0.0) << c.terrain.id;
  EXPECT_EQ(fast.goalCount(), 0u);
  // The learned costs order the terrains: turf costs the fast gait ~18.6 times more.
  EXPECT_NEAR(fast.findClass(green)->cost, z_green, 0.05);
  EXPECT_LT(fast.findClass(gray)->cost, fast.findClass(green)->cost);
  const Layer& cost = fast.planningCost();
  // (The gray cost includes the nine cells of the erroneous measurement above: +0.07.)
  EXPECT_NEAR(cost(5, 30), z_gray, 0.1);
  EXPECT_NEAR(cost(75, 30), z_green, 0.05);
  // Undescribed cells would be NaN; every cell here is described and classed after dilation.
  EXPECT_FALSE(cost.isNaN().any());

  // Figure layers.
  const auto pred = fast.predictCells();
  EXPECT_NEAR(pred.mean(5, 5), z_gray, 0.1);
  EXPECT_NEAR(pred.mean(75, 5), z_green, 0.05);
  EXPECT_LT(pred.variance(5, 5), 0.01);
  const Layer gain = fast.informationGainLayer();
  EXPECT_EQ(gain(5, 30), 0.0f);
  EXPECT_TRUE(std::isnan(fast.measuredCost()(60, 2)));
  EXPECT_NEAR(fast.measuredCost()(60, 8), z_green, 1e-5);
}

TEST(GaitCostModel, ClassifyCostsCellsMappedSinceTheLastRoundWithoutLearning) {
  // The map first holds only rows 0–29 of the two terrains; the robot learns both costs there.
  const DescriptorTable full = lt::twoTerrainTable();
  const GridGeometry g = full.geometry();
  const auto half = [&](int ix, int iy) -> Eigen::VectorXf {
    if (iy >= 30) return Eigen::VectorXf();
    return full.descriptor(full.columnOf(g.linear(ix, iy))).cast<float>();
  };
  const DescriptorTable first = DescriptorTable::fromLayers(g, lt::makeDescriptorLayers(g, half));
  GaitCostModel fast(g, paperOptions(), "fast");
  travex::Rng rng = travex::makeRng(1, "learning/fast");
  const double z_gray = lt::transformedCost(1.0), z_green = lt::transformedCost(0.03);

  // Without classes, classify changes nothing.
  fast.classify(full);
  EXPECT_TRUE(fast.classes().empty());
  EXPECT_TRUE(fast.planningCost().isNaN().all());

  for (int iy : {8, 20}) {
    walkRow(fast, iy, 4, 34, z_gray);
    walkRow(fast, iy, 45, 75, z_green);
  }
  fast.update(first, rng);
  ASSERT_TRUE(fast.learned());
  ASSERT_EQ(fast.classes().size(), 2u);
  // The rows mapped after this round are undescribed for the model: NaN (c_max to a planner).
  EXPECT_TRUE(std::isnan(fast.planningCost()(10, 50)));
  EXPECT_TRUE(std::isnan(fast.planningCost()(70, 50)));
  const auto classes_before = fast.classes();
  const auto goals_before = fast.goals();
  const std::size_t set_before = fast.learningSetSize();

  fast.classify(full);
  // The new cells take their nearest class's cost (Eq. 17, Algorithm 10) ...
  const Layer& cost = fast.planningCost();
  EXPECT_NEAR(cost(10, 50), fast.findClass(fast.assignedClasses()(10, 10))->cost, 1e-6);
  EXPECT_NEAR(cost(10, 50), z_gray, 0.1);
  EXPECT_NEAR(cost(70, 50), z_green, 0.1);
  EXPECT_FALSE(cost.isNaN().any());
  EXPECT_EQ(fast.assignedClasses()(10, 50), fast.assignedClasses()(10, 10));
  EXPECT_EQ(fast.assignedClasses()(70, 50), fast.assignedClasses()(70, 10));
  // ... and nothing is learned: the same classes, costs, goals and learning set.
  ASSERT_EQ(fast.classes().size(), classes_before.size());
  for (std::size_t i = 0; i < classes_before.size(); ++i) {
    EXPECT_EQ(fast.classes()[i].terrain.id, classes_before[i].terrain.id);
    EXPECT_EQ(fast.classes()[i].cost, classes_before[i].cost);
  }
  ASSERT_EQ(fast.goals().size(), goals_before.size());
  for (std::size_t i = 0; i < goals_before.size(); ++i)
    EXPECT_EQ(fast.goals()[i].sites.size(), goals_before[i].sites.size());
  EXPECT_EQ(fast.learningSetSize(), set_before);

  // A table of another grid is refused.
  const GridGeometry other{0.05, Position2(0.0, 0.0), 10, 10};
  EXPECT_THROW(
      fast.classify(DescriptorTable::fromLayers(
          other, lt::makeDescriptorLayers(other, [](int, int) { return lt::pureBin(0); }))),
      travex::InvalidInput);
}

TEST(GaitCostModel, SiteMaskRestrictsGoals) {
  const DescriptorTable table = lt::twoTerrainTable();
  GaitCostModel m(table.geometry(), paperOptions(), "fast");
  travex::Rng rng = travex::makeRng(2, "learning");
  m.learn(table);
  m.cluster(table, rng);
  m.computeInformationGain();
  Layer mask = table.geometry().makeLayer(0.0f);
  mask.block(0, 0, 80, 30).setConstant(1.0f);  // only the southern half is valid
  m.identifyGoals(&mask);
  ASSERT_EQ(m.goalCount(), 2u);
  for (const auto& g : m.goals())
    for (const CellIndex& s : g.sites) EXPECT_LT(s.y(), 30);
  // Nowhere valid: every informative class is pruned for this round.
  const Layer none = table.geometry().makeLayer(0.0f);
  m.identifyGoals(&none);
  EXPECT_EQ(m.goalCount(), 0u);
  for (const auto& c : m.classes()) EXPECT_TRUE(c.pruned);
}

TEST(GaitCostModel, SmallClassWithoutUnmeasuredCellsIsPruned) {
  // Gray with a 6 × 6 red patch: its eroded interior is 2 × 2 cells.
  const GridGeometry g = lt::twoTerrainGrid();
  auto patch = [](int ix, int iy) { return ix >= 20 && ix < 26 && iy >= 20 && iy < 26; };
  const DescriptorTable table = DescriptorTable::fromLayers(
      g, lt::makeDescriptorLayers(
             g, [&](int ix, int iy) { return patch(ix, iy) ? lt::pureBin(5) : lt::pureBin(0); }));
  GaitCostModel m(g, paperOptions(), "fast");
  travex::Rng rng = travex::makeRng(3, "learning");
  for (int iy : {8, 40, 50}) walkRow(m, iy, 4, 70, lt::transformedCost(1.0));
  for (int k = 0; k < 3; ++k)
    (void)m.insertMeasurement(CellIndex(23, 23), lt::transformedCost(0.5));
  for (int k = 0; k < 4; ++k) m.update(table, rng);  // the patch's neurons mature over batches
  const auto* red = classAt(m, 22, 22);
  ASSERT_NE(red, nullptr);
  ASSERT_NE(red->terrain.id, classAt(m, 5, 5)->terrain.id);
  EXPECT_EQ(red->interior_cells, 4);
  EXPECT_EQ(red->measured_cells, 4);  // fewer than m_T: the class stays uncertain…
  EXPECT_TRUE(red->pruned);           // …but has no unmeasured cell left: pruned, no goal
  EXPECT_EQ(red->information_gain, 0.0);
  for (const auto& goal : m.goals()) EXPECT_NE(goal.class_id, red->terrain.id);
}

TEST(GaitCostModel, IncrementalLearningMatchesOneShotAndMergingIsExact) {
  const DescriptorTable table = lt::twoTerrainTable();
  // Noisy descriptors so that the GP has many distinct inputs.
  travex::Rng noise = travex::makeRng(4, "descriptors");
  const DescriptorTable noisy = DescriptorTable::fromLayers(
      table.geometry(), lt::makeDescriptorLayers(table.geometry(), [&](int ix, int) {
        return lt::noisyHistogram(lt::pureBin(lt::isGray(ix) ? 0 : 2), ix % 3 == 0 ? 0.0 : 0.2,
                                  noise);
      }));
  GaitCostModel::Options merged = paperOptions(), separate = paperOptions(),
                         incremental = paperOptions();
  separate.merge_identical_descriptors = false;
  // Never rebuild: every learning step after the first is incremental.
  incremental.refactorise_fraction = 1e9;
  GaitCostModel inc(table.geometry(), incremental), once(table.geometry(), merged),
      plain(table.geometry(), separate);
  travex::Rng rng = travex::makeRng(5, "z");
  for (int step = 0; step < 6; ++step) {
    for (int k = 0; k < 12; ++k) {
      const CellIndex c(static_cast<int>(travex::uniformIndex(rng, 80)),
                        static_cast<int>(travex::uniformIndex(rng, 60)));
      const double z = 1.0 + 10.0 * travex::uniform01(rng);
      for (GaitCostModel* m : {&inc, &once, &plain}) (void)m->storeMeasurement(c, z);
    }
    inc.learn(noisy);
  }
  once.learn(noisy);
  plain.learn(noisy);
  ASSERT_TRUE(inc.learned());
  EXPECT_EQ(inc.regressor().status().refactorisations, 1u);  // only the first build
  EXPECT_EQ(inc.regressor().status().fallbacks, 0u);
  EXPECT_LT(inc.regressor().size(), plain.regressor().size());  // merged inputs
  EXPECT_EQ(inc.learningSetSize(), plain.learningSetSize());
  for (int q = 0; q < 20; ++q) {
    const Eigen::VectorXd x =
        noisy.descriptor(static_cast<int>(travex::uniformIndex(rng, noisy.size())));
    const auto a = inc.regressor().predict(x), b = once.regressor().predict(x),
               c = plain.regressor().predict(x);
    EXPECT_NEAR(a.mean, b.mean, 1e-9);
    EXPECT_NEAR(a.variance, b.variance, 1e-9);
    EXPECT_NEAR(a.mean, c.mean, 1e-9);  // merging identical inputs is exact
    EXPECT_NEAR(a.variance, c.variance, 1e-9);
  }
}

TEST(GaitCostModel, RegressorOnlyFromMinLearningSetUp) {
  const DescriptorTable table = lt::twoTerrainTable();
  GaitCostModel m(table.geometry(), paperOptions());
  (void)m.insertMeasurement(CellIndex(10, 10), 1.0);  // 9 cells
  (void)m.insertMeasurement(CellIndex(13, 10), 1.0);  // 18 cells
  m.learn(table);
  EXPECT_EQ(m.learningSetSize(), 18u);
  EXPECT_FALSE(m.learned());
  EXPECT_TRUE(m.regressor().empty());
  (void)m.insertMeasurement(CellIndex(16, 10), 1.0);  // 27 ≥ n_L^min = 25
  m.learn(table);
  EXPECT_TRUE(m.learned());
  EXPECT_EQ(m.learningSetSize(), 27u);
}

TEST(GaitCostModel, BadInputThrowsAndTheModelStaysUsable) {
  const DescriptorTable table = lt::twoTerrainTable();
  GaitCostModel m(table.geometry(), paperOptions(), "fast");
  travex::Rng rng = travex::makeRng(6, "learning");
  for (int iy : {8, 20, 32}) walkRow(m, iy, 4, 34, 1.0);
  m.update(table, rng);
  const Layer before = m.planningCost();
  const std::size_t stored = m.store().measuredCells();

  std::vector<Layer> layers =
      lt::makeDescriptorLayers(table.geometry(), [](int, int) { return lt::pureBin(0); });
  std::vector<Layer> eight(layers.begin(), layers.begin() + 8);
  EXPECT_THROW(m.learn(eight), travex::InvalidInput);
  EXPECT_THROW(m.cluster(eight, rng), travex::InvalidInput);
  const GridGeometry other{0.05, Position2(1.0, -0.5), 40, 60};
  const DescriptorTable wrong_grid = DescriptorTable::fromLayers(
      other, lt::makeDescriptorLayers(other, [](int, int) { return lt::pureBin(0); }));
  EXPECT_THROW(m.learn(wrong_grid), travex::InvalidInput);
  EXPECT_THROW(m.update(wrong_grid, rng), travex::InvalidInput);
  EXPECT_THROW((void)m.insertMeasurement(CellIndex(3, 3), std::numeric_limits<double>::quiet_NaN()),
               travex::InvalidInput);
  EXPECT_EQ(m.store().measuredCells(), stored);
  EXPECT_TRUE(m.learned());
  EXPECT_TRUE((m.planningCost() == before).all());
  // Still learns.
  walkRow(m, 40, 45, 75, 18.0);
  EXPECT_NO_THROW(m.update(table, rng));
  EXPECT_GT(m.findClass(classAt(m, 70, 40)->terrain.id)->cost, 10.0);
}
