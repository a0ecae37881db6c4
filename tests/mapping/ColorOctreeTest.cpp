#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "core/FileSizeLimit.hpp"
#include "travex/core/Error.hpp"
#include "travex/mapping/ColorOctree.hpp"

using travex::Rgb8;
using travex::mapping::ColorOctree;
using travex::perception::ColoredCloud;
namespace fs = std::filesystem;

namespace {

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("travex_octree_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A 1 m × 1 m floor at z = 0 seen from (0.5, 0.5, 1.0): white for x < 0.5, red beyond; the
/// 400 points, one per 5 cm voxel.
ColoredCloud floorCloud() {
  ColoredCloud c;
  c.sensor_origin = {0.5, 0.5, 1.0};
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      const double x = 0.025 + 0.05 * i, y = 0.025 + 0.05 * j;
      c.points.emplace_back(x, y, 0.0 + 0.01);
      c.colors.push_back(x < 0.5 ? Rgb8{255, 255, 255} : Rgb8{200, 30, 20});
    }
  return c;
}

}  // namespace

TEST(ColorOctree, RayCastingMarksFreeAndOccupiedAndKeepsWhite) {
  ColorOctree tree(0.05);
  EXPECT_EQ(tree.nodeCount(), 0u);
  EXPECT_DOUBLE_EQ(tree.resolution(), 0.05);
  tree.insertCloud(floorCloud(), -1.0, false);
  EXPECT_GT(tree.nodeCount(), 0u);
  const auto occ = tree.occupancy({0.125, 0.125, 0.01});
  ASSERT_TRUE(occ.has_value());
  EXPECT_GT(*occ, 0.5);
  const auto free_space = tree.occupancy({0.5, 0.5, 0.5});  // on the rays
  ASSERT_TRUE(free_space.has_value());
  EXPECT_LT(*free_space, 0.5);
  EXPECT_FALSE(tree.occupancy({3.0, 3.0, 3.0}).has_value());  // never observed
  // White is a colour, not "unobserved" (OctoMap's isColorSet would say otherwise).
  const auto white = tree.colorAt({0.125, 0.125, 0.01});
  ASSERT_TRUE(white.has_value());
  EXPECT_EQ(*white, (Rgb8{255, 255, 255}));
  const auto red = tree.colorAt({0.825, 0.125, 0.01});
  ASSERT_TRUE(red.has_value());
  EXPECT_EQ(*red, (Rgb8{200, 30, 20}));
  EXPECT_EQ(tree.coloredVoxelCount(), 400u);
}

TEST(ColorOctree, ColourlessPointsSetNoColourAndColoursAverage) {
  ColorOctree tree(0.1);
  ColoredCloud plain;
  plain.sensor_origin = {0, 0, 1};
  plain.points = {{0.05, 0.05, 0.05}};
  tree.insertCloud(plain, -1.0, false);
  EXPECT_TRUE(tree.occupancy({0.05, 0.05, 0.05}).has_value());
  EXPECT_FALSE(tree.colorAt({0.05, 0.05, 0.05}).has_value());
  ColoredCloud a = plain, b = plain;
  a.colors = {{100, 0, 50}};
  b.colors = {{200, 100, 50}};
  tree.insertCloud(a, -1.0, false);
  tree.insertCloud(b, -1.0, false);
  EXPECT_EQ(*tree.colorAt({0.05, 0.05, 0.05}), (Rgb8{150, 50, 50}));
}

TEST(ColorOctree, MaxRangeCutsRays) {
  ColorOctree tree(0.1);
  ColoredCloud c;
  c.sensor_origin = {0, 0, 0};
  c.points = {{5.05, 0.05, 0.05}};
  c.colors = {{10, 20, 30}};
  tree.insertCloud(c, 2.0, false);
  EXPECT_FALSE(tree.occupancy({5.05, 0.05, 0.05}).has_value());
  EXPECT_FALSE(tree.colorAt({5.05, 0.05, 0.05}).has_value());
  const auto on_ray = tree.occupancy({1.05, 0.05, 0.05});
  ASSERT_TRUE(on_ray.has_value());
  EXPECT_LT(*on_ray, 0.5);
}

