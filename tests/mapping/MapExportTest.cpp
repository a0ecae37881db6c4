// The exports for other tools (PLY, ROS map_server PGM + YAML, OctoMap .bt) read back with
// independent parsers: a hand-written PLY/PGM reader, yaml-cpp, OctoMap's OcTree::readBinary.

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/RunTravex.hpp"
#include "travex/core/Error.hpp"
#include "travex/mapping/ColorOctree.hpp"
#include "travex/mapping/ElevationGrid.hpp"
#include "travex/mapping/MapExport.hpp"

namespace travex::mapping {
namespace {

namespace fs = std::filesystem;
using test::slurp;
using test::TempDir;

/// A 6 × 4 grid of 0.5 m cells at (1, −2): a flat floor at 0.2 m with a 0.5 m step up in column
/// ix = 4 (rough: obstacles on both sides of the edge), row iy = 3 unknown, colours red except
/// a white cell (1, 0) and a colourless cell (2, 1).
ElevationGrid makeGrid() {
  GridGeometry g;
  g.resolution = 0.5;
  g.origin = Position2(1.0, -2.0);
  g.width = 6;
  g.height = 4;
  ElevationGrid grid(g, ElevationGridOptions{});
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 6; ++ix) {
      const Position2 c = g.center(ix, iy);
      const double z = ix >= 4 ? 0.7 : 0.2;
      const Rgb8 red{200, 30, 20}, white{255, 255, 255};
      const Rgb8* color = (ix == 1 && iy == 0) ? &white : &red;
      if (ix == 2 && iy == 1) color = nullptr;
      EXPECT_TRUE(grid.addPoint(Eigen::Vector3d(c.x(), c.y(), z), 1e-4f, color, 0.0));
    }
  grid.endCloud();
  grid.updatePassability(0.1);
  return grid;
}

struct Ply {
  std::vector<std::string> header;  ///< lines up to end_header
  std::string body;
};

Ply readPly(const fs::path& file) {
  const std::string all = slurp(file);
  const std::string end = "end_header\n";
  const std::size_t at = all.find(end);
  Ply p;
  if (at == std::string::npos) return p;
  std::istringstream h(all.substr(0, at + end.size()));
  for (std::string line; std::getline(h, line);) p.header.push_back(line);
  p.body = all.substr(at + end.size());
  return p;
}

float floatLE(const std::string& s, std::size_t at) {
  std::uint32_t u = 0;
  for (int k = 0; k < 4; ++k) u |= std::uint32_t{static_cast<unsigned char>(s[at + k])} << (8 * k);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

TEST(MapExport, PlyHasOnlyAVertexElementWithOneColouredPointPerKnownCell) {
  TempDir tmp("travex-export");
  const ElevationGrid grid = makeGrid();
  const fs::path file = tmp.path() / "map.ply";
  const PlyExportStats s = writeGridPly(grid, file, Eigen::Vector3d(636856.0, 849049.0, 0.0));
  EXPECT_EQ(s.points, 18u);
  EXPECT_EQ(s.uncolored, 1u);

  const Ply ply = readPly(file);
  ASSERT_GE(ply.header.size(), 3u);
  EXPECT_EQ(ply.header.front(), "ply");
  EXPECT_EQ(ply.header[1], "format binary_little_endian 1.0");
  EXPECT_EQ(ply.header.back(), "end_header");
  std::vector<std::string> elements, properties;
  for (const auto& l : ply.header) {
    if (l.rfind("element ", 0) == 0) elements.push_back(l);
    if (l.rfind("property ", 0) == 0) properties.push_back(l);
    EXPECT_EQ(l.find("camera"), std::string::npos) << l;
  }
  EXPECT_EQ(elements, std::vector<std::string>{"element vertex 18"});
  EXPECT_EQ(properties, (std::vector<std::string>{"property float x", "property float y",
                                                  "property float z", "property uchar red",
                                                  "property uchar green", "property uchar blue"}));
  bool origin_comment = false;
  for (const auto& l : ply.header)
    origin_comment |= l.rfind("comment local_origin 636856 849049 0", 0) == 0;
  EXPECT_TRUE(origin_comment);

  // Body: exactly 18 records of 15 bytes, in linear cell order.
  ASSERT_EQ(ply.body.size(), 18u * 15u);
  const GridGeometry& g = grid.geometry();
  std::size_t k = 0;
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 6; ++ix, ++k) {
      SCOPED_TRACE(::testing::Message() << "cell " << ix << "," << iy);
      const std::size_t at = k * 15;
      EXPECT_FLOAT_EQ(floatLE(ply.body, at), static_cast<float>(g.center(ix, iy).x()));
      EXPECT_FLOAT_EQ(floatLE(ply.body, at + 4), static_cast<float>(g.center(ix, iy).y()));
      EXPECT_NEAR(floatLE(ply.body, at + 8), ix >= 4 ? 0.7 : 0.2, 1e-6);
      const auto r = static_cast<unsigned char>(ply.body[at + 12]);
      const auto gr = static_cast<unsigned char>(ply.body[at + 13]);
      const auto b = static_cast<unsigned char>(ply.body[at + 14]);
      if (ix == 1 && iy == 0) {
        EXPECT_EQ(r + gr + b, 3 * 255);  // white is a colour
      } else if (ix == 2 && iy == 1) {
        EXPECT_EQ(r, kPlyUncoloredGrey);
        EXPECT_EQ(gr, kPlyUncoloredGrey);
        EXPECT_EQ(b, kPlyUncoloredGrey);
      } else {
        EXPECT_EQ(r, 200);
        EXPECT_EQ(gr, 30);
        EXPECT_EQ(b, 20);
      }
    }
}

/// A P5 PGM: width, height, max value and the pixels, row 0 first.
struct Pgm {
  int width = 0, height = 0, maxval = 0;
  std::string pixels;
};

Pgm readPgm(const fs::path& file) {
  const std::string all = slurp(file);
  std::istringstream in(all);
  std::string magic;
  in >> magic;
  EXPECT_EQ(magic, "P5");
  Pgm p;
  int* fields[3] = {&p.width, &p.height, &p.maxval};
  for (int* f : fields) {
    in >> std::ws;
    while (in.peek() == '#') {  // comment lines
      std::string skip;
      std::getline(in, skip);
      in >> std::ws;
    }
    in >> *f;
  }
  in.get();  // the single whitespace after maxval
  p.pixels = all.substr(static_cast<std::size_t>(in.tellg()));
  return p;
}

TEST(MapExport, MapServerPgmAndYamlClassifyCellsAsMapServerReadsThem) {
  TempDir tmp("travex-export");
  const ElevationGrid grid = makeGrid();
  const MapServerExportStats s =
      writeMapServerMap(grid, tmp.path() / "map.yaml", Eigen::Vector3d(10.0, 20.0, 0.0));
  ASSERT_TRUE(fs::exists(tmp.path() / "map.pgm"));

  const YAML::Node y = YAML::LoadFile((tmp.path() / "map.yaml").string());
  EXPECT_EQ(y["image"].as<std::string>(), "map.pgm");
  EXPECT_EQ(y["mode"].as<std::string>(), "trinary");
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.5);
  ASSERT_EQ(y["origin"].size(), 3u);
  EXPECT_DOUBLE_EQ(y["origin"][0].as<double>(), 1.0);
  EXPECT_DOUBLE_EQ(y["origin"][1].as<double>(), -2.0);
  EXPECT_DOUBLE_EQ(y["origin"][2].as<double>(), 0.0);
  EXPECT_EQ(y["negate"].as<int>(), 0);
  const double occ_t = y["occupied_thresh"].as<double>(), free_t = y["free_thresh"].as<double>();
  EXPECT_DOUBLE_EQ(occ_t, 0.65);
  EXPECT_DOUBLE_EQ(free_t, 0.196);

