// `travex map` end to end: the built executable (TRAVEX_EXE) on real and on broken inputs.

#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tools/RunTravex.hpp"
#include "travex/mapping/GridIO.hpp"
#include "travex/perception/BagReader.hpp"
#include "travex/perception/CloudSource.hpp"

namespace travex {
namespace {

namespace fs = std::filesystem;

using test::lineCount;
using test::RunResult;
using test::slurp;
using test::TempDir;
using test::writeFile;

/// Runs `travex map ARGS`.
RunResult travexMap(std::vector<std::string> args) {
  args.insert(args.begin(), "map");
  return test::runTravex(args);
}

const std::string kMilk =
    std::string(TRAVEX_SHARED_DATA) + "/pcl_rgbd/milk_cartoon_all_small_clorox.pcd";
// Optical frame (x right, y down, z forward) → z-up map (x forward, y left, z up), 1 m high.
const std::string kPose = "0,0,1,0.5,-0.5,0.5,-0.5";

TEST(MapCommand, MapsARealFrameIntoAZUpGridAndAReadableOctree) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  TempDir tmp("travex-map");
  const fs::path out = tmp.path() / "map";
  const RunResult r = travexMap({kMilk, "--pose", kPose, "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;

  // The transformed points' z range, computed here from the file and the pose.
  const perception::ColoredCloud cloud = perception::readCloud(kMilk);
  const Eigen::Quaterniond q(0.5, -0.5, 0.5, -0.5);
  double zmin = INFINITY, zmax = -INFINITY;
  std::size_t valid = 0;
  for (const auto& p : cloud.points) {
    if (!p.allFinite()) continue;
    const double z = (q * p).z() + 1.0;
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
    ++valid;
  }
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  for (const char* key :
       {"inputs", "points_in", "points_used", "points_rejected", "local_origin", "resolution",
        "cells_known", "area_known_m2", "elevation_min", "elevation_max", "passable_fraction",
        "octree_nodes", "time_s", "parameters"})
    EXPECT_TRUE(s.contains(key)) << key;
  for (const char* key : {"nan", "no_return", "range", "outlier"})
    EXPECT_TRUE(s["points_rejected"].contains(key)) << key;
  EXPECT_EQ(s["points_in"].get<std::size_t>(), 307200u);
  EXPECT_EQ(s["points_rejected"]["nan"].get<std::size_t>(), 307200u - valid);
  EXPECT_EQ(s["points_used"].get<std::size_t>(), valid);  // no range crop without --max-range
  EXPECT_EQ(s["local_origin"], nlohmann::json({0.0, 0.0, 0.0}));
  EXPECT_DOUBLE_EQ(s["resolution"].get<double>(), 0.05);
  EXPECT_GT(s["cells_known"].get<int>(), 100);
  EXPECT_NEAR(s["area_known_m2"].get<double>(), s["cells_known"].get<double>() * 0.0025, 1e-9);
  EXPECT_NEAR(s["elevation_min"].get<double>(), zmin, 0.05);
  EXPECT_NEAR(s["elevation_max"].get<double>(), zmax, 0.05);
  // cells_known, passable_fraction and the elevation range, counted here from the written
  // grid/grid.tif: known = finite elevation, passable = passability 1 (cli.md).
  const mapping::LoadedGrid grid = mapping::loadGrid(out / "grid");
  const Layer& g_elev = grid.layer("elevation");
  const Layer& g_pass = grid.layer("passability");
  std::size_t g_known = 0, g_passable = 0;
  double g_zmin = INFINITY, g_zmax = -INFINITY;
  for (Eigen::Index i = 0; i < g_elev.size(); ++i) {
    const float e = g_elev.data()[i];
    if (!std::isfinite(e)) continue;
    ++g_known;
    g_passable += g_pass.data()[i] == 1.0f;
    g_zmin = std::min<double>(g_zmin, e);
    g_zmax = std::max<double>(g_zmax, e);
  }
  ASSERT_GT(g_known, 0u);
  EXPECT_EQ(s["cells_known"].get<std::size_t>(), g_known);
  EXPECT_GT(g_passable, 0u);       // the floor …
  EXPECT_LT(g_passable, g_known);  // … and the objects on it
  EXPECT_DOUBLE_EQ(s["passable_fraction"].get<double>(),
                   static_cast<double>(g_passable) / static_cast<double>(g_known));
  EXPECT_DOUBLE_EQ(s["elevation_min"].get<double>(), g_zmin);
  EXPECT_DOUBLE_EQ(s["elevation_max"].get<double>(), g_zmax);

  // grid/: a GeoTIFF and its YAML side file as cli.md lists them.
  ASSERT_TRUE(fs::exists(out / "grid" / "grid.tif"));
  const YAML::Node y = YAML::LoadFile((out / "grid" / "grid.yaml").string());
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.05);
  EXPECT_EQ(y["local_origin"].size(), 3u);
  std::vector<std::string> layers;
  for (const auto& l : y["layers"]) layers.push_back(l.as<std::string>());
  for (const char* l :
       {"elevation", "elevation_variance", "color_r", "passability", "descriptor_8"})
    EXPECT_NE(std::find(layers.begin(), layers.end(), l), layers.end()) << l;
  bool png = false;
  for (const auto& e : fs::directory_iterator(out)) png |= e.path().extension() == ".png";
  EXPECT_TRUE(png);

  // octomap.ot is an OctoMap colour octree that OctoMap reads back.
  std::unique_ptr<octomap::AbstractOcTree> tree(
      octomap::AbstractOcTree::read((out / "octomap.ot").string()));
  ASSERT_TRUE(tree);
  auto* color = dynamic_cast<octomap::ColorOcTree*>(tree.get());
  ASSERT_NE(color, nullptr) << tree->getTreeType();
  EXPECT_DOUBLE_EQ(color->getResolution(), 0.05);
  EXPECT_EQ(color->size(), s["octree_nodes"].get<std::size_t>());
  // The nearest valid pixel's point is occupied in the octree.
  const auto nearest = std::min_element(cloud.points.begin(), cloud.points.end(),
                                        [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                                          const double za = a.allFinite() ? a.z() : INFINITY;
                                          const double zb = b.allFinite() ? b.z() : INFINITY;
                                          return za < zb;
                                        });
  const Eigen::Vector3d pm = q * *nearest + Eigen::Vector3d(0, 0, 1);
  const octomap::OcTreeNode* node = color->search(pm.x(), pm.y(), pm.z());
  ASSERT_NE(node, nullptr);
  EXPECT_TRUE(color->isNodeOccupied(node));
}

// The exports for other tools read back and agree with summary.json and with grid/.
TEST(MapCommand, ExportsReadBackAndMatchTheSummaryAndTheGrid) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  TempDir tmp("travex-map");
  const fs::path out = tmp.path() / "map";
  const RunResult r = travexMap({kMilk, "--pose", kPose, "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;  // no library chatter on success
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  ASSERT_TRUE(s.contains("exports"));
  const auto& ex = s["exports"];
  const mapping::LoadedGrid grid = mapping::loadGrid(out / "grid");
  const Layer& elevation = grid.layer("elevation");
  const Layer& passability = grid.layer("passability");
  const std::size_t known = s["cells_known"].get<std::size_t>();

  // map.ply: a vertex element only, one vertex per known cell; PCL's reader gets the same.
  EXPECT_EQ(ex["cloud_ply"]["file"], "map.ply");
  EXPECT_EQ(ex["cloud_ply"]["points"].get<std::size_t>(), known);
  const std::string ply = slurp(out / "map.ply");
  const std::size_t end = ply.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = ply.substr(0, end);
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_EQ(header.find("camera"), std::string::npos) << header;
  std::size_t elements = 0;
  for (std::size_t at = header.find("\nelement "); at != std::string::npos;
       at = header.find("\nelement ", at + 1))
    ++elements;
  EXPECT_EQ(elements, 1u) << header;
  EXPECT_NE(header.find("\nelement vertex " + std::to_string(known) + "\n"), std::string::npos);
  EXPECT_EQ(ply.size() - end - 11, known * 15);  // float x y z, uchar r g b
  const perception::ColoredCloud cells = perception::readCloud((out / "map.ply").string());
  ASSERT_EQ(cells.size(), known);
  ASSERT_TRUE(cells.hasColor());
  for (const auto& p : cells.points) {
    const auto c = grid.geometry.cellAt(p.head<2>());
    ASSERT_TRUE(c);
    EXPECT_NEAR(p.z(), elevation((*c).x(), (*c).y()), 1e-5);
  }

  // map.yaml + map.pgm: map_server's keys; one pixel per cell, grey from passability.
  const YAML::Node y = YAML::LoadFile((out / "map.yaml").string());
  EXPECT_EQ(y["image"].as<std::string>(), "map.pgm");
  EXPECT_EQ(y["mode"].as<std::string>(), "trinary");
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.05);
  EXPECT_NEAR(y["origin"][0].as<double>(), grid.geometry.origin.x(), 1e-9);
  EXPECT_NEAR(y["origin"][1].as<double>(), grid.geometry.origin.y(), 1e-9);
  EXPECT_DOUBLE_EQ(y["origin"][2].as<double>(), 0.0);
  EXPECT_EQ(y["negate"].as<int>(), 0);
  EXPECT_DOUBLE_EQ(y["occupied_thresh"].as<double>(), 0.65);
  EXPECT_DOUBLE_EQ(y["free_thresh"].as<double>(), 0.196);
  const std::string pgm = slurp(out / "map.pgm");
  std::istringstream in(pgm);
  std::string magic, comment;
  int w = 0, h = 0, maxval = 0;
  in >> magic >> std::ws;
  if (in.peek() == '#') std::getline(in, comment);
  in >> w >> h >> maxval;
  in.get();
  EXPECT_EQ(magic, "P5");
  ASSERT_EQ(w, grid.geometry.width);
  ASSERT_EQ(h, grid.geometry.height);
  EXPECT_EQ(maxval, 255);
  const std::string px = pgm.substr(static_cast<std::size_t>(in.tellg()));
  ASSERT_EQ(px.size(), static_cast<std::size_t>(w) * h);
  std::size_t free = 0, occupied = 0, unknown = 0;
  for (int row = 0; row < h; ++row)
    for (int ix = 0; ix < w; ++ix) {
      const float pi = passability(ix, h - 1 - row);
      const int grey = static_cast<unsigned char>(px[static_cast<std::size_t>(row) * w + ix]);
      const int want = std::isnan(pi) ? 205 : pi == 1.0f ? 254 : 0;
      ASSERT_EQ(grey, want) << "pixel " << ix << "," << row;
      free += grey == 254;
      occupied += grey == 0;
      unknown += grey == 205;
    }
  EXPECT_EQ(free + occupied, known);
  EXPECT_GT(free, 0u);
  EXPECT_GT(occupied, 0u);
  EXPECT_EQ(ex["map_server"]["free"].get<std::size_t>(), free);
  EXPECT_EQ(ex["map_server"]["occupied"].get<std::size_t>(), occupied);
  EXPECT_EQ(ex["map_server"]["unknown"].get<std::size_t>(), unknown);
  EXPECT_NEAR(static_cast<double>(free) / known, s["passable_fraction"].get<double>(), 1e-12);

  // octomap.bt: an occupancy OcTree with the colour octree's structure and occupied leaves.
  octomap::OcTree bt(0.1);
  ASSERT_TRUE(bt.readBinary((out / "octomap.bt").string()));
  EXPECT_DOUBLE_EQ(bt.getResolution(), 0.05);
  EXPECT_EQ(bt.size(), s["octree_nodes"].get<std::size_t>());
  EXPECT_EQ(ex["octomap_bt"]["nodes"].get<std::size_t>(), bt.size());
  std::unique_ptr<octomap::AbstractOcTree> ot(
      octomap::AbstractOcTree::read((out / "octomap.ot").string()));
  auto* color = dynamic_cast<octomap::ColorOcTree*>(ot.get());
  ASSERT_NE(color, nullptr);
  std::size_t occ_bt = 0, occ_ot = 0;
  for (auto it = bt.begin_leafs(), e = bt.end_leafs(); it != e; ++it) {
    const bool occ = bt.isNodeOccupied(*it);
    occ_bt += occ;
    const octomap::ColorOcTreeNode* n = color->search(it.getKey(), it.getDepth());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(color->isNodeOccupied(n), occ);
  }
  for (auto it = color->begin_leafs(), e = color->end_leafs(); it != e; ++it)
    occ_ot += color->isNodeOccupied(*it);
  EXPECT_EQ(occ_bt, occ_ot);
  EXPECT_EQ(ex["octomap_bt"]["occupied_leaves"].get<std::size_t>(), occ_bt);
  EXPECT_GT(occ_bt, 100u);
}

// --bounds and --max-range crop; every record stays accounted for under one reason.
TEST(MapCommand, BoundsAndRangeCropAndCountEveryRecord) {
  if (!fs::exists(kMilk)) GTEST_SKIP() << "test data missing: " << kMilk;
  TempDir tmp("travex-map");
  const fs::path out = tmp.path() / "map";
  const RunResult r = travexMap({kMilk, "--pose", kPose, "--bounds", "0.5,-0.5,1.5,0.5",
                                 "--max-range", "1.8", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& rej = s["points_rejected"];
  EXPECT_GT(rej["range"].get<std::size_t>(), 10000u);
  EXPECT_EQ(s["points_used"].get<std::size_t>() + rej["nan"].get<std::size_t>() +
                rej["no_return"].get<std::size_t>() + rej["range"].get<std::size_t>() +
                rej["outlier"].get<std::size_t>(),
            s["points_in"].get<std::size_t>());
  // The grid lies inside the bounds: at most 20 × 20 cells of 5 cm (plus the edge cell).
  const YAML::Node y = YAML::LoadFile((out / "grid" / "grid.yaml").string());
  EXPECT_LE(y["size"][0].as<int>(), 21);
  EXPECT_LE(y["size"][1].as<int>(), 21);
  EXPECT_GE(y["origin"][0].as<double>(), 0.5 - 1e-9);
  EXPECT_GE(y["origin"][1].as<double>(), -0.5 - 1e-9);
}

TEST(MapCommand, PointsOnTheGridsEdgesAreMapped) {
  // Three points in three 5 cm cells, two of them exactly on the grid's top or right edge. The
  // grid was sized with floor(x/d), the points placed with floor((x − x0)/d), and the two
  // disagreed: cells_known was 1 and elevation_max 0, with points_used 3.
  TempDir tmp("travex-map-edge");
  writeFile(tmp.path() / "edge.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
            "property double z\nend_header\n-0.5 -0.5 0\n0.3 0.3 1\n0.3 -0.5 2\n");
  const fs::path out = tmp.path() / "map";
  const RunResult r = travexMap({(tmp.path() / "edge.ply").string(), "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["cells_known"].get<int>(), 3);
  EXPECT_DOUBLE_EQ(s["elevation_max"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(s["elevation_min"].get<double>(), 0.0);
  // The renderings' colour scales are recorded (the PNGs carry no legend).
  EXPECT_EQ(s["renderings"]["elevation.png"]["colormap"], "turbo");
  EXPECT_DOUBLE_EQ(s["renderings"]["elevation.png"]["max_m"].get<double>(), 2.0);
  EXPECT_TRUE(s["renderings"].contains("passability.png"));
}

std::string pcd(const std::string& body, int n, const std::string& data = "ascii") {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
         std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
         "\nDATA " + data + "\n" + body;
}

std::string garbage(std::size_t n, unsigned seed) {
  std::mt19937 gen(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(gen() & 0xFF);
  return s;
}

/// Exit 2, exactly one line on stderr containing `needle`, and nothing written.
void expectRefused(const std::vector<std::string>& args, const std::string& needle,
                   const fs::path& tmp) {
  const fs::path out = tmp / "out";
  std::vector<std::string> all = args;
  all.push_back("--out");
  all.push_back(out.string());
  const RunResult r = travexMap(all);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out)) << "outputs left in " << out;
}

TEST(MapCommand, ARayOriginBeyondTheOctreeIsRefusedWithAnOriginToUse) {
  // The viewpoint 5 km away lies beyond the octree's range at 5 cm cells, the points it saw
  // (5 km ahead) near the map origin. The suggestion is 10 m above the data's centre in whole
  // metres: (-0.1, -0.2) rounds to 0, which printed "-0".
  TempDir tmp("travex-map-far");
  const std::string far =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\n"
      "HEIGHT 1\nVIEWPOINT 5000 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
      "-5000.3 -0.4 0\n-5000.1 -0.2 0.5\n-4999.9 0 1\n";
  writeFile(tmp.path() / "far.pcd", far);
  expectRefused({(tmp.path() / "far.pcd").string(), "--cell-size", "0.05"},
                "e.g. --sensor-origin 0,0,11", tmp.path());
}

TEST(MapCommand, BadInputIsExitTwoWithOneLineAndNoOutput) {
  TempDir tmp("travex-map");
  const fs::path d = tmp.path();
  const std::string ply_head =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  writeFile(d / "garbage.pcd", garbage(4000, 1));
  writeFile(d / "garbage.ply", garbage(4000, 2));
  writeFile(d / "garbage.ptx", garbage(4000, 3));
  writeFile(d / "trunc.pcd", pcd("1 2 3\n4 5\n", 3));
  std::string bin = pcd("", 1000, "binary");
  bin += garbage(100, 4);
  writeFile(d / "trunc-binary.pcd", bin);
  writeFile(d / "trunc.ply", ply_head + "1 2 3\n");
  writeFile(d / "trunc.ptx",
            "2\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
            "0 0 0 1\n1 2 3 0.5\n");
  writeFile(d / "noxyz.pcd",
            "# .PCD v0.7\nVERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\n"
            "COUNT 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\n"
            "DATA ascii\n1 2\n");
  writeFile(d / "nan.pcd", pcd("nan nan nan\nnan nan nan\n", 2));
  writeFile(d / "empty.pcd", pcd("", 0));
  writeFile(d / "empty.ply",
            "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
            "property float y\nproperty float z\nend_header\n");
  writeFile(d / "absurd.pcd", pcd("1e30 0 0\n1 2 3\n", 2));
  writeFile(d / "good.pcd", pcd("1 2 3\n1.2 2 3\n", 2));
  // PCL reads a value that is not a number as 0: it was a point at z = 0, with exit 0.
  writeFile(d / "word.pcd", pcd("1 2 3\n0.1 0 abc\n", 2));
  // The same for an ASCII PLY: PCL read "abc" as NaN, counted under `nan` with exit 0.
  writeFile(d / "word.ply", ply_head + "1 2 3\n0.1 0 abc\n1 1 1\n");
  {
    SCOPED_TRACE("word.ply");
    expectRefused({(d / "word.ply").string()}, (d / "word.ply").string() + ":9: 'abc'", d);
  }
  // What follows the POINTS lines PCL ignores, and so does the value check: a footer.
  writeFile(d / "footer.pcd", pcd("1 2 3\n1.2 2 3\n\n# written by a tool\n", 2));
  {
    const RunResult r = travexMap({(d / "footer.pcd").string(), "--out", (d / "footer").string()});
    EXPECT_EQ(r.code, 0) << r.err;
  }
  for (const char* name : {"garbage.pcd", "garbage.ply", "garbage.ptx", "trunc.pcd",
                           "trunc-binary.pcd", "trunc.ply", "trunc.ptx", "noxyz.pcd", "nan.pcd",
                           "empty.pcd", "empty.ply", "absurd.pcd", "missing.pcd", "word.pcd"}) {
    SCOPED_TRACE(name);
    const std::string file = (d / name).string();
    expectRefused({file}, file, d);
  }
  // A bad second input fails before anything is written, naming that input.
  expectRefused({(d / "good.pcd").string(), (d / "absurd.pcd").string()},
                (d / "absurd.pcd").string(), d);
  // Flags.
  const std::string good = (d / "good.pcd").string();
  expectRefused({good, "--cell-size", "-0.05"}, "--cell-size", d);
  expectRefused({good, "--cell-size=-1"}, "--cell-size", d);
  expectRefused({good, "--pose", "0,0,0,2,0,0,0"}, "--pose", d);
  expectRefused({good, "--pose", "1,2,3"}, "--pose", d);
  // getline drops one trailing empty item, so "…,0," read as seven numbers.
  expectRefused({good, "--pose", "0,0,1,1,0,0,0,"}, "--pose: '0,0,1,1,0,0,0,' ends with a comma",
                d);
  expectRefused({good, "--bounds", "-1,-1,1,1,"}, "--bounds", d);
  // --frames selects frames of a bag; without one it was silently ignored.
  expectRefused({good, "--frames", "5"}, "--frames: selects frames of .bag inputs", d);
  // A NaN pose used to drop every point ("no point survives the crops"); a translation of
  // 1e300 m collapsed the points into a few cells with exit 0.
  expectRefused({good, "--pose", "nan,0,0,1,0,0,0"}, "--pose: 'nan' is not finite", d);
  expectRefused({good, "--pose", "1e300,0,0,1,0,0,0"}, "--pose: translation 1e+300 m", d);
  expectRefused({good, "--sensor-origin", "0,inf,0"}, "--sensor-origin: 'inf' is not finite", d);
  expectRefused({good, "--bounds", "5,5,1,1"}, "--bounds", d);
  expectRefused({good, "--bounds", "100,100,101,101"}, "--bounds", d);
  expectRefused({good, "--max-range", "0"}, "--max-range", d);
  expectRefused({good, "--set", "voxel_size=-1"}, "voxel_size", d);
}

TEST(MapCommand, GridsBeyondMaxCellsAreRefusedUpFront) {
  TempDir tmp("travex-map");
  const fs::path d = tmp.path();
  // Two points 1 km apart: 2·10⁴ × 1 cells at 5 cm, fine; at 1 mm, 10⁶ × 1 would pass too, so
  // spread in y as well: 1 km × 1 km at 5 cm = 4·10⁸ cells.
  writeFile(d / "wide.pcd", pcd("0 0 0\n1000 1000 0\n", 2));
  expectRefused({(d / "wide.pcd").string()}, "--cell-size", d);
  const RunResult ok =
      travexMap({(d / "wide.pcd").string(), "--cell-size", "1", "--out", (d / "ok").string()});
  EXPECT_EQ(ok.code, 0) << ok.err;
  expectRefused({(d / "wide.pcd").string(), "--cell-size", "1", "--max-cells", "1000"},
                "--max-cells", d);
  // The cell size the refusal suggests fits: the lattice's rounding adds a cell per axis, so the
  // area's ratio alone (31.6 m here) was refused again.
  const RunResult refused = travexMap({(d / "wide.pcd").string(), "--cell-size", "1", "--max-cells",
                                       "1000", "--out", (d / "no").string()});
  const std::size_t at = refused.err.find("--cell-size (");
  ASSERT_NE(at, std::string::npos) << refused.err;
  const std::string suggested =
      refused.err.substr(at + 13, refused.err.find(' ', at + 13) - at - 13);
  const RunResult fits = travexMap({(d / "wide.pcd").string(), "--cell-size", suggested,
                                    "--max-cells", "1000", "--out", (d / "fits").string()});
  EXPECT_EQ(fits.code, 0) << suggested << ": " << fits.err;
}

// Georeferenced input: x, y shifted by the first input's rounded centre, recorded in both files.
TEST(MapCommand, GeoreferencedPtxGetsALocalOrigin) {
  const std::string ptx =
      std::string(TRAVEX_SHARED_DATA) + "/ptx_samples/multiple-and-transform.ptx";
  if (!fs::exists(ptx)) GTEST_SKIP() << "test data missing: " << ptx;
  TempDir tmp("travex-map");
  const fs::path out = tmp.path() / "map";
  // Scan 1's recorded origin (600000, 800000, 400) lies ~60 km from its points, beyond the
  // octree's reach: refused with a remedy, then mapped with a ray origin over the points.
  expectRefused({ptx, "--cell-size", "1"}, "--sensor-origin", tmp.path());
  const RunResult r = travexMap(
      {ptx, "--cell-size", "1", "--sensor-origin", "636900,849050,460", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["points_in"].get<int>(), 8);
  // Bounds x 636699.38–637012.24, y 848991.01–849106.66: centre rounded to 1 m.
  EXPECT_EQ(s["local_origin"], nlohmann::json({636856.0, 849049.0, 0.0}));
  const YAML::Node y = YAML::LoadFile((out / "grid" / "grid.yaml").string());
  EXPECT_DOUBLE_EQ(y["local_origin"][0].as<double>(), 636856.0);
  EXPECT_DOUBLE_EQ(y["local_origin"][1].as<double>(), 849049.0);
  // Elevations are not shifted: the PTX's z values 425–447 m.
  EXPECT_GT(s["elevation_min"].get<double>(), 420.0);
  EXPECT_LT(s["elevation_max"].get<double>(), 450.0);
}

TEST(MapCommand, AGeoreferencedLasMapsWithRaysFromAboveAndSaysSo) {
  // LAS records no sensor position; the shipped files were refused until --sensor-origin was
  // given. Now rays come from 10 m above the data's centre, with a note (not with --max-range,
  // whose origin that would silently become).
  const std::string las = std::string(TRAVEX_SHARED_DATA) + "/las_samples/warsaw_small.las";
  if (!fs::exists(las)) GTEST_SKIP() << "test data missing: " << las;
  TempDir tmp("travex-map-las");
  const fs::path out = tmp.path() / "map";
  const RunResult r = travexMap({las, "--cell-size", "0.5", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("note: LAS records no sensor position"), std::string::npos) << r.err;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(s["sensor_origin"].get<std::string>().rfind("assumed", 0), 0u);
  EXPECT_GT(s["cells_known"].get<int>(), 1000);
  // --max-range measures from the recorded origin (zero, 640 km away): nothing is in range.
  expectRefused({las, "--cell-size", "0.5", "--max-range", "50"}, "no point survives the range",
                tmp.path());
}

TEST(MapCommand, ARealSenseBagsInvalidPixelsAreCountedByTheirReason) {
  // An organized D435 frame keeps its pixels without depth and those the colour camera does not
  // see as NaN; the summary counted them all under `nan`, which reads like a corrupt file.
  const std::string bag =
      std::string(TRAVEX_SHARED_DATA) + "/realsense_bag/single_depth_color_640x480.bag";
  if (!fs::exists(bag)) GTEST_SKIP() << "test data missing: " << bag;
  perception::BagReader reader(bag);
  std::size_t delivered = 0, finite = 0;
  while (auto chunk = reader.next(1u << 20)) {
    delivered += chunk->size();
    for (const auto& p : chunk->points) finite += p.allFinite();
  }
  ASSERT_GT(reader.pixelsWithoutDepth(), 0u);
  ASSERT_GT(reader.pixelsOutsideColor(), 0u);
  ASSERT_EQ(finite + reader.pixelsWithoutDepth() + reader.pixelsOutsideColor(), delivered);

  TempDir tmp("travex-map-bag");
  const fs::path out = tmp.path() / "map";
  const RunResult r = travexMap({bag, "--pose", kPose, "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& rej = s["points_rejected"];
  // cli.md's four reasons, each record under one: outside the colour view is a field-of-view
  // crop (`range`; no other crop here), and the added key gives that part.
  EXPECT_EQ(rej.size(), 4u) << rej;
  EXPECT_EQ(rej["no_return"].get<std::size_t>(), reader.pixelsWithoutDepth());
  EXPECT_EQ(rej["range"].get<std::size_t>(), reader.pixelsOutsideColor());
  EXPECT_EQ(s["points_outside_color_view"].get<std::size_t>(), reader.pixelsOutsideColor());
  EXPECT_EQ(rej["nan"].get<std::size_t>(), 0u);
  std::size_t rejected = 0;
  for (const char* reason : {"nan", "no_return", "range", "outlier"})
    rejected += rej[reason].get<std::size_t>();
  EXPECT_EQ(s["points_in"].get<std::size_t>(), delivered);
  EXPECT_EQ(s["points_used"].get<std::size_t>() + rejected, delivered);
}

}  // namespace
}  // namespace travex
