#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <queue>

#include "TestWorlds.hpp"
#include "travex/core/Error.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {
namespace {

namespace fs = std::filesystem;
using test::worldDir;

/// A copy of datasets/worlds/tiny in a fresh temp folder, to break on purpose.
class BrokenTiny {
 public:
  BrokenTiny() {
    dir_ = fs::temp_directory_path() /
           ("travex-world-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    for (const auto& e : fs::directory_iterator(worldDir("tiny")))
      fs::copy_file(e.path(), dir_ / e.path().filename());
    yaml_ = YAML::LoadFile((dir_ / "world.yaml").string());
  }
  ~BrokenTiny() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  YAML::Node& yaml() { return yaml_; }
  void saveYaml() {
    YAML::Emitter e;
    e << yaml_;
    std::ofstream(dir_ / "world.yaml") << e.c_str() << "\n";
  }
  [[nodiscard]] const fs::path& dir() const { return dir_; }
  [[nodiscard]] cv::Mat read(const std::string& f) const {
    return cv::imread((dir_ / f).string(), cv::IMREAD_UNCHANGED);
  }
  void write(const std::string& f, const cv::Mat& m) const {
    ASSERT_TRUE(cv::imwrite((dir_ / f).string(), m));
  }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  fs::path dir_;
  YAML::Node yaml_;
};

/// Expects World::load to throw InvalidInput whose message contains every fragment.
void expectInvalid(const fs::path& dir, const std::vector<std::string>& fragments) {
  try {
    (void)World::load(dir);
    FAIL() << "World::load accepted a broken world";
  } catch (const InvalidInput& e) {
    const std::string msg = e.what();
    for (const auto& f : fragments)
      EXPECT_NE(msg.find(f), std::string::npos) << "message '" << msg << "' lacks '" << f << "'";
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

// Minimal PNG writer for a paletted 8-bit image (stored deflate blocks), which OpenCV cannot write.
std::uint32_t crc32(const std::vector<std::uint8_t>& d, std::size_t from) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = from; i < d.size(); ++i) {
    c ^= d[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}
void put32(std::vector<std::uint8_t>& d, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) d.push_back(static_cast<std::uint8_t>(v >> s));
}
void chunk(std::vector<std::uint8_t>& out, const char* type,
           const std::vector<std::uint8_t>& body) {
  put32(out, static_cast<std::uint32_t>(body.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), body.begin(), body.end());
  put32(out, crc32(out, start));
}
void writePalettedPng(const fs::path& file, const cv::Mat& gray) {
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(gray.cols));
  put32(ihdr, static_cast<std::uint32_t>(gray.rows));
  ihdr.insert(ihdr.end(), {8, 3, 0, 0, 0});  // 8-bit, colour type 3 (paletted)
  chunk(out, "IHDR", ihdr);
  std::vector<std::uint8_t> plte;
  for (int i = 0; i < 256; ++i)
    plte.insert(plte.end(), {std::uint8_t(i), std::uint8_t(i), std::uint8_t(i)});
  chunk(out, "PLTE", plte);
  std::vector<std::uint8_t> raw;
  for (int r = 0; r < gray.rows; ++r) {
    raw.push_back(0);
    for (int c = 0; c < gray.cols; ++c) raw.push_back(gray.at<std::uint8_t>(r, c));
  }
  std::vector<std::uint8_t> z = {0x78, 0x01};
  std::uint32_t a = 1, b = 0;
  for (std::size_t i = 0; i < raw.size(); i += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - i);
    z.push_back(i + n == raw.size() ? 1 : 0);
    z.insert(z.end(), {std::uint8_t(n & 0xFF), std::uint8_t(n >> 8), std::uint8_t(~n & 0xFF),
                       std::uint8_t((~n >> 8) & 0xFF)});
    z.insert(z.end(), raw.begin() + static_cast<std::ptrdiff_t>(i),
             raw.begin() + static_cast<std::ptrdiff_t>(i + n));
  }
  for (std::uint8_t v : raw) {
    a = (a + v) % 65521;
    b = (b + a) % 65521;
  }
  put32(z, (b << 16) | a);
  chunk(out, "IDAT", z);
  chunk(out, "IEND", {});
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
}

/// A PNG whose header says W x H but whose (valid, CRC-correct) data holds 100 zero bytes.
void writeShortPng(const fs::path& file, std::uint32_t w, std::uint32_t h, std::uint8_t depth,
                   std::uint8_t color_type) {
  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, w);
  put32(ihdr, h);
  ihdr.insert(ihdr.end(), {depth, color_type, 0, 0, 0});
  chunk(out, "IHDR", ihdr);
  std::vector<std::uint8_t> z = {0x78, 0x01, 1, 100, 0, 155, 255};  // one stored block
  z.insert(z.end(), 100, 0);
  put32(z, (100u * 65536u) | 1u);  // Adler-32 of 100 zero bytes: a = 1, b = 100
  chunk(out, "IDAT", z);
  chunk(out, "IEND", {});
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
}

