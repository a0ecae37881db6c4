#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "LearningTestHelpers.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/learning/GaitCostModel.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::IntLayer;
using travex::Layer;
using travex::Position2;
using travex::learning::ClassState;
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

/// Algorithm 9 by brute force over every cell of the grid, compared with the model's goals.
///
/// The specification (paper Algorithm 9, method-notes §5): for each lattice point
/// p = origin + ((i + ½)d_S, (j + ½)d_S), i·d_S < width·d_ν, j·d_S < height·d_ν, the closest cell
/// ν' with ‖p − ν'‖ < √2/2·d_S (strict, as in Algorithm 9 line 5) whose learning (eroded) class is
/// informative (I_C > 0, before pruning), which has no measured cost and, with a site mask, has a
/// mask value > 0.5 is a site of its class's goal; at most one site per lattice point; a class with
/// gain and no site is pruned. The paper gives no tie rule: where cells are equally close to p
/// (they are, e.g. cells 21 and 22 around p_x = 2.5·d_S with d_S/d_ν = 8.8), any of them may be the
/// site. Distances are computed here in cell units, independently of the model's arithmetic.
void expectAlgorithm9Sites(const GaitCostModel& m, const Layer* mask = nullptr) {
  const GridGeometry& g = m.geometry();
  const double q = m.options().lattice_size / g.resolution;  // d_S in cells
  const double r2 = q * q / 2.0;                             // (√2/2·d_S)² in cells²
  // Informative classes: I_C > 0 now, or pruned by identifyGoals (which set I_C := 0).
  std::map<int, bool> informative;
  for (const auto& c : m.classes())
    informative[c.terrain.id] = c.information_gain > 0.0 || c.pruned;
  const IntLayer& T = m.learningClasses();

  // Tie sets of the closest qualifying cells, one per lattice point.
  std::vector<std::set<int>> ties;
  for (int j = 0; j * q < g.height; ++j)
    for (int i = 0; i * q < g.width; ++i) {
      const double px = (i + 0.5) * q, py = (j + 0.5) * q;
      std::vector<std::pair<double, int>> cand;
      for (int iy = 0; iy < g.height; ++iy)
        for (int ix = 0; ix < g.width; ++ix) {
          const double dx = ix + 0.5 - px, dy = iy + 0.5 - py;
          const double d2 = dx * dx + dy * dy;
          if (!(d2 < r2)) continue;
          const auto it = informative.find(T(ix, iy));
          if (it == informative.end() || !it->second) continue;
          if (m.store().has(CellIndex(ix, iy))) continue;
          if (mask && !((*mask)(ix, iy) > 0.5f)) continue;
          cand.emplace_back(d2, g.linear(ix, iy));
        }
      if (cand.empty()) continue;
      const double best = std::min_element(cand.begin(), cand.end())->first;
      std::set<int> tie;
      for (const auto& [d2, cell] : cand)
        if (d2 <= best + 1e-9) tie.insert(cell);
      ties.push_back(std::move(tie));
    }

  // The model's sites, each in exactly one goal of its own learning class.
  std::map<int, int> site_class;
  std::size_t n_sites = 0;
  for (const CostGoal& goal : m.goals()) {
    EXPECT_GT(goal.information_gain, 0.0);
    EXPECT_FALSE(goal.sites.empty());
    const ClassState* c = m.findClass(goal.class_id);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(goal.information_gain, c->information_gain);
    for (const CellIndex& s : goal.sites) {
      EXPECT_EQ(T(s.x(), s.y()), goal.class_id);
      EXPECT_TRUE(site_class.emplace(g.linear(s), goal.class_id).second)
          << "site (" << s.x() << ", " << s.y() << ") reported twice";
      ++n_sites;
    }
  }
  // Every lattice point with a qualifying cell has one of its closest cells as a site ...
  std::map<int, int> expected_sites_per_class;
  std::set<int> explained;
  bool any_tie = false;
  for (const auto& tie : ties) {
    any_tie = any_tie || tie.size() > 1;
    int hit = -1;
    for (int cell : tie)
      if (site_class.count(cell)) hit = cell;
    EXPECT_GE(hit, 0) << "lattice point without its site; closest cell "
                      << g.fromLinear(*tie.begin()).transpose();
    if (hit < 0) continue;
    explained.insert(hit);
    ++expected_sites_per_class[T.data()[hit]];
  }
  // ... and there is no other site.
  for (const auto& [cell, id] : site_class)
    EXPECT_TRUE(explained.count(cell)) << "site " << g.fromLinear(cell).transpose()
                                       << " is no lattice point's closest qualifying cell";
  EXPECT_LE(n_sites, ties.size());
  // One goal per informative class with sites; informative classes without a site are pruned.
  for (const auto& c : m.classes()) {
    if (!informative[c.terrain.id]) continue;
    const bool has_sites = expected_sites_per_class.count(c.terrain.id) > 0;
    EXPECT_EQ(c.pruned, !has_sites) << c.terrain.id;
    const bool has_goal = std::any_of(m.goals().begin(), m.goals().end(), [&](const CostGoal& gl) {
      return gl.class_id == c.terrain.id;
    });
    EXPECT_EQ(has_goal, has_sites) << c.terrain.id;
  }
}

}  // namespace