  const Pgm pgm = readPgm(tmp.path() / "map.pgm");
  ASSERT_EQ(pgm.width, 6);
  ASSERT_EQ(pgm.height, 4);
  EXPECT_EQ(pgm.maxval, 255);
  ASSERT_EQ(pgm.pixels.size(), 24u);
  EXPECT_EQ(s.width, 6);
  EXPECT_EQ(s.height, 4);
  // Columns 3 and 4 straddle the 0.5 m step (roughness 0.5 > 0.1): obstacles; row iy = 3 unknown.
  EXPECT_EQ(s.unknown, 6u);
  EXPECT_EQ(s.occupied, 6u);
  EXPECT_EQ(s.free, 12u);
  const Layer& pass = grid.passability();
  for (int row = 0; row < 4; ++row)
    for (int ix = 0; ix < 6; ++ix) {
      const int iy = 3 - row;  // row 0 = the top
      SCOPED_TRACE(::testing::Message() << "cell " << ix << "," << iy);
      const int grey = static_cast<unsigned char>(pgm.pixels[row * 6 + ix]);
      // map_server's trinary reading with negate 0.
      const double p = (255.0 - grey) / 255.0;
      const bool occupied = p > occ_t, free = p < free_t;
      const float pi = pass(ix, iy);
      if (std::isnan(pi)) {
        EXPECT_EQ(grey, kPgmUnknown);
        EXPECT_FALSE(occupied || free);
      } else if (pi == 0.0f) {
        EXPECT_EQ(grey, kPgmOccupied);
        EXPECT_TRUE(occupied);
      } else {
        EXPECT_EQ(grey, kPgmFree);
        EXPECT_TRUE(free);
      }
      EXPECT_EQ(std::isnan(pi), iy == 3);
      if (iy < 3) {
        EXPECT_EQ(pi == 0.0f, ix == 3 || ix == 4);
      }
    }
}