bool reachable(const World& w, const Position2& from, const Position2& to) {
  const GridGeometry& g = w.geometry();
  std::vector<char> seen(static_cast<std::size_t>(g.size()), 0);
  std::queue<CellIndex> q;
  q.push(g.cellOf(from));
  seen[static_cast<std::size_t>(g.linear(g.cellOf(from)))] = 1;
  const CellIndex goal = g.cellOf(to);
  while (!q.empty()) {
    const CellIndex c = q.front();
    q.pop();
    if ((c == goal).all()) return true;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const CellIndex n(c.x() + dx, c.y() + dy);
        if (!g.contains(n) || w.validPositions()(n.x(), n.y()) < 0.5f) continue;
        if (seen[static_cast<std::size_t>(g.linear(n))]++) continue;
        q.push(n);
      }
  }
  return false;
}

TEST(World, LoadsTheThreeGeneratedWorlds) {
  const World tiny = World::load(worldDir("tiny"));
  const World small = World::load(worldDir("courtyard-small"));
  const World large = World::load(worldDir("courtyard-large"));
  EXPECT_EQ(tiny.name(), "tiny");
  EXPECT_EQ(small.geometry().width, 120);
  EXPECT_EQ(small.geometry().height, 100);
  EXPECT_DOUBLE_EQ(small.geometry().resolution, 0.05);
  EXPECT_EQ(large.geometry().width, 200);
  EXPECT_EQ(large.geometry().height, 250);
  EXPECT_DOUBLE_EQ(large.geometry().resolution, 0.10);
  EXPECT_EQ(small.sensor().type, SensorType::Pinhole);
  EXPECT_EQ(small.sensor().width, 424);
  EXPECT_EQ(large.sensor().type, SensorType::Ring);
  EXPECT_DOUBLE_EQ(large.sensor().range, 10.0);
  EXPECT_EQ(large.profile(), Profile::Large);
  EXPECT_DOUBLE_EQ(large.gaits()[0].max_speed, 0.25);
  EXPECT_DOUBLE_EQ(large.gaits()[1].max_speed, 0.0625);
  ASSERT_EQ(small.tours().size(), 2u);
  EXPECT_EQ(small.tour("tour1").points.size(), 5u);
  EXPECT_EQ(small.tour("tour2").points.size(), 20u);
  EXPECT_THROW((void)small.tour("nope"), InvalidInput);
  // Every tour point of every world is valid and reachable from the tour's first point.
  for (const World* w : {&tiny, &small, &large})
    for (const Tour& t : w->tours())
      for (const Position2& p : t.points) {
        EXPECT_TRUE(w->isValidRobotPosition(p)) << w->name() << " " << t.name;
        EXPECT_TRUE(reachable(*w, t.points.front(), p)) << w->name() << " " << t.name;
      }
  // courtyard-large has obstacles taller than obstacle_roughness; the small worlds have none.
  EXPECT_GT((large.passability() < 0.5f).count(), 1000);
  EXPECT_EQ((small.passability() < 0.5f).count(), 0);
}

