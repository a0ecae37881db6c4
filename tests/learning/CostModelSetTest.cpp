#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

#include "LearningTestHelpers.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"
#include "travex/learning/CostModelSet.hpp"

using travex::CellIndex;
using travex::IntLayer;
using travex::Layer;
using travex::Position2;
using travex::learning::CostModelSet;
using travex::learning::CostObservation;
using travex::learning::DescriptorTable;
using travex::learning::GaitCostModel;
namespace fs = std::filesystem;
namespace lt = travex::learning::test;

namespace {

constexpr int kFast = 0, kTall = 1;

/// Speeds as fractions of v_max = 0.05 m/s: fast 0.05 m/s, tall 0.0125 m/s (paper Table 2);
/// turf: fast at 0.03, tall at 0.8 of their maximum speeds (world-format.md example). The fast
/// gait walks the pavement at 0.8 of v_max (cost 20·tanh(1/16) = 1.2484), away from the prior
/// 20·tanh(1/20) = 0.9992, so a learned pavement cost cannot be the untouched prior.
double speedFraction(int gait, bool green) {
  if (gait == kFast) return green ? 0.03 : 0.8;
  return 0.25 * (green ? 0.8 : 1.0);
}

/// Eq. 13 by brute force: per cell, the minimum over the gaits' planning costs (NaN never wins)
/// and its argmin, the lower gait id on ties; NaN / -1 where every gait is NaN.
/// @return the number of cells where two gaits tie for the minimum.
int expectEq13(CostModelSet& set) {
  const Layer best = set.bestCost();
  const IntLayer gait = set.bestGait();
  std::vector<Layer> costs;
  for (std::size_t g = 0; g < set.gaitNames().size(); ++g)
    costs.push_back(set.model(static_cast<int>(g)).planningCost());
  int ties = 0;
  for (int iy = 0; iy < best.cols(); ++iy)
    for (int ix = 0; ix < best.rows(); ++ix) {
      float m = std::numeric_limits<float>::quiet_NaN();
      int arg = -1, equal = 0;
      for (std::size_t g = 0; g < costs.size(); ++g) {
        const float v = costs[g](ix, iy);
        if (std::isnan(v)) continue;
        if (v == m) ++equal;
        if (arg < 0 || v < m) {
          m = v;
          arg = static_cast<int>(g);
          equal = 0;
        }
      }
      ties += equal > 0 ? 1 : 0;
      if (arg < 0) {
        EXPECT_TRUE(std::isnan(best(ix, iy))) << ix << "," << iy;
      } else {
        EXPECT_EQ(best(ix, iy), m) << ix << "," << iy;
      }
      EXPECT_EQ(gait(ix, iy), arg) << ix << "," << iy;
    }
  return ties;
}

void sample(CostModelSet& set, int gait, bool green) {
  for (int iy : {8, 20, 32, 44}) {
    const int x0 = green ? 45 : 4, x1 = green ? 75 : 34;
    for (int ix = x0; ix <= x1; ++ix) {
      CostObservation o;
      o.cell = CellIndex(ix, iy);
      o.gait = gait;
      o.cost = lt::transformedCost(speedFraction(gait, green));
      (void)set.insertMeasurement(o);
    }
  }
}

/// A set that has learned both terrains with both gaits.
CostModelSet learnedSet(const DescriptorTable& table) {
  CostModelSet set({"fast", "tall"}, table.geometry(),
                   GaitCostModel::Options::fromParameters(travex::Parameters()));
  travex::Rng rng = travex::makeRng(1, "learning");
  set.update(table, rng);
  for (int gait : {kFast, kTall})
    for (bool green : {false, true}) sample(set, gait, green);
  set.update(table, rng);
  set.update(table, rng);
  return set;
}

bool sameLayer(const Layer& a, const Layer& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         ((a == b) || (a.isNaN() && b.isNaN())).all();
}

fs::path freshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("travex_learning_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

}  // namespace

TEST(CostModelSet, BestGaitAndCostPerCellEq13) {
  const DescriptorTable table = lt::twoTerrainTable();
  CostModelSet set = learnedSet(table);
  EXPECT_TRUE(set.finished());  // every gait learned, no goals left
  EXPECT_EQ(set.goalCount(), 0u);
  const Layer best = set.bestCost();
  const IntLayer gait = set.bestGait();
  // Pavement: the fast gait (cost 1); turf: the tall gait (cost 20 tanh(5/20) = 4.9, not 18.6).
  EXPECT_EQ(gait(10, 30), kFast);
  EXPECT_EQ(gait(70, 30), kTall);
  EXPECT_NEAR(best(10, 30), lt::transformedCost(0.8), 0.05);
  EXPECT_NEAR(best(70, 30), lt::transformedCost(0.2), 0.05);
  // Each gait orders the terrains correctly.
  const Layer& fast = set.model(kFast).planningCost();
  const Layer& tall = set.model(kTall).planningCost();
  EXPECT_LT(fast(10, 30), fast(70, 30));
  EXPECT_LT(tall(10, 30), tall(70, 30));
  EXPECT_NEAR(tall(10, 30), lt::transformedCost(0.25), 0.05);
  EXPECT_NEAR(fast(10, 30), lt::transformedCost(0.8), 0.05);
  EXPECT_NEAR(fast(70, 30), lt::transformedCost(0.03), 0.05);
  EXPECT_NEAR(tall(70, 30), lt::transformedCost(0.2), 0.05);
  expectEq13(set);
  EXPECT_THROW((void)set.model(2), travex::InvalidInput);
  CostObservation o;
  o.gait = 5;
  EXPECT_THROW((void)set.insertMeasurement(o), travex::InvalidInput);
}

TEST(CostModelSet, LearnsFromSimulatedSamplingRuns) {
  // End to end: 30 s forward sampling runs (Δt_sample) measured by CostMeasurement at 20 Hz.
  const DescriptorTable table = lt::twoTerrainTable();
  const travex::Parameters params;
  CostModelSet set({"fast", "tall"}, table.geometry(),
                   GaitCostModel::Options::fromParameters(params));
  travex::learning::CostMeasurement meter(
      table.geometry(), travex::learning::CostMeasurement::Options::fromParameters(params));
  travex::Rng rng = travex::makeRng(4, "learning");
  set.update(table, rng);
  const double v_max = 0.05;
  int measurements = 0;
  for (int gait : {kFast, kTall})
    for (bool green : {false, true})
      for (double y : {0.3, 1.0, 1.7}) {
        meter.reset();
        Position2 p(green ? 3.2 : 1.5, y);  // map x: gray below 2.95 m, green above 3.05 m
        for (int i = 0; i <= 20 * 30; ++i) {
          travex::learning::CostSample s;
          s.time = 0.05 * i;
          s.p_map = p;
          s.gait = gait;
          if (auto o = meter.addSample(s)) {
            ++measurements;
            (void)set.insertMeasurement(*o);
          }
          p.x() += 0.05 * v_max * speedFraction(gait, green);
        }
        set.update(table, rng);
      }
  EXPECT_EQ(measurements, 12 * 401);
  EXPECT_TRUE(set.finished());
  const IntLayer gait = set.bestGait();
  EXPECT_EQ(gait(10, 30), kFast);
  EXPECT_EQ(gait(70, 30), kTall);
  // Slow runs on turf cover few cells (27 per gait), so the GP still shrinks the turf cost
  // towards the prior mean by (y − m)·(σ_ε²/k)/(σ_s² + σ_ε²/k) ≈ 0.04.
  const Layer best = set.bestCost();
  EXPECT_NEAR(best(10, 30), lt::transformedCost(0.8), 0.05);
  EXPECT_NEAR(best(70, 30), lt::transformedCost(0.2), 0.1);
  expectEq13(set);
}

TEST(CostModelSet, NotFinishedBeforeEveryGaitHasLearned) {
  const DescriptorTable table = lt::twoTerrainTable();
  CostModelSet set({"fast", "tall"}, table.geometry(),
                   GaitCostModel::Options::fromParameters(travex::Parameters()));
  travex::Rng rng = travex::makeRng(2, "learning");
  set.update(table, rng);
  EXPECT_FALSE(set.finished());
  EXPECT_EQ(set.goalCount(), 4u);  // two classes × two gaits
  // One shared prior and nothing measured: the gaits tie on every cell, and Eq. 13's argmin is
  // the lower gait id.
  EXPECT_TRUE((set.model(kFast).planningCost() == set.model(kTall).planningCost()).all());
  EXPECT_TRUE((set.bestGait() == kFast).all());
  EXPECT_EQ(expectEq13(set), table.geometry().size());
  for (bool green : {false, true}) sample(set, kFast, green);
  set.update(table, rng);
  EXPECT_TRUE(set.model(kFast).learned());
  EXPECT_EQ(set.model(kFast).goalCount(), 0u);
  EXPECT_FALSE(set.model(kTall).learned());
  EXPECT_FALSE(set.finished());
  EXPECT_EQ(set.goalCount(), 2u);
  expectEq13(set);  // fast learned, tall still at the prior
}

TEST(CostModelSet, EachGaitsPriorIsItsIdealTerrainCost) {
  // Eq. 20 at the gait's top speed: fast at v_max → 20·tanh(1/20), tall at v_max/4 → 20·tanh(0.2).
  EXPECT_NEAR(travex::learning::idealGaitCost(0.05, 0.05, 20.0), 20.0 * std::tanh(0.05), 1e-12);
  const double tall_prior = travex::learning::idealGaitCost(0.05, 0.0125, 20.0);
  EXPECT_NEAR(tall_prior, 20.0 * std::tanh(0.2), 1e-12);
  EXPECT_NEAR(tall_prior, 3.9475, 1e-4);
  EXPECT_THROW((void)travex::learning::idealGaitCost(0.05, 0.0, 20.0), travex::InvalidConfig);

  const DescriptorTable table = lt::twoTerrainTable();
  const auto options = GaitCostModel::Options::fromParameters(travex::Parameters());
  const double fast_prior = options.gp.prior_mean;
  CostModelSet set({"fast", "tall"}, table.geometry(), options, {fast_prior, tall_prior});
  ASSERT_EQ(set.priorMeans(), (std::vector<double>{fast_prior, tall_prior}));
  travex::Rng rng = travex::makeRng(1, "learning");
  set.update(table, rng);
  // Nothing measured: each gait costs its prior, so Eq. 13 picks the fast gait everywhere (with
  // one shared prior the tie went to the lower id; a tall gait learned only on turf would then
  // claim the pavement at the fast gait's cost).
  EXPECT_NEAR(set.model(kFast).planningCost()(10, 10), fast_prior, 1e-6);  // float layer
  EXPECT_NEAR(set.model(kTall).planningCost()(10, 10), tall_prior, 1e-6);
  // The tall gait learns turf only: pavement, far from its measurements, stays at its prior.
  sample(set, kTall, true);
  set.update(table, rng);
  set.update(table, rng);
  ASSERT_TRUE(set.model(kTall).learned());
  EXPECT_NEAR(set.model(kTall).planningCost()(75, 30),
              lt::transformedCost(speedFraction(kTall, true)), 0.1);
  EXPECT_NEAR(set.model(kTall).planningCost()(5, 30), tall_prior, 0.05);
  EXPECT_TRUE((set.bestGait().block(0, 0, 30, 60) == kFast).all());

  // Saved per gait and restored; a file without per-gait priors (older) uses the shared one.
  const fs::path dir = freshDir("priors");
  set.save(dir);
  EXPECT_EQ(CostModelSet::load(dir).priorMeans(), set.priorMeans());
  {
    std::ifstream in(dir / "cost_model.json");
    nlohmann::json j = nlohmann::json::parse(in);
    for (auto& gait : j.at("gaits")) gait.erase("prior_mean");
    std::ofstream(dir / "cost_model.json") << j.dump();
  }
  EXPECT_EQ(CostModelSet::load(dir).priorMeans(), (std::vector<double>{fast_prior, fast_prior}));
  fs::remove_all(dir);

  EXPECT_THROW(CostModelSet({"fast", "tall"}, table.geometry(), options, {1.0}),
               travex::InvalidConfig);
  EXPECT_THROW(CostModelSet({"fast", "tall"}, table.geometry(), options, {1.0, -2.0}),
               travex::InvalidConfig);
}

TEST(CostModelSet, SaveLoadRoundTripReproducesThePlanningCosts) {
  const DescriptorTable table = lt::twoTerrainTable();
  CostModelSet set = learnedSet(table);
  // A measurement stored after the last learn(): the store now differs from the GP's learning set.
  (void)set.model(kTall).storeMeasurement(CellIndex(60, 55), 9.0);
  const fs::path dir = freshDir("roundtrip");
  set.save(dir);
  ASSERT_TRUE(fs::exists(dir / "cost_model.json"));
  CostModelSet loaded = CostModelSet::load(dir);
  ASSERT_EQ(loaded.gaitNames(), set.gaitNames());
  EXPECT_TRUE(loaded.geometry() == set.geometry());
  for (int g : {kFast, kTall}) {
    const GaitCostModel& a = set.model(g);
    const GaitCostModel& b = loaded.model(g);
    EXPECT_TRUE(sameLayer(a.planningCostLayer(), b.planningCostLayer())) << g;
    EXPECT_TRUE(sameLayer(a.measuredCost(), b.measuredCost()));
    EXPECT_TRUE((a.learningClasses() == b.learningClasses()).all());
    EXPECT_TRUE((a.planningClasses() == b.planningClasses()).all());
    EXPECT_EQ(a.learned(), b.learned());
    EXPECT_EQ(a.learningSetSize(), b.learningSetSize());
    EXPECT_EQ(a.goalCount(), b.goalCount());
    ASSERT_EQ(a.classes().size(), b.classes().size());
    for (std::size_t c = 0; c < a.classes().size(); ++c) {
      const auto& ca = a.classes()[c];
      const auto& cb = b.classes()[c];
      EXPECT_EQ(ca.terrain.id, cb.terrain.id);
      EXPECT_EQ(ca.cost, cb.cost);
      EXPECT_EQ(ca.terrain.prototype, cb.terrain.prototype);
      // The GP rebuilt from the saved learning set predicts the same at the prototypes.
      const auto pa = a.regressor().predict(ca.terrain.prototype);
      const auto pb = b.regressor().predict(cb.terrain.prototype);
      EXPECT_NEAR(pa.mean, pb.mean, 1e-9);
      EXPECT_NEAR(pa.variance, pb.variance, 1e-9);
    }
    ASSERT_EQ(a.igng().neurons().size(), b.igng().neurons().size());
  }
  EXPECT_TRUE(sameLayer(set.bestCost(), loaded.bestCost()));
  EXPECT_TRUE((set.bestGait() == loaded.bestGait()).all());
  // The loaded model keeps learning like the original (same IGNG state, same seed).
  travex::Rng r1 = travex::makeRng(9, "more"), r2 = travex::makeRng(9, "more");
  set.update(table, r1);
  loaded.update(table, r2);
  for (int g : {kFast, kTall})
    EXPECT_TRUE(sameLayer(set.model(g).planningCost(), loaded.model(g).planningCost()));
  fs::remove_all(dir);
}

TEST(CostModelSet, BadModelFilesThrowInvalidInputAndTheModelStaysUsable) {
  const DescriptorTable table = lt::twoTerrainTable();
  CostModelSet set = learnedSet(table);
  const Layer before = set.bestCost();
  const fs::path dir = freshDir("corrupt");
  set.save(dir);
  const fs::path index = dir / "cost_model.json";
  const fs::path bin = dir / "gait_1.bin";
  auto read = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  auto write = [](const fs::path& p, const std::string& s) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << s;
  };
  const std::string json = read(index), data = read(bin);
  auto expectInvalid = [&](const std::string& what, const std::string& file_in_message) {
    try {
      (void)CostModelSet::load(dir);
      ADD_FAILURE() << what << ": no exception";
    } catch (const travex::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(file_in_message), std::string::npos)
          << what << ": " << e.what();
    }
  };
  // Another format version.
  std::string other = json;
  const auto v = other.find("\"version\": 1");
  ASSERT_NE(v, std::string::npos);
  other.replace(v, 12, "\"version\": 2");
  write(index, other);
  expectInvalid("version", "cost_model.json");
  // Truncated index.
  write(index, json.substr(0, json.size() / 2));
  expectInvalid("truncated json", "cost_model.json");
  write(index, json);
  // Truncated and corrupted arrays.
  write(bin, data.substr(0, data.size() - 100));
  expectInvalid("truncated bin", "gait_1.bin");
  std::string flipped = data;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x40);
  write(bin, flipped);
  expectInvalid("corrupt bin", "gait_1.bin");
  fs::remove(bin);
  expectInvalid("missing bin", "gait_1.bin");
  write(bin, data);
  EXPECT_NO_THROW((void)CostModelSet::load(dir));
  EXPECT_THROW((void)CostModelSet::load(dir / "nowhere"), travex::InvalidInput);
  // The model in memory is untouched and keeps working.
  EXPECT_TRUE(sameLayer(set.bestCost(), before));
  travex::Rng rng = travex::makeRng(3, "learning");
  EXPECT_NO_THROW(set.update(table, rng));
  EXPECT_TRUE(set.finished());
  fs::remove_all(dir);
}
