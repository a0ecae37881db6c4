#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>

#include "travex/core/Error.hpp"
#include "travex/mapping/GridIO.hpp"

using travex::CellIndex;
using travex::GridGeometry;
using travex::Layer;
using travex::Position2;
using travex::Rgb8;
using travex::mapping::ElevationGrid;
using travex::mapping::loadGrid;
using travex::mapping::saveGrid;
using travex::mapping::standardLayerNames;
namespace fs = std::filesystem;

namespace {

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("travex_gridio_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A 13 × 7 grid (not square, so transposition shows) with a sloped, coloured, holed surface.
ElevationGrid sampleGrid() {
  const GridGeometry g{0.1, Position2(100.5, -20.0), 13, 7};
  ElevationGrid grid(g, {});
  for (int iy = 0; iy < g.height; ++iy)
    for (int ix = 0; ix < g.width; ++ix) {
      if ((ix * 3 + iy) % 5 == 0) continue;  // unknown holes
      const Position2 p = g.center(ix, iy);
      const Rgb8 c{static_cast<std::uint8_t>(20 * ix), static_cast<std::uint8_t>(30 * iy), 255};
      (void)grid.addPoint({p.x(), p.y(), 0.01 * ix + 0.1 * iy}, 1e-4f, ix == 4 ? nullptr : &c, 0.0);
    }
  grid.endCloud();
  grid.markUnobservable(CellIndex(0, 0));
  grid.updatePassability(0.25);
  grid.updateDescriptors(0.15);
  return grid;
}

bool sameLayer(const Layer& a, const Layer& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (int i = 0; i < a.size(); ++i) {
    const float x = a.data()[i], y = b.data()[i];
    if (std::isnan(x) != std::isnan(y)) return false;
    if (!std::isnan(x) && x != y) return false;
  }
  return true;
}

}  // namespace

TEST(GridIO, RoundTripKeepsEveryLayerAndTheGeometry) {
  const auto dir = tempDir("roundtrip") / "grid";
  const auto grid = sampleGrid();
  Layer extra = grid.geometry().makeLayer(0.0f);
  extra(3, 2) = 7.5f;
  saveGrid(grid, dir, Eigen::Vector3d(500000.0, 4000000.0, 0.0), "utm33",
           {{"information_gain", &extra}});
  ASSERT_TRUE(fs::exists(dir / "grid.tif"));
  ASSERT_TRUE(fs::exists(dir / "grid.yaml"));
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 2);  // no temporaries left

  const auto loaded = loadGrid(dir);
  EXPECT_EQ(loaded.geometry, grid.geometry());
  EXPECT_EQ(loaded.local_origin, Eigen::Vector3d(500000.0, 4000000.0, 0.0));
  EXPECT_EQ(loaded.frame, "utm33");
  auto expected_names = standardLayerNames();
  expected_names.push_back("information_gain");
  EXPECT_EQ(loaded.names, expected_names);
  EXPECT_EQ(loaded.names[0], "elevation");
  EXPECT_EQ(loaded.names[16], "descriptor_8");
  EXPECT_TRUE(sameLayer(loaded.layer("elevation"), grid.elevation()));
  EXPECT_TRUE(sameLayer(loaded.layer("elevation_variance"), grid.elevationVariance()));
  EXPECT_TRUE(sameLayer(loaded.layer("color_r"), grid.colorR()));
  EXPECT_TRUE(sameLayer(loaded.layer("color_g"), grid.colorG()));
  EXPECT_TRUE(sameLayer(loaded.layer("color_b"), grid.colorB()));
  EXPECT_TRUE(sameLayer(loaded.layer("observations"), grid.observations()));
  EXPECT_TRUE(sameLayer(loaded.layer("roughness"), grid.roughness()));
  EXPECT_TRUE(sameLayer(loaded.layer("passability"), grid.passability()));
  for (int k = 0; k < 9; ++k)
    EXPECT_TRUE(sameLayer(loaded.layer("descriptor_" + std::to_string(k)), grid.descriptor(k)))
        << k;
  EXPECT_TRUE(sameLayer(loaded.layer("unobservable"), grid.unobservable()));
  EXPECT_TRUE(sameLayer(loaded.layer("information_gain"), extra));
  EXPECT_THROW((void)loaded.layer("nope"), travex::InvalidInput);

  const auto rebuilt = loaded.toElevationGrid();
  EXPECT_EQ(rebuilt.knownCount(), grid.knownCount());
  EXPECT_TRUE(sameLayer(rebuilt.descriptor(3), grid.descriptor(3)));
  EXPECT_EQ(rebuilt.hasColor(4, 3), grid.hasColor(4, 3));
  EXPECT_EQ(rebuilt.unobservable()(0, 0), 1.0f);
  fs::remove_all(dir.parent_path());
}