TEST(World, CourtyardSmallHasThePapersTourSituations) {
  const World w = World::load(worldDir("courtyard-small"));
  const Tour& t = w.tour("tour1");
  const GridGeometry& g = w.geometry();
  const int turf_green = 2, turf_brown = 3;
  auto idAt = [&](const Position2& p) {
    const CellIndex c = g.cellOf(p);
    return w.terrainIds()(c.x(), c.y());
  };
  // Segment 2 (bottom-right → top-right): the straight route crosses green turf.
  int turf_cells = 0;
  for (double s = 0; s <= 1.0; s += 0.01)
    turf_cells += idAt(t.points[1] + s * (t.points[2] - t.points[1])) == turf_green;
  EXPECT_GT(turf_cells, 30);
  // ... the turf reaches the right image edge there (no way round on the right) ...
  EXPECT_EQ(idAt(Position2(5.99, 2.5)), turf_green);
  // ... and a way round on pavement exists on the left.
  for (double y = 0.8; y <= 4.2; y += 0.05) EXPECT_NE(idAt(Position2(3.4, y)), turf_green);
  // The top-left waypoint lies in brown turf.
  EXPECT_EQ(idAt(t.points[3]), turf_brown);
  // Terrain speeds of world-format.md's example.
  EXPECT_DOUBLE_EQ(w.terrains()[2].speed[0], 0.03);
  EXPECT_DOUBLE_EQ(w.terrains()[2].speed[1], 0.80);
  EXPECT_DOUBLE_EQ(w.terrains()[3].speed[1], 0.70);
  EXPECT_DOUBLE_EQ(w.speedNoise(), 0.05);
}

TEST(World, ImpliedParameters) {
  const World small = World::load(worldDir("courtyard-small"));
  const World large = World::load(worldDir("courtyard-large"));
  auto value = [](const World& w, const std::string& n) {
    for (const auto& [name, v] : w.impliedParameters())
      if (name == n) return v;
    return -1.0;
  };
  EXPECT_DOUBLE_EQ(value(small, "cell_size"), 0.05);
  EXPECT_DOUBLE_EQ(value(small, "robot_radius"), 0.25);
  EXPECT_DOUBLE_EQ(value(small, "sensor_range"), 2.5);
  EXPECT_DOUBLE_EQ(value(small, "v_max"), 0.05);
  EXPECT_DOUBLE_EQ(value(large, "cell_size"), 0.10);
  EXPECT_DOUBLE_EQ(value(large, "robot_radius"), 0.40);
  EXPECT_DOUBLE_EQ(value(large, "sensor_range"), 10.0);
  EXPECT_DOUBLE_EQ(value(large, "v_max"), 0.25);
  // They are all names the parameter table accepts.
  Parameters p(Profile::Small);
  for (const auto& [name, v] : large.impliedParameters()) EXPECT_NO_THROW(p.set(name, v));
}

TEST(World, ImagesAreFlippedOnceAndColourIsRgb) {
  // An asymmetric world saved and read back with plain OpenCV: row 0 of the files is the top.
  WorldSpec spec = test::exampleSpec();
  const World w = test::makeWorld(
      spec, 7, 5, 0.1, [](const Position2& p) { return 0.01 * p.y() + 0.002 * p.x(); },
      [](const Position2& p) { return p.x() > 0.5 ? 1 : 0; },
      [](int ix, int iy) {
        return Rgb8{std::uint8_t(10 * ix), std::uint8_t(20 * iy), 200};
      });
  BrokenTiny t;  // a scratch folder
  w.save(t.dir());
  const cv::Mat c = t.read("color.png"), e = t.read("elevation.png"), id = t.read("terrain.png");
  ASSERT_EQ(c.type(), CV_8UC3);
  ASSERT_EQ(e.type(), CV_16UC1);
  ASSERT_EQ(id.type(), CV_8UC1);
  for (int iy = 0; iy < 5; ++iy)
    for (int ix = 0; ix < 7; ++ix) {
      const int r = 4 - iy;
      const cv::Vec3b bgr = c.at<cv::Vec3b>(r, ix);
      EXPECT_EQ(bgr[2], 10 * ix);  // R
      EXPECT_EQ(bgr[1], 20 * iy);  // G
      EXPECT_EQ(bgr[0], 200);      // B
      EXPECT_EQ(e.at<std::uint16_t>(r, ix), std::lround(w.elevation()(ix, iy) / 0.001));
      EXPECT_EQ(id.at<std::uint8_t>(r, ix), ix >= 5 ? 1 : 0);
    }
  const World back = World::load(t.dir());
  for (int iy = 0; iy < 5; ++iy)
    for (int ix = 0; ix < 7; ++ix) {
      EXPECT_EQ(back.color(ix, iy), w.color(ix, iy));
      EXPECT_NEAR(back.elevation()(ix, iy), w.elevation()(ix, iy), 0.0005 + 1e-6);
      EXPECT_EQ(back.terrainIds()(ix, iy), w.terrainIds()(ix, iy));
    }
  // The preview files are written too.
  w.writeColorPreview(t.dir() / "p-color.png");
  w.writeTraversabilityPreview(t.dir() / "p-trav.png");
  EXPECT_EQ(t.read("p-color.png").cols, 7);
  EXPECT_FALSE(t.read("p-trav.png").empty());
}

