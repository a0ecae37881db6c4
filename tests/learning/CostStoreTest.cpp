#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "travex/core/Error.hpp"
#include "travex/learning/CostStore.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Position2;
using travex::learning::CostStore;
using travex::learning::Prediction;

namespace {
GridGeometry grid() { return GridGeometry{0.05, Position2(0.0, 0.0), 10, 8}; }
}  // namespace

TEST(CostStore, KalmanSequenceMatchesEq22ByHand) {
  CostStore store(grid(), CostStore::Options{0.1, 1.0});  // σ²_sense = 0.1, σ_0² = 1
  const CellIndex c(4, 3);
  const double zs[4] = {2.0, 3.0, 2.5, 10.0};
  // By hand: z_0 = 2 → c = 2, σ² = 1.
  // z_1 = 3: c = (0.1·2 + 1·3)/1.1 = 3.2/1.1, σ² = 0.1·1/1.1 = 1/11.
  // z_2 = 2.5: c = (0.1·3.2/1.1 + (1/11)·2.5)/(0.1 + 1/11), σ² = (0.1/11)/(0.1 + 1/11) = 1/21.
  // z_3 = 10: c = (0.1·c_2 + (1/21)·10)/(0.1 + 1/21), σ² = (0.1/21)/(0.1 + 1/21) = 1/31.
  const double c1 = 3.2 / 1.1;
  const double c2 = (0.1 * c1 + 2.5 / 11.0) / (0.1 + 1.0 / 11.0);
  const double c3 = (0.1 * c2 + 10.0 / 21.0) / (0.1 + 1.0 / 21.0);
  const double expect_c[4] = {2.0, c1, c2, c3};
  const double expect_v[4] = {1.0, 1.0 / 11.0, 1.0 / 21.0, 1.0 / 31.0};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(store.insert(c, zs[k]), 9);
    const int i = grid().linear(c);
    EXPECT_NEAR(store.cost(i), expect_c[k], 1e-12) << "k = " << k;
    EXPECT_NEAR(store.varianceState()[static_cast<std::size_t>(i)], expect_v[k], 1e-12);
    EXPECT_NEAR(store.costLayer()(4, 3), expect_c[k], 1e-5);
  }
  EXPECT_EQ(store.counts()(4, 3), 4);
}

TEST(CostStore, SpreadsToTheEightNeighbourhood) {
  CostStore store(grid(), CostStore::Options{0.1, 1.0});
  store.insert(CellIndex(4, 3), 2.0);
  store.insert(CellIndex(5, 3), 4.0);
  for (int x = 0; x < 10; ++x)
    for (int y = 0; y < 8; ++y) {
      const bool first = std::abs(x - 4) <= 1 && std::abs(y - 3) <= 1;
      const bool second = std::abs(x - 5) <= 1 && std::abs(y - 3) <= 1;
      EXPECT_EQ(store.counts()(x, y), (first ? 1 : 0) + (second ? 1 : 0)) << x << "," << y;
      if (!first && !second) {
        EXPECT_TRUE(std::isnan(store.costLayer()(x, y)));
      }
    }
  EXPECT_NEAR(store.costLayer()(3, 3), 2.0, 1e-6);                      // first only
  EXPECT_NEAR(store.costLayer()(6, 3), 4.0, 1e-6);                      // second only
  EXPECT_NEAR(store.costLayer()(4, 3), (0.1 * 2.0 + 4.0) / 1.1, 1e-6);  // both, Eq. 22
  EXPECT_EQ(store.measuredCells(), 12u);
  // At the border only the cells inside the grid are updated; outside is a miss.
  EXPECT_EQ(store.insert(CellIndex(0, 0), 1.0), 4);
  EXPECT_EQ(store.insert(CellIndex(-5, 0), 1.0), 0);
}

TEST(CostStore, NoveltyRule) {
  const Prediction p{2.0, 0.04, 0.25};  // σ̂² of a measurement = 0.29, 2σ̂ ≈ 1.077
  EXPECT_TRUE(CostStore::isNovel(2.0, std::nullopt, 0.0));  // no GP yet: always
  EXPECT_FALSE(CostStore::isNovel(2.5, p, 0.0));            // inside the 2σ band, no gain
  EXPECT_FALSE(CostStore::isNovel(3.07, p, 0.0));
  EXPECT_TRUE(CostStore::isNovel(3.08, p, 0.0));  // outside: erroneous prediction
  EXPECT_TRUE(CostStore::isNovel(0.9, p, 0.0));
  EXPECT_TRUE(CostStore::isNovel(2.0, p, 0.3));  // the class still has gain
}

