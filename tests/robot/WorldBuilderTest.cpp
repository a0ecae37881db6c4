// buildWorld on a hand-made grid: hole filling and obstacle marking counted by hand, terrain from
// rules, and a saved world that loads back identically.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/robot/WorldBuilder.hpp"

namespace travex::robot {
namespace {

namespace fs = std::filesystem;

const char* kRules = R"(gaits:
  - {name: fast, max_speed: 0.05, cycle: 1.1, step_height: 0.04, turn_rate: 0.5}
  - {name: tall, max_speed: 0.0125, cycle: 2.9, step_height: 0.07, turn_rate: 0.2}
robot:
  footprint_radius: 0.1
  sensor: {type: ring, range: 1.5, rate_hz: 5, mount_height: 0.3}
terrains:
  - {id: 1, name: turf, speed: {fast: 0.03, tall: 0.8}, when: {rgb_min: [0, 100, 0], rgb_max: [100, 255, 100]}}
  - {id: 0, name: pavement, speed: {fast: 1, tall: 1}, when: {descriptor_bin: 2, min_share: 0.5}}
  - {id: 5, name: unknown, speed: {fast: 0.5, tall: 0.5}}
default: 5
)";

constexpr int kW = 24, kH = 10;
constexpr double kRes = 0.1;

/// 24 x 10 cells of 0.1 m: a plane z = 0.2 + 0.01·ix, green turf for ix < 10, gray pavement
/// beyond; a 2-cell gap at ix 4..5 of row 5, and a 6 x 6 hole at ix 14..19, iy 2..7.
mapping::ElevationGrid handMadeGrid() {
  GridGeometry g;
  g.resolution = kRes;
  g.width = kW;
  g.height = kH;
  mapping::ElevationGridLayers L;
  L.elevation = g.makeLayer();
  L.elevation_variance = g.makeLayer();
  L.color_r = g.makeLayer();
  L.color_g = g.makeLayer();
  L.color_b = g.makeLayer();
  L.observations = g.makeLayer(0.0f);
  L.roughness = g.makeLayer();
  L.passability = g.makeLayer();
  for (auto& d : L.descriptors) d = g.makeLayer();
  for (int iy = 0; iy < kH; ++iy)
    for (int ix = 0; ix < kW; ++ix) {
      const bool gap = iy == 5 && (ix == 4 || ix == 5);
      const bool hole = ix >= 14 && ix <= 19 && iy >= 2 && iy <= 7;
      if (gap || hole) continue;
      L.elevation(ix, iy) = 0.2f + 0.01f * ix;
      L.elevation_variance(ix, iy) = 1e-5f;
      L.observations(ix, iy) = 3;
      const bool turf = ix < 10;
      L.color_r(ix, iy) = turf ? 60 : 130;
      L.color_g(ix, iy) = turf ? 160 : 130;
      L.color_b(ix, iy) = turf ? 60 : 130;
    }
  return mapping::ElevationGrid::fromLayers(g, mapping::ElevationGridOptions{}, L);
}

WorldBuildOptions options() {
  WorldBuildOptions o;
  o.name = "hand-made";
  o.fill_distance = 0.25;  // 2 cells straight, 1 diagonally (0.25 / 0.1414)
  o.obstacle_roughness = 0.25;
  o.hist_radius = 0.25;
  return o;
}

TEST(WorldBuilder, FillsBoundedHolesAndWallsOffTheRest) {
  const TerrainRules rules = TerrainRules::parse(YAML::Load(kRules), "rules.yaml");
  WorldBuildReport rep;
  const World w = buildWorld(handMadeGrid(), rules, options(), &rep);
  // By hand: the 2-cell gap is between measured cells 1 and 2 cells away → both filled. In the
  // 6 x 6 hole only the 4 corners lie between measured cells (their two diagonal neighbours
  // outside the hole, one step away); every other hole cell has measured cells on one side
  // only within reach → 32 obstacle cells.
  EXPECT_EQ(rep.cells_measured, static_cast<std::size_t>(kW * kH - 2 - 36));
  EXPECT_EQ(rep.cells_filled, 6u);
  EXPECT_EQ(rep.cells_obstacle, 32u);
  // The plane is interpolated exactly (up to elevation.png's 1 mm).
  for (int ix : {4, 5}) EXPECT_NEAR(w.elevation()(ix, 5), 0.2 + 0.01 * ix, 6e-4) << ix;
  // A filled corner: the 1/d-weighted mean of W (ix 13), S (14), SW, NW (13) and SE (15).
  const double s2 = 1.0 / std::sqrt(2.0);
  const double corner = (1.0 * 0.33 + 1.0 * 0.34 + 2 * s2 * 0.33 + s2 * 0.35) / (2.0 + 3 * s2);
  EXPECT_NEAR(w.elevation()(14, 2), corner, 6e-4);
  // Every unfilled hole cell is an obstacle of the world (a step above ρ to a neighbour).
  for (int iy = 2; iy <= 7; ++iy)
    for (int ix = 14; ix <= 19; ++ix) {
      const bool corner = (ix == 14 || ix == 19) && (iy == 2 || iy == 7);
      if (corner) continue;
      EXPECT_EQ(w.passability()(ix, iy), 0.0f) << ix << "," << iy;
      EXPECT_EQ(w.terrainIds()(ix, iy), 5) << ix << "," << iy;
      EXPECT_EQ(w.color(ix, iy), kHoleColor);
    }
  // Terrains: turf by colour (100 cells, the filled gap included), pavement by its gray
  // descriptor (140 − 32), the walls the default.
  ASSERT_EQ(rep.terrain_cells.size(), 3u);
  EXPECT_EQ(rep.terrain_cells[0], 100u);
  EXPECT_EQ(rep.terrain_cells[1], 108u);
  EXPECT_EQ(rep.terrain_cells[2], 32u);
  EXPECT_EQ(w.terrainIds()(4, 5), 1);
  EXPECT_EQ(w.terrainIds()(12, 5), 0);
  // world-format defaults: bounds the whole image, start the valid position nearest the centre.
  EXPECT_FALSE(w.spec().has_start);
  EXPECT_DOUBLE_EQ(w.bounds().xmax, kW * kRes);
  EXPECT_TRUE(w.isValidRobotPosition(w.start().position));
  EXPECT_EQ(w.name(), "hand-made");
  EXPECT_DOUBLE_EQ(rep.elevation_scale, 0.001);
  EXPECT_NEAR(rep.elevation_offset, 0.2, 1e-12);
}

TEST(WorldBuilder, WithoutFillingEveryHoleIsAnObstacleAndTheSavedWorldLoadsBack) {
  const TerrainRules rules = TerrainRules::parse(YAML::Load(kRules), "rules.yaml");
  WorldBuildOptions o = options();
  o.fill_distance = 0.0;
  o.local_origin = Eigen::Vector3d(1000.0, 2000.0, 0.0);
  WorldBuildReport rep;
  const World w = buildWorld(handMadeGrid(), rules, o, &rep);
  EXPECT_EQ(rep.cells_filled, 0u);
  EXPECT_EQ(rep.cells_obstacle, 38u);
  const fs::path dir = fs::temp_directory_path() / ("travex-wb-" + std::to_string(::getpid()));
  w.save(dir);
  const World back = World::load(dir);
  EXPECT_EQ(back.geometry(), w.geometry());
  EXPECT_TRUE(((back.elevation() - w.elevation()).abs() < 1e-6f).all());
  EXPECT_TRUE((back.terrainIds() == w.terrainIds()).all());
  EXPECT_EQ(back.colors(), w.colors());
  EXPECT_EQ(back.start().position, w.start().position);
  EXPECT_DOUBLE_EQ(back.spec().extra["local_origin"][0].as<double>(), 1000.0);
  fs::remove_all(dir);
}

// extra.local_origin is always written, zeros for an unshifted frame (as `travex map` records
// its local_origin), so a world says which frame it is in. It used to be written only when the
// clouds had been shifted.
TEST(WorldBuilder, AnUnshiftedWorldRecordsAZeroLocalOrigin) {
  const TerrainRules rules = TerrainRules::parse(YAML::Load(kRules), "rules.yaml");
  const World w = buildWorld(handMadeGrid(), rules, options());
  const YAML::Node& extra = w.spec().extra;
  ASSERT_TRUE(extra && extra.IsMap() && extra["local_origin"]) << "no extra.local_origin";
  EXPECT_EQ(extra["local_origin"].as<std::vector<double>>(), (std::vector<double>{0, 0, 0}));
  const fs::path dir = fs::temp_directory_path() / ("travex-wb0-" + std::to_string(::getpid()));
  w.save(dir);
  const World back = World::load(dir);
  ASSERT_TRUE(back.spec().extra && back.spec().extra["local_origin"]);
  EXPECT_EQ(back.spec().extra["local_origin"].as<std::vector<double>>(),
            (std::vector<double>{0, 0, 0}));
  fs::remove_all(dir);
}

TEST(WorldBuilder, AFillDistanceBeyondTheGridFillsWhatTheWholeGridReaches) {
  // --fill-distance takes any non-negative length. 1e9 m is 10^10 cells, which overflowed the
  // step count to a negative int and filled nothing, silently.
  const TerrainRules rules = TerrainRules::parse(YAML::Load(kRules), "rules.yaml");
  WorldBuildOptions o = options();
  o.fill_distance = 3.0;  // 30 cells: more than the grid's 24 x 10
  WorldBuildReport across;
  (void)buildWorld(handMadeGrid(), rules, o, &across);
  // Every hole cell has measured cells on both sides of its row (ix 13 and 20, or 3 and 6).
  EXPECT_EQ(across.cells_filled, 38u);
  EXPECT_EQ(across.cells_obstacle, 0u);
  o.fill_distance = 1e9;
  WorldBuildReport far;
  (void)buildWorld(handMadeGrid(), rules, o, &far);
  EXPECT_EQ(far.cells_filled, across.cells_filled);
  EXPECT_EQ(far.cells_obstacle, across.cells_obstacle);
}

TEST(WorldBuilder, AGridWithoutMeasuredCellsOrRoomForTheRobotIsRefused) {
  const TerrainRules rules = TerrainRules::parse(YAML::Load(kRules), "rules.yaml");
  GridGeometry g;
  g.resolution = kRes;
  g.width = 4;
  g.height = 4;
  const mapping::ElevationGrid empty(g, mapping::ElevationGridOptions{});
  EXPECT_THROW((void)buildWorld(empty, rules, options()), InvalidInput);
  // A 3 x 3 patch is too small for a 0.25 m footprint in a 4 x 4 world (the image edge).
  TerrainRules big = rules;
  big.robot.footprint_radius = 0.25;
  try {
    (void)buildWorld(handMadeGrid(), big, options());
  } catch (const InvalidInput& e) {
    FAIL() << e.what();  // the hand-made grid has room for it
  }
  mapping::ElevationGrid small(g, mapping::ElevationGridOptions{});
  for (int iy = 0; iy < 4; ++iy)
    for (int ix = 0; ix < 4; ++ix) small.assumeKnown(CellIndex(ix, iy), 0.0f);
  try {
    (void)buildWorld(small, big, options());
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("built with rules.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no valid robot position"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace travex::robot