TEST(World, NamesThatNeedQuotingSurviveSaveAndLoad) {
  // Names come from users' terrain-rules files; YAML syntax in them ("a: b, c", a leading digit,
  // "yes", quotes) once made World::save write a world.yaml that did not load.
  WorldSpec spec = test::exampleSpec();
  spec.name = "my world: test";
  spec.gaits[1].name = "tall, slow";
  spec.terrains[0].name = "turf: green, wet";
  spec.terrains[1].name = "yes";
  spec.tours.push_back({"1st \"tour\" {a}", {Position2(0.6, 0.6), Position2(1.4, 1.4)}});
  const World w = test::makeWorld(spec, 20, 20, 0.1, [](const Position2&) { return 0.0; });
  BrokenTiny t;  // a scratch folder
  w.save(t.dir());
  const World back = World::load(t.dir());
  EXPECT_EQ(back.name(), "my world: test");
  EXPECT_EQ(back.gaits()[1].name, "tall, slow");
  EXPECT_EQ(back.spec().terrains[0].name, "turf: green, wet");
  EXPECT_EQ(back.spec().terrains[1].name, "yes");
  EXPECT_DOUBLE_EQ(back.spec().terrains[0].speed[1], 1.0);
  ASSERT_EQ(back.tours().size(), 1u);
  EXPECT_EQ(back.tours()[0].name, "1st \"tour\" {a}");
}

TEST(World, DefaultsForOptionalKeys) {
  BrokenTiny t;
  YAML::Node& y = t.yaml();
  y.remove("start");
  y.remove("bounds");
  y.remove("speed_noise");
  y.remove("profile");
  y["images"] = YAML::Load("{color: color.png}");
  for (auto g : y["gaits"]) g.remove("turn_rate");
  t.saveYaml();
  const World w = World::load(t.dir());
  EXPECT_DOUBLE_EQ(w.speedNoise(), 0.0);
  EXPECT_DOUBLE_EQ(w.gaits()[0].turn_rate, 0.5);
  EXPECT_DOUBLE_EQ(w.gaits()[1].turn_rate, 0.5);
  EXPECT_EQ(w.profile(), Profile::Small);
  EXPECT_DOUBLE_EQ(w.bounds().xmin, 0.0);
  EXPECT_DOUBLE_EQ(w.bounds().ymin, 0.0);
  EXPECT_NEAR(w.bounds().xmax, 2.5, 1e-12);
  EXPECT_NEAR(w.bounds().ymax, 2.0, 1e-12);
  // Start: the valid position nearest the image centre (1.25, 1.0) — all of tiny's interior is
  // valid, so it is a cell touching the centre; yaw 0.
  EXPECT_LE((w.start().position - Position2(1.25, 1.0)).norm(), 0.5 * 0.05 * std::sqrt(2.0) + 1e-9);
  EXPECT_TRUE(w.isValidRobotPosition(w.start().position));
  EXPECT_DOUBLE_EQ(w.start().yaw, 0.0);
}