TEST(ColorOctree, CopiesAreDeep) {
  ColorOctree a(0.05);
  a.insertCloud(floorCloud(), -1.0, true);
  ColorOctree b = a;
  ColoredCloud more;
  more.sensor_origin = {0, 0, 2};
  more.points = {{2.0, 2.0, 0.0}};
  b.insertCloud(more, -1.0, false);
  EXPECT_GT(b.nodeCount(), a.nodeCount());
  ColorOctree c = std::move(b);
  EXPECT_TRUE(c.occupancy({2.0, 2.0, 0.0}).has_value());
  EXPECT_FALSE(a.occupancy({2.0, 2.0, 0.0}).has_value());
}

TEST(ColorOctree, WriteAndReadBack) {
  const auto dir = tempDir("rw");
  ColorOctree tree(0.05);
  tree.insertCloud(floorCloud(), -1.0, false);
  tree.write(dir / "map.ot");
  tree.writeBinary(dir / "map.bt");
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);

  const ColorOctree ot = ColorOctree::read(dir / "map.ot");
  EXPECT_EQ(ot.nodeCount(), tree.nodeCount());
  EXPECT_DOUBLE_EQ(ot.resolution(), 0.05);
  EXPECT_EQ(*ot.colorAt({0.825, 0.125, 0.01}), (Rgb8{200, 30, 20}));
  EXPECT_GT(*ot.occupancy({0.125, 0.125, 0.01}), 0.5);
  EXPECT_LT(*ot.occupancy({0.5, 0.5, 0.5}), 0.5);
  // The file format cannot tell white from "no colour": read trees treat white as uncoloured.
  EXPECT_FALSE(ot.colorAt({0.125, 0.125, 0.01}).has_value());
  EXPECT_EQ(ot.coloredVoxelCount(), 200u);

  const ColorOctree bt = ColorOctree::read(dir / "map.bt");
  EXPECT_EQ(bt.nodeCount(), tree.nodeCount());
  EXPECT_GT(*bt.occupancy({0.125, 0.125, 0.01}), 0.5);
  EXPECT_FALSE(bt.colorAt({0.825, 0.125, 0.01}).has_value());  // .bt holds occupancy only
  fs::remove_all(dir);
}

TEST(ColorOctree, EveryOccupiedVoxelOfTheFileHasItsColour) {
  // OctoMap casts rays to float points; the colours were keyed by the double coordinates. Points
  // on a 1 cm lattice (LAS data) lie on 5 cm voxel faces, where the two roundings part ways: a
  // quarter of warsaw_small.las's occupied voxels came out of octomap.ot uncoloured (and free
  // voxels beside them coloured). Read back with OctoMap itself, every occupied leaf must carry
  // the colour of its points and no free leaf any.
  for (const bool discretize : {false, true}) {
    ColoredCloud c;
    c.sensor_origin = {0.003, 0.007, 1.0};
    for (int i = -60; i < 60; ++i)
      for (int j = -60; j < 60; ++j) {
        c.points.emplace_back(0.01 * i, 0.01 * j, 0.01 * ((i + j) % 7));
        c.colors.push_back(Rgb8{10, 200, 30});
      }
    ColorOctree tree(0.05);
    tree.insertCloud(c, -1.0, discretize);
    const auto dir = tempDir("faces");
    tree.write(dir / "faces.ot");
    std::unique_ptr<octomap::AbstractOcTree> any(
        octomap::AbstractOcTree::read((dir / "faces.ot").string()));
    auto* read = dynamic_cast<octomap::ColorOcTree*>(any.get());
    ASSERT_NE(read, nullptr);
    std::size_t occupied = 0, uncoloured = 0, coloured_free = 0;
    for (auto it = read->begin_leafs(), end = read->end_leafs(); it != end; ++it) {
      const bool occ = read->isNodeOccupied(*it);
      occupied += occ;
      if (occ && !(it->getColor() == octomap::ColorOcTreeNode::Color(10, 200, 30))) ++uncoloured;
      if (!occ && it->isColorSet()) ++coloured_free;
    }
    EXPECT_GT(occupied, 500u) << "discretize " << discretize;
    EXPECT_EQ(uncoloured, 0u) << "discretize " << discretize;
    EXPECT_EQ(coloured_free, 0u) << "discretize " << discretize;
    // The in-memory lookups use the same voxels as the rays.
    for (int i = -60; i < 60; i += 7) {
      const Eigen::Vector3d p(0.01 * i, 0.01 * i, 0.01 * ((2 * i) % 7));
      ASSERT_TRUE(tree.colorAt(p).has_value()) << p.transpose();
      EXPECT_GT(*tree.occupancy(p), 0.5) << p.transpose();
    }
    fs::remove_all(dir);
  }
}