TEST(GaitCostModel, TwoTerrainLearningScenario) {
  const DescriptorTable table = lt::twoTerrainTable();
  GaitCostModel fast(table.geometry(), paperOptions(), "fast");
  travex::Rng rng = travex::makeRng(1, "learning/fast");
  // Pavement at 0.8 of v_max: 20·tanh(1/16) = 1.2484, not the prior 20·tanh(1/20) = 0.9992, so a
  // GP that never learned cannot pass for one that learned the pavement.
  const double z_gray = lt::transformedCost(0.8);
  const double z_green = lt::transformedCost(0.03);  // turf with the fast gait: 18.6
  const double prior = fast.options().gp.prior_mean;
  ASSERT_NEAR(prior, lt::transformedCost(1.0), 1e-12);
  ASSERT_GT(z_gray - prior, 0.2);

  // 1. Nothing measured: no regressor, both classes informative, goals on both.
  fast.update(table, rng);
  EXPECT_FALSE(fast.learned());
  ASSERT_EQ(fast.classes().size(), 2u);
  const int gray = classAt(fast, 10, 10)->terrain.id;
  const int green = classAt(fast, 70, 10)->terrain.id;
  ASSERT_NE(gray, green);
  EXPECT_EQ(fast.goalCount(), 2u);
  for (const auto& c : fast.classes()) EXPECT_TRUE(std::isinf(c.information_gain));
  expectAlgorithm9Sites(fast);
  // Planning cost before learning: the prior (the flat baseline's ideal cost) on classed cells.
  EXPECT_NEAR(fast.planningCost()(10, 10), fast.options().gp.prior_mean, 1e-6);

  // 2. Sample the gray terrain only.
  for (int iy : {8, 20, 32, 44}) EXPECT_EQ(walkRow(fast, iy, 4, 34, z_gray), 31);
  fast.update(table, rng);
  ASSERT_TRUE(fast.learned());
  EXPECT_GE(fast.learningSetSize(), 25u);
  EXPECT_EQ(fast.findClass(gray)->information_gain, 0.0);
  // Eqs. 23–24: gray (124 measured interior cells > m_T) is the only certain class, so
  // I_C(green) = ½ ln(σ̂²(ta(green)) / σ̂²(ta(gray))) with the latent variances of R at the
  // prototypes (method-notes §6; the novelty band, not Eq. 16, adds σ_ε²).
  EXPECT_GT(fast.findClass(gray)->measured_cells, fast.options().min_class_size);
  EXPECT_EQ(fast.findClass(green)->measured_cells, 0);
  {
    const auto& R = fast.regressor();
    const auto p_gray = R.predict(fast.findClass(gray)->terrain.prototype);
    const auto p_green = R.predict(fast.findClass(green)->terrain.prototype);
    const double latent = 0.5 * std::log(p_green.variance / p_gray.variance);
    const double noisy = 0.5 * std::log(p_green.noisyVariance() / p_gray.noisyVariance());
    ASSERT_GT(latent - noisy, 0.5);  // the two readings are told apart
    EXPECT_NEAR(fast.findClass(green)->information_gain, latent, 1e-9);
    // Far from every measured descriptor, green keeps the prior variance σ_s² = 1.
    EXPECT_NEAR(p_green.variance, fast.options().gp.output_variance, 0.01);
  }
  ASSERT_EQ(fast.goalCount(), 1u);
  EXPECT_EQ(fast.goals()[0].class_id, green);
  expectAlgorithm9Sites(fast);
  // Goals cover the green interior: one site per lattice point with an unmeasured green cell.
  EXPECT_GE(fast.goals()[0].sites.size(), 40u);
  for (const CellIndex& s : fast.goals()[0].sites) EXPECT_TRUE(lt::isGreen(s.x()));
  // The learned gray cost; the green one is still the prior.
  EXPECT_NEAR(fast.findClass(gray)->cost, z_gray, 0.01);
  EXPECT_NEAR(fast.findClass(green)->cost, prior, 0.005);
  EXPECT_NEAR(fast.planningCost()(5, 30), z_gray, 0.01);
  EXPECT_NEAR(fast.planningCost()(75, 30), prior, 0.005);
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
  // Pavement at 0.8 of v_max (1.2484), away from the prior 0.9992 (see TwoTerrainLearningScenario).
  const double z_gray = lt::transformedCost(0.8), z_green = lt::transformedCost(0.03);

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
  // Two measured 3 × 3 patches (18 < n_L^min cells: no GP yet) that the sites must avoid.
  ASSERT_TRUE(m.storeMeasurement(CellIndex(20, 12), 2.0));
  ASSERT_TRUE(m.storeMeasurement(CellIndex(62, 13), 2.0));
  m.learn(table);
  EXPECT_FALSE(m.learned());
  m.cluster(table, rng);
  m.computeInformationGain();
  Layer mask = table.geometry().makeLayer(0.0f);
  mask.block(0, 0, 80, 30).setConstant(1.0f);  // only the southern half is valid
  m.identifyGoals(&mask);
  ASSERT_EQ(m.goalCount(), 2u);
  for (const auto& g : m.goals())
    for (const CellIndex& s : g.sites) EXPECT_LT(s.y(), 30);
  expectAlgorithm9Sites(m, &mask);
  // Nowhere valid: every informative class is pruned for this round.
  const Layer none = table.geometry().makeLayer(0.0f);
  m.identifyGoals(&none);
  expectAlgorithm9Sites(m, &none);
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
  expectAlgorithm9Sites(m);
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
  // Algorithm 5 line 7: the GP is learned iff |L| ≥ n_L^min (= 25, Table 3). Three 3 × 3
  // measurements cover 27 cells (columns 9–17, rows 9–11); leaving cells of column 17 undescribed
  // puts exactly 24, 25 or 26 of them in L.
  const DescriptorTable full = lt::twoTerrainTable();
  const GridGeometry g = full.geometry();
  const auto withUndescribed = [&](int rows_of_column_17) {
    return DescriptorTable::fromLayers(
        g, lt::makeDescriptorLayers(g, [&](int ix, int iy) -> Eigen::VectorXf {
          if (ix == 17 && iy >= 9 && iy < 9 + rows_of_column_17) return Eigen::VectorXf();
          return lt::pureBin(0);
        }));
  };
  GaitCostModel m(g, paperOptions());
  ASSERT_EQ(m.options().min_learning_set, 25);
  for (int ix : {10, 13, 16}) ASSERT_TRUE(m.storeMeasurement(CellIndex(ix, 10), 1.0));
  m.learn(withUndescribed(3));
  EXPECT_EQ(m.learningSetSize(), 24u);
  EXPECT_FALSE(m.learned());
  EXPECT_TRUE(m.regressor().empty());
  m.learn(withUndescribed(2));
  EXPECT_EQ(m.learningSetSize(), 25u);  // exactly n_L^min: learned
  EXPECT_TRUE(m.learned());
  EXPECT_FALSE(m.regressor().empty());
  // Back below the threshold: the regressor is dropped again.
  m.learn(withUndescribed(3));
  EXPECT_EQ(m.learningSetSize(), 24u);
  EXPECT_FALSE(m.learned());
  EXPECT_TRUE(m.regressor().empty());
  m.learn(withUndescribed(0));
  EXPECT_EQ(m.learningSetSize(), 27u);
  EXPECT_TRUE(m.learned());
}