TEST(World, GeometricPassabilityAndValidPositions) {
  // A 0.30 m box (above ρ = 0.25) and a 0.20 m step (below it) on a 2 m × 2 m plane.
  auto z = [](const Position2& p) {
    if (p.x() > 1.0 && p.x() < 1.2 && p.y() > 1.0 && p.y() < 1.2) return 0.30;
    if (p.x() < 0.5) return 0.20;
    return 0.0;
  };
  const World w = test::makeWorld(test::exampleSpec(), 40, 40, 0.05, z);
  const GridGeometry& g = w.geometry();
  for (int iy = 0; iy < 40; ++iy)
    for (int ix = 0; ix < 40; ++ix) {
      const Position2 p = g.center(ix, iy);
      // Eq. 7–9 on the analytic elevation: a step above 0.25 m to an 8-neighbour (the box's
      // rim and the cells around it; its flat 2 × 2 top and the 0.2 m step are passable).
      bool obstacle = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (g.contains(ix + dx, iy + dy) && std::abs(z(g.center(ix + dx, iy + dy)) - z(p)) > 0.25)
            obstacle = true;
      EXPECT_EQ(w.passability()(ix, iy) < 0.5f, obstacle) << ix << "," << iy;
      // Valid: the disc (cell centres within 0.25 m) stays inside and avoids obstacle cells.
      bool valid = true;
      for (int jy = 0; jy < 40 + 12 && valid; ++jy)
        for (int jx = -6; jx < 46; ++jx) {
          const int ky = jy - 6;
          const double d2 = std::pow((jx - ix) * 0.05, 2) + std::pow((ky - iy) * 0.05, 2);
          if (d2 > 0.25 * 0.25 + 1e-12) continue;
          if (jx < 0 || ky < 0 || jx >= 40 || ky >= 40 || w.passability()(jx, ky) < 0.5f) {
            valid = false;
            break;
          }
        }
      EXPECT_EQ(w.validPositions()(ix, iy) > 0.5f, valid) << ix << "," << iy;
    }
  EXPECT_FALSE(w.isValidRobotPosition(Position2(-0.1, 1.0)));
  EXPECT_FALSE(w.isValidRobotPosition(Position2(0.1, 1.0)));   // disc leaves the image
  EXPECT_TRUE(w.isValidRobotPosition(Position2(0.3, 1.0)));    // on the 0.2 m step
  EXPECT_FALSE(w.isValidRobotPosition(Position2(0.95, 1.1)));  // next to the box
  EXPECT_DOUBLE_EQ(w.speedAt(0, Position2(0.3, 0.3)), 0.05);
  EXPECT_DOUBLE_EQ(w.speedAt(1, Position2(0.3, 0.3)), 0.0125);
  EXPECT_DOUBLE_EQ(w.speedAt(0, Position2(-1, 0.3)), 0.0);  // outside
}

TEST(World, AStepOfExactlyTheObstacleRoughnessIsPassable) {
  // world-format.md: an obstacle is a cell whose step to a neighbour *exceeds* ρ_obstacle. A step
  // of exactly 250 elevation.png units at elevation_scale 0.001 is 0.25 m = ρ, so it is passable
  // at every base level; the elevations are stored as float32, whose rounding made such a step
  // exceed ρ at about one base level in ten (e.g. 0.002 m → 0.252 m). One unit more is an obstacle.
  for (int base = 0; base < 400; ++base)
    for (const int units : {250, 251}) {
      auto z = [&](const Position2& p) { return (p.x() < 0.25 ? base : base + units) * 0.001; };
      WorldSpec spec = test::exampleSpec();
      spec.robot.footprint_radius = 0.0;
      const World w = test::makeWorld(spec, 10, 4, 0.05, z);
      EXPECT_EQ((w.passability() < 0.5f).count(), units == 250 ? 0 : 8)
          << "step of " << units << " units above " << base << " units";
    }
}