TEST(GridIO, GdalSeesTheSpecifiedGeoTiff) {
  const auto dir = tempDir("gdal") / "grid";
  const auto grid = sampleGrid();
  saveGrid(grid, dir, Eigen::Vector3d::Zero(), "map");
  const fs::path tif = dir / "grid.tif";
  const auto info = travex::mapping::inspectRaster(tif);  // GDAL's own view of the file
  const auto& g = grid.geometry();
  EXPECT_EQ(info.driver, "GTiff");
  EXPECT_EQ(info.width, 13);
  EXPECT_EQ(info.height, 7);
  EXPECT_EQ(info.bands, 19);
  ASSERT_TRUE(info.has_geotransform);
  EXPECT_DOUBLE_EQ(info.geotransform[0], g.origin.x());
  EXPECT_DOUBLE_EQ(info.geotransform[1], 0.1);
  EXPECT_DOUBLE_EQ(info.geotransform[2], 0.0);
  EXPECT_DOUBLE_EQ(info.geotransform[3], g.origin.y() + 7 * 0.1);
  EXPECT_DOUBLE_EQ(info.geotransform[4], 0.0);
  EXPECT_DOUBLE_EQ(info.geotransform[5], -0.1);
  for (const auto& t : info.band_types) EXPECT_EQ(t, "Float32");
  EXPECT_EQ(info.band_names[0], "elevation");
  EXPECT_EQ(info.band_names[16], "descriptor_8");
  // Row 0 is the top: pixel (col 2, row 0) is cell (2, H−1).
  EXPECT_EQ(travex::mapping::readRasterPixel(tif, 1, 2, 0), grid.elevation()(2, 6));
  EXPECT_EQ(travex::mapping::readRasterPixel(tif, 3, 5, 0), grid.colorR()(5, 6));
  // An unknown cell is NaN: cell (0, 0) ((0·3 + 0) % 5 == 0) is pixel (0, 6).
  EXPECT_TRUE(std::isnan(travex::mapping::readRasterPixel(tif, 1, 0, 6)));
  EXPECT_THROW((void)travex::mapping::readRasterPixel(tif, 20, 0, 0), travex::InvalidInput);

  const YAML::Node y = YAML::LoadFile((dir / "grid.yaml").string());
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.1);
  EXPECT_EQ(y["size"].as<std::vector<int>>(), (std::vector<int>{13, 7}));
  EXPECT_EQ(y["origin"].as<std::vector<double>>(), (std::vector<double>{100.5, -20.0}));
  EXPECT_EQ(y["local_origin"].as<std::vector<double>>(), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(y["frame"].as<std::string>(), "map");
  EXPECT_EQ(y["layers"].size(), 19u);
  fs::remove_all(dir.parent_path());
}

TEST(GridIO, MissingOrCorruptFoldersThrowInvalidInput) {
  const auto root = tempDir("bad");
  auto expectThrowNaming = [](const fs::path& dir, const std::string& needle) {
    try {
      (void)loadGrid(dir);
      ADD_FAILURE() << "no exception for " << dir;
    } catch (const travex::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectThrowNaming(root / "none", "none");
  fs::create_directories(root / "empty");
  expectThrowNaming(root / "empty", "grid.yaml");

  const auto good = root / "good";
  saveGrid(sampleGrid(), good, Eigen::Vector3d::Zero(), "map");
  // Corrupt tif.
  fs::create_directories(root / "badtif");
  fs::copy_file(good / "grid.yaml", root / "badtif" / "grid.yaml");
  std::ofstream(root / "badtif" / "grid.tif") << "not a tiff";
  expectThrowNaming(root / "badtif", "grid.tif");
  // Missing tif.
  fs::create_directories(root / "notif");
  fs::copy_file(good / "grid.yaml", root / "notif" / "grid.yaml");
  expectThrowNaming(root / "notif", "grid.tif");
  // Malformed yaml.
  fs::create_directories(root / "badyaml");
  fs::copy_file(good / "grid.tif", root / "badyaml" / "grid.tif");
  std::ofstream(root / "badyaml" / "grid.yaml") << "resolution: [unclosed\n";
  expectThrowNaming(root / "badyaml", "grid.yaml");
  // Size disagrees with the tif.
  fs::create_directories(root / "badsize");
  fs::copy_file(good / "grid.tif", root / "badsize" / "grid.tif");
  {
    YAML::Node y = YAML::LoadFile((good / "grid.yaml").string());
    y["size"] = std::vector<int>{14, 7};
    std::ofstream(root / "badsize" / "grid.yaml") << y;
  }
  expectThrowNaming(root / "badsize", "grid.tif");
  // A missing key.
  fs::create_directories(root / "nokey");
  fs::copy_file(good / "grid.tif", root / "nokey" / "grid.tif");
  {
    YAML::Node y = YAML::LoadFile((good / "grid.yaml").string());
    y.remove("resolution");
    std::ofstream(root / "nokey" / "grid.yaml") << y;
  }
  expectThrowNaming(root / "nokey", "resolution");
  // A repeated key (yaml-cpp reads the first; the second was silently ignored).
  fs::create_directories(root / "twice");
  fs::copy_file(good / "grid.tif", root / "twice" / "grid.tif");
  {
    std::ifstream in(good / "grid.yaml");
    std::ofstream(root / "twice" / "grid.yaml") << in.rdbuf() << "resolution: 0.5\n";
  }
  expectThrowNaming(root / "twice", "key 'resolution' appears twice");
  // Wrong extra layer size on save.
  Layer small = Layer::Zero(2, 2);
  EXPECT_THROW(
      saveGrid(sampleGrid(), root / "x", Eigen::Vector3d::Zero(), "map", {{"gain", &small}}),
      travex::InvalidInput);
  fs::remove_all(root);
}