TEST(CostStore, NonFiniteCostThrowsAndTheStoreStaysUsable) {
  CostStore store(grid(), CostStore::Options{0.1, 1.0});
  store.insert(CellIndex(2, 2), 3.0);
  EXPECT_THROW(store.insert(CellIndex(2, 2), std::numeric_limits<double>::quiet_NaN()),
               travex::InvalidInput);
  EXPECT_THROW(store.insert(CellIndex(2, 2), std::numeric_limits<double>::infinity()),
               travex::InvalidInput);
  EXPECT_EQ(store.counts()(2, 2), 1);
  EXPECT_NEAR(store.costLayer()(2, 2), 3.0, 1e-6);
  EXPECT_EQ(store.insert(CellIndex(2, 2), 5.0), 9);
}

TEST(CostStore, StateRoundTrip) {
  CostStore store(grid(), CostStore::Options{0.1, 1.0});
  store.insert(CellIndex(2, 2), 3.0);
  store.insert(CellIndex(3, 2), 1.0);
  std::vector<int> counts(store.counts().data(), store.counts().data() + grid().size());
  const CostStore copy = CostStore::fromState(grid(), store.options(), store.costState(),
                                              store.varianceState(), counts);
  EXPECT_EQ(copy.measuredCells(), store.measuredCells());
  EXPECT_EQ(copy.measuredCells(), 12u);
  EXPECT_TRUE((copy.counts() == store.counts()).all());
  for (int i = 0; i < grid().size(); ++i) {
    EXPECT_EQ(copy.has(i), store.has(i)) << i;
    if (store.has(i)) {
      EXPECT_EQ(copy.cost(i), store.cost(i));
      EXPECT_EQ(copy.varianceState()[static_cast<std::size_t>(i)],
                store.varianceState()[static_cast<std::size_t>(i)]);
      EXPECT_EQ(copy.costLayer()(grid().fromLinear(i).x(), grid().fromLinear(i).y()),
                store.costLayer()(grid().fromLinear(i).x(), grid().fromLinear(i).y()));
      EXPECT_EQ(copy.varianceLayer()(grid().fromLinear(i).x(), grid().fromLinear(i).y()),
                store.varianceLayer()(grid().fromLinear(i).x(), grid().fromLinear(i).y()));
    }
  }
  // Both keep filtering alike (Eq. 22 by hand). Cell (2, 2) holds z = 3 then z = 1:
  // c = (0.1·3 + 1·1)/1.1 = 1.3/1.1, σ² = 0.1/1.1 = 1/11; then z = 2:
  // c = (0.1·1.3/1.1 + 2/11)/(0.1 + 1/11), σ² = (0.1/11)/(0.1 + 1/11) = 1/21.
  // Cell (1, 1) holds z = 3 only (c = 3, σ² = 1); then z = 2: c = 2.3/1.1, σ² = 1/11.
  CostStore restored = copy;
  EXPECT_EQ(store.insert(CellIndex(2, 2), 2.0), 9);
  EXPECT_EQ(restored.insert(CellIndex(2, 2), 2.0), 9);
  const int c22 = grid().linear(2, 2), c11 = grid().linear(1, 1);
  const double expect_c22 = (0.1 * 1.3 / 1.1 + 2.0 / 11.0) / (0.1 + 1.0 / 11.0);
  for (const CostStore* s : {&store, &restored}) {
    EXPECT_NEAR(s->cost(c22), expect_c22, 1e-12);
    EXPECT_NEAR(s->varianceState()[static_cast<std::size_t>(c22)], 1.0 / 21.0, 1e-12);
    EXPECT_NEAR(s->cost(c11), 2.3 / 1.1, 1e-12);
    EXPECT_NEAR(s->varianceState()[static_cast<std::size_t>(c11)], 1.0 / 11.0, 1e-12);
    EXPECT_EQ(s->counts()(2, 2), 3);
    EXPECT_EQ(s->counts()(1, 1), 2);
    EXPECT_EQ(s->measuredCells(), 12u);
  }
  for (int i = 0; i < grid().size(); ++i)
    if (store.has(i)) {
      EXPECT_EQ(restored.cost(i), store.cost(i));
      EXPECT_EQ(restored.varianceState()[static_cast<std::size_t>(i)],
                store.varianceState()[static_cast<std::size_t>(i)]);
    }
  std::vector<double> bad = store.costState();
  bad[static_cast<std::size_t>(grid().linear(2, 2))] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(CostStore::fromState(grid(), store.options(), bad, store.varianceState(), counts),
               travex::InvalidInput);
}