TEST(World, ObstacleRoughnessComesFromTheWorldParameters) {
  BrokenTiny t;
  // A 0.1 m bump: passable at the default ρ = 0.25, an obstacle at ρ = 0.05.
  cv::Mat e = t.read("elevation.png");
  e.at<std::uint16_t>(5, 45) = 100;  // (2.275, 1.725): away from start and tour
  t.write("elevation.png", e);
  EXPECT_EQ((World::load(t.dir()).passability() < 0.5f).count(), 0);
  t.yaml()["parameters"] = YAML::Load("{obstacle_roughness: 0.05}");
  t.saveYaml();
  const World w = World::load(t.dir());
  EXPECT_DOUBLE_EQ(w.obstacleRoughness(), 0.05);
  EXPECT_EQ((w.passability() < 0.5f).count(), 9);
  EXPECT_DOUBLE_EQ(World::load(t.dir(), 0.25).obstacleRoughness(), 0.25);
  // An unknown parameter name in parameters: is an error naming it.
  t.yaml()["parameters"] = YAML::Load("{no_such_parameter: 1}");
  t.saveYaml();
  EXPECT_THROW((void)World::load(t.dir()), InvalidConfig);
}

TEST(World, ErrorMismatchedImageSizes) {
  BrokenTiny t;
  cv::Mat id = t.read("terrain.png");
  t.write("terrain.png", id(cv::Rect(0, 0, id.cols - 1, id.rows)).clone());
  expectInvalid(t.dir(), {"image sizes differ", "terrain.png 49x40", "color.png 50x40"});
}

TEST(World, ErrorTerrainValueWithoutId) {
  BrokenTiny t;
  cv::Mat id = t.read("terrain.png");
  id.at<std::uint8_t>(3, 4) = 99;
  t.write("terrain.png", id);
  expectInvalid(t.dir(), {"terrain.png", "value 99", "column 4, row 3", "no terrain id"});
}

TEST(World, ErrorTerrainWithoutSpeedForEveryGait) {
  BrokenTiny t;
  t.yaml()["terrains"][1]["speed"].remove("tall");
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "turf-green", "no speed for gait 'tall'"});
}

TEST(World, ErrorMissingRequiredKey) {
  for (const char* key : {"name", "resolution", "origin", "elevation_scale", "elevation_offset",
                          "gaits", "terrains", "robot"}) {
    BrokenTiny t;
    t.yaml().remove(key);
    t.saveYaml();
    expectInvalid(t.dir(), {"world.yaml", "missing required key '" + std::string(key) + "'"});
  }
  for (const char* key : {"footprint_radius", "sensor"}) {
    BrokenTiny t;
    t.yaml()["robot"].remove(key);
    t.saveYaml();
    expectInvalid(t.dir(), {"world.yaml", "missing required key 'robot." + std::string(key) + "'"});
  }
  BrokenTiny t;
  t.yaml()["robot"]["sensor"].remove("range");
  t.saveYaml();
  expectInvalid(t.dir(), {"missing required key 'robot.sensor.range'"});
}

TEST(World, ErrorPalettedTerrainPng) {
  BrokenTiny t;
  writePalettedPng(t.dir() / "terrain.png", t.read("terrain.png"));
  // OpenCV itself would decode it as 3-channel colour: the header decides.
  ASSERT_EQ(t.read("terrain.png").channels(), 3);
  expectInvalid(t.dir(), {"terrain.png", "8-bit single-channel", "paletted"});
}

TEST(World, ErrorColourTerrainPng) {
  BrokenTiny t;
  cv::Mat id = t.read("terrain.png"), rgb;
  cv::Mat planes[] = {id, id, id};
  cv::merge(planes, 3, rgb);
  t.write("terrain.png", rgb);
  expectInvalid(t.dir(), {"terrain.png", "8-bit single-channel", "8-bit RGB"});
}

TEST(World, ErrorEightBitElevationPng) {
  BrokenTiny t;
  cv::Mat e = t.read("elevation.png"), e8;
  e.convertTo(e8, CV_8U);
  t.write("elevation.png", e8);
  expectInvalid(t.dir(), {"elevation.png", "16-bit single-channel", "8-bit grayscale"});
}

TEST(World, ErrorStartNotValid) {
  BrokenTiny t;
  t.yaml()["start"]["x"] = 0.1;  // footprint leaves the image
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "start", "not a valid robot position"});
  t.yaml()["start"]["x"] = 7.0;
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "start", "outside the images"});
}