TEST(MapExport, BtIsAnOcTreeWithTheColourTreesStructureAndOccupancy) {
  TempDir tmp("travex-export");
  ColorOctree octree(0.05);
  perception::ColoredCloud c;
  c.sensor_origin = {0.5, 0.5, 1.0};
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      c.points.emplace_back(0.025 + 0.05 * i, 0.025 + 0.05 * j, 0.01);
      c.colors.push_back(Rgb8{200, 30, 20});
    }
  octree.insertCloud(c, -1.0, false);
  const fs::path file = tmp.path() / "octomap.bt";
  const BtExportStats s = writeOccupancyBt(octree, file);

  // OctoMap's header and id as every .bt in the wild has them.
  std::ifstream in(file, std::ios::binary);
  std::string first, id;
  std::getline(in, first);
  EXPECT_EQ(first.rfind("# Octomap OcTree binary file", 0), 0u) << first;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("id ", 0) == 0) {
      id = line.substr(3);
      break;
    }
  EXPECT_EQ(id, "OcTree");

  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(file.string()));
  EXPECT_DOUBLE_EQ(tree.getResolution(), 0.05);
  EXPECT_EQ(tree.size(), octree.nodeCount());
  EXPECT_EQ(s.nodes, octree.nodeCount());
  std::size_t occupied = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it)
    occupied += tree.isNodeOccupied(*it);
  EXPECT_EQ(occupied, s.occupied_leaves);
  EXPECT_GE(occupied, 400u);  // every floor point's voxel (free space above is not occupied)
  for (const auto& p : c.points) {
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z());
    ASSERT_NE(n, nullptr);
    EXPECT_TRUE(tree.isNodeOccupied(n));
  }
  const octomap::OcTreeNode* above = tree.search(0.5, 0.5, 0.5);
  ASSERT_NE(above, nullptr);
  EXPECT_FALSE(tree.isNodeOccupied(above));
  // Nothing else left in the folder (no scratch or temporary files).
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(tmp.path())) names.push_back(e.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"octomap.bt"});
}

TEST(MapExport, UnwritableDestinationsAreInvalidInputAndLeaveNothing) {
  TempDir tmp("travex-export");
  const ElevationGrid grid = makeGrid();
  test::writeFile(tmp.path() / "plain", "a file, not a folder");
  const fs::path bad = tmp.path() / "plain" / "sub";
  EXPECT_THROW(writeGridPly(grid, bad / "map.ply", Eigen::Vector3d::Zero()), InvalidInput);
  EXPECT_THROW(writeMapServerMap(grid, bad / "map.yaml", Eigen::Vector3d::Zero()), InvalidInput);
  EXPECT_THROW(writeOccupancyBt(ColorOctree(0.05), bad / "octomap.bt"), InvalidInput);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(tmp.path())) names.push_back(e.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"plain"});
}

}  // namespace
}  // namespace travex::mapping