TEST(ColorOctree, ReadsTheFreiburgColorOcTreeBinary) {
  const fs::path file = TRAVEX_SHARED_DATA "/octomap_samples/freiburg1_360.bt";
  if (!fs::exists(file)) GTEST_SKIP() << "missing " << file;
  const ColorOctree tree = ColorOctree::read(file);  // header id ColorOcTree, occupancy payload
  EXPECT_EQ(tree.nodeCount(), 1547112u);             // the header's size
  EXPECT_DOUBLE_EQ(tree.resolution(), 0.02);
  EXPECT_GT(tree.leafCount(), 0u);
}

TEST(ColorOctree, ReadsAnOcTreeBinary) {
  const fs::path file = TRAVEX_SHARED_DATA "/octomap_samples/geb079.bt";
  if (!fs::exists(file)) GTEST_SKIP() << "missing " << file;
  const ColorOctree tree = ColorOctree::read(file);
  EXPECT_EQ(tree.nodeCount(), 532566u);
  EXPECT_DOUBLE_EQ(tree.resolution(), 0.08);
}

TEST(ColorOctree, BadFilesThrowInvalidInput) {
  const auto dir = tempDir("bad");
  EXPECT_THROW(ColorOctree::read(dir / "missing.ot"), travex::InvalidInput);
  std::ofstream(dir / "garbage.ot") << "this is not an octree\n";
  std::ofstream(dir / "garbage.bt")
      << "# Octomap OcTree binary file\nid OcTree\nsize 99\nres 0.1\ndata\nxx";
  std::ofstream(dir / "tree.txt") << "x";
  EXPECT_THROW(ColorOctree::read(dir / "garbage.ot"), travex::InvalidInput);
  EXPECT_THROW(ColorOctree::read(dir / "garbage.bt"), travex::InvalidInput);
  EXPECT_THROW(ColorOctree::read(dir / "tree.txt"), travex::InvalidInput);
  try {
    ColorOctree::read(dir / "garbage.ot");
  } catch (const travex::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("garbage.ot"), std::string::npos);
  }
  EXPECT_THROW(ColorOctree(0.0), travex::InvalidConfig);
  fs::remove_all(dir);
}

TEST(ColorOctree, AWriteCutShortByAFullDiskIsAnErrorAndLeavesNoFile) {
  // OctoMap's write(filename) returned true for a file cut short: travex map said "wrote" over a
  // truncated octomap.ot. Under a file-size limit below the tree's size both writes must fail.
  const auto dir = tempDir("limit");
  ColorOctree tree(0.05);
  tree.insertCloud(floorCloud(), -1.0, false);
  tree.write(dir / "whole.ot");
  tree.writeBinary(dir / "whole.bt");
  const auto size = std::min(fs::file_size(dir / "whole.ot"), fs::file_size(dir / "whole.bt"));
  ASSERT_GT(size, 64u);
  const bool ok = travex::test::underFileSizeLimit(size / 2, [&] {
    bool refused = true;
    for (const char* name : {"cut.ot", "cut.bt"}) {
      try {
        if (std::string(name).find(".ot") != std::string::npos)
          tree.write(dir / name);
        else
          tree.writeBinary(dir / name);
        std::cerr << name << ": no error\n";
        refused = false;
      } catch (const travex::InvalidInput& e) {
        if (std::string(e.what()).find(name) == std::string::npos) {
          std::cerr << "message: " << e.what() << "\n";
          refused = false;
        }
      }
      if (fs::exists(dir / name)) {
        std::cerr << name << " exists\n";
        refused = false;
      }
    }
    return refused;
  });
  EXPECT_TRUE(ok);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2u);  // whole.ot and whole.bt, no temporary
  fs::remove_all(dir);
}