TEST(GaitCostModel, Eq24CountsOnlyClassesWithMoreThanMinClassSizeMeasuredInteriorCells) {
  // Eq. 24 / Algorithm 8 line 4: a class is certain when |{ν : T(ν) = T} ∩ L| > m_T (= 10), on the
  // eroded grid. Outside the grid counts as ∅, so two erosion steps leave interior cells from
  // column/row 2 on: a 3 × 3 measurement centred on (1, 1) or (1, 58) has exactly one interior
  // cell ((2, 2), (2, 57)); one centred on (10, 10) has nine; ones on row 0 have none.
  const DescriptorTable table = lt::twoTerrainTable();
  GaitCostModel m(table.geometry(), paperOptions(), "fast");
  ASSERT_EQ(m.options().min_class_size, 10);
  travex::Rng rng = travex::makeRng(7, "learning");
  const double z = lt::transformedCost(0.8);
  for (const CellIndex& c :
       {CellIndex(10, 10), CellIndex(1, 1), CellIndex(20, 0), CellIndex(23, 0)})
    ASSERT_TRUE(m.storeMeasurement(c, z));
  m.update(table, rng);  // L = 9 + 9 + 6 + 6 = 30 ≥ n_L^min
  ASSERT_TRUE(m.learned());
  ASSERT_EQ(m.classes().size(), 2u);
  const int gray = classAt(m, 10, 10)->terrain.id;
  const int green = classAt(m, 70, 10)->terrain.id;
  ASSERT_NE(gray, green);
  // Count the measured interior gray cells independently of the model.
  const auto measuredInterior = [&](int id) {
    int n = 0;
    for (int iy = 0; iy < 60; ++iy)
      for (int ix = 0; ix < 80; ++ix)
        n += m.learningClasses()(ix, iy) == id && m.store().has(CellIndex(ix, iy)) ? 1 : 0;
    return n;
  };
  ASSERT_EQ(measuredInterior(gray), 10);  // exactly m_T
  EXPECT_EQ(m.findClass(gray)->measured_cells, 10);
  // Not more than m_T: no class is certain, H_GT = −∞ and every class has infinite gain.
  EXPECT_TRUE(std::isinf(m.findClass(gray)->information_gain));
  EXPECT_TRUE(std::isinf(m.findClass(green)->information_gain));

  // One more interior gray cell: gray becomes the certain class.
  ASSERT_TRUE(m.storeMeasurement(CellIndex(1, 58), z));
  m.learn(table);
  m.computeInformationGain();
  ASSERT_EQ(measuredInterior(gray), 11);
  EXPECT_EQ(m.findClass(gray)->measured_cells, 11);
  EXPECT_EQ(m.findClass(gray)->information_gain, 0.0);
  const auto& R = m.regressor();
  const double expected = 0.5 * std::log(R.predict(m.findClass(green)->terrain.prototype).variance /
                                         R.predict(m.findClass(gray)->terrain.prototype).variance);
  ASSERT_GT(expected, 0.1);
  EXPECT_NEAR(m.findClass(green)->information_gain, expected, 1e-9);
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