TEST(World, TheDigestFollowsTheFilesOfTheWorld) {
  BrokenTiny t;
  const std::string d = World::load(t.dir()).digest();
  EXPECT_EQ(d.rfind("crc32:", 0), 0u) << d;
  EXPECT_EQ(d.size(), 6u + 8u) << d;
  EXPECT_EQ(World::load(t.dir()).digest(), d);  // the same files, the same digest
  // A speed edited in world.yaml, then a pixel of an image.
  t.yaml()["terrains"][1]["speed"]["tall"] = 0.4;
  t.saveYaml();
  const std::string edited = World::load(t.dir()).digest();
  EXPECT_NE(edited, d);
  cv::Mat c = t.read("color.png");
  c.at<cv::Vec3b>(0, 0)[0] ^= 1;
  t.write("color.png", c);
  EXPECT_NE(World::load(t.dir()).digest(), edited);
}

TEST(World, ErrorBoundsOutsideTheImages) {
  // tiny's images cover x 0 to 2.5 and y 0 to 2 m.
  BrokenTiny t;
  t.yaml()["bounds"] = YAML::Load("[100, 100, 110, 110]");
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "'bounds' [100, 100, 110, 110] lie outside the images",
                          "x 0 to 2.5", "y 0 to 2 m"});
  t.yaml()["bounds"] = YAML::Load("[2.5, 0, 4, 2]");  // touches the edge only
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "lie outside the images"});
  // Bounds reaching beyond the images are allowed: the cells inside both count.
  t.yaml()["bounds"] = YAML::Load("[2, -1, 4, 1]");
  t.saveYaml();
  EXPECT_DOUBLE_EQ(World::load(t.dir()).bounds().xmax, 4.0);
}

TEST(World, ErrorTourPointNotValid) {
  BrokenTiny t;
  t.yaml()["tours"]["tour1"][1] = YAML::Load("[2.45, 1.0]");
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "tour tour1 point 1", "not a valid robot position"});
}

TEST(World, ErrorRingSensorWithPinholeKeys) {
  BrokenTiny t;
  t.yaml()["robot"]["sensor"]["type"] = "ring";
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "ring sensor has pinhole-only keys", "hfov_deg", "width"});
  for (const char* k : {"hfov_deg", "vfov_deg", "width", "height", "pitch_deg"})
    t.yaml()["robot"]["sensor"].remove(k);
  t.saveYaml();
  EXPECT_EQ(World::load(t.dir()).sensor().type, SensorType::Ring);
}

TEST(World, ErrorUnknownKeyButExtraIsAllowed) {
  BrokenTiny t;
  t.yaml()["extra"] = YAML::Load("{author: test, notes: [1, 2]}");
  t.saveYaml();
  const World w = World::load(t.dir());
  EXPECT_EQ(w.spec().extra["author"].as<std::string>(), "test");
  t.yaml()["colour"] = "oops";
  t.saveYaml();
  expectInvalid(t.dir(), {"world.yaml", "unknown key 'colour'"});
  t.yaml().remove("colour");
  t.yaml()["robot"]["footprint_radus"] = 0.3;
  t.saveYaml();
  expectInvalid(t.dir(), {"unknown key 'robot.footprint_radus'"});
  t.yaml()["robot"].remove("footprint_radus");
  t.saveYaml();
  // A list as a key is bad input naming the file, not yaml-cpp's "bad conversion" (exit 1).
  std::ofstream(t.dir() / "world.yaml", std::ios::app) << "? [a, b]\n: 1\n";
  expectInvalid(t.dir(), {"world.yaml", "a key is a list or map, not a name"});
  t.saveYaml();
  t.yaml()["tours"][YAML::Load("[x]")] = YAML::Load("[[0.5, 0.5]]");
  t.saveYaml();
  expectInvalid(t.dir(), {"a key under 'tours' is a list or map, not a name"});
}

TEST(World, ErrorRepeatedKey) {
  // yaml-cpp keeps both entries of a repeated key and world["resolution"] returns the first, so
  // a second `resolution: 0.1` added below the first was silently ignored. YAML keys are unique.
  {
    BrokenTiny t;
    std::ofstream(t.dir() / "world.yaml", std::ios::app) << "resolution: 0.1\n";
    expectInvalid(t.dir(), {"world.yaml", "key 'resolution' appears twice"});
  }
  {
    BrokenTiny t;
    t.saveYaml();
    std::string text;
    {
      std::ifstream in(t.dir() / "world.yaml");
      text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const std::string key = "footprint_radius: 0.25";
    const std::size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos) << text;
    text.insert(at + key.size(), "\n  footprint_radius: 0.3");
    std::ofstream(t.dir() / "world.yaml") << text;
    expectInvalid(t.dir(), {"world.yaml", "key 'robot.footprint_radius' appears twice"});
  }
  {
    BrokenTiny t;
    t.saveYaml();
    std::ofstream(t.dir() / "world.yaml", std::ios::app)
        << "parameters: {obstacle_roughness: 0.2, obstacle_roughness: 0.3}\n";
    expectInvalid(t.dir(), {"world.yaml", "key 'parameters.obstacle_roughness' appears twice"});
  }
}

TEST(World, ErrorTruncatedOrCorruptPng) {
  // libpng would print "libpng error: ..." on stderr beside our line: the chunk walk names the
  // fault before OpenCV decodes the file.
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  {
    BrokenTiny t;
    const std::string b = bytes(t.dir() / "color.png");
    ASSERT_GT(b.size(), 100u);
    std::ofstream(t.dir() / "color.png", std::ios::binary) << b.substr(0, b.size() / 2);
    expectInvalid(t.dir(), {"color.png", "truncated PNG"});
  }
  {
    BrokenTiny t;
    std::string b = bytes(t.dir() / "color.png");
    const std::size_t idat = b.find("IDAT");
    ASSERT_NE(idat, std::string::npos);
    b[idat + 10] = static_cast<char>(b[idat + 10] ^ 0x5A);  // a byte of the compressed data
    std::ofstream(t.dir() / "color.png", std::ios::binary) << b;
    expectInvalid(t.dir(), {"color.png", "corrupt PNG", "IDAT"});
  }
}

TEST(World, ErrorImagesWhoseDataFallShortOfTheirHeader) {
  // Whole chunks, valid CRCs, but less image data than the header's size: libpng printed
  // "libpng error: Not enough image data" beside our line, and beyond OpenCV's pixel limit
  // (2^30) imdecode threw cv::Exception, an internal error (exit 1).
  for (const std::uint32_t side : {200u, 40000u}) {
    BrokenTiny t;
    writeShortPng(t.dir() / "color.png", side, side, 8, 2);
    writeShortPng(t.dir() / "elevation.png", side, side, 16, 0);
    writeShortPng(t.dir() / "terrain.png", side, side, 8, 0);
    testing::internal::CaptureStderr();
    expectInvalid(t.dir(), {"color.png", "cannot decode",
                            std::to_string(side) + " x " + std::to_string(side)});
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(err, "") << "side " << side;
  }
}

TEST(World, ErrorMissingFilesAndBadValues) {
  {
    BrokenTiny t;
    fs::remove(t.dir() / "color.png");
    expectInvalid(t.dir(), {"color.png", "missing"});
  }
  {
    BrokenTiny t;
    std::ofstream(t.dir() / "world.yaml") << "name: [unclosed\n";
    expectInvalid(t.dir(), {"world.yaml", "malformed YAML"});
  }
  {
    BrokenTiny t;
    t.yaml()["resolution"] = "fine";
    t.saveYaml();
    expectInvalid(t.dir(), {"world.yaml", "'resolution' = 'fine' is not a number"});
  }
  {
    BrokenTiny t;
    t.yaml()["terrains"][0]["speed"]["fast"] = 1.5;
    t.saveYaml();
    expectInvalid(t.dir(), {"not a fraction in [0, 1]"});
  }
  expectInvalid("/nonexistent/world", {"/nonexistent/world", "does not exist"});
}

}  // namespace
}  // namespace travex::robot
