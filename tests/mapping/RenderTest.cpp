#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "core/FileSizeLimit.hpp"
#include "travex/core/Error.hpp"
#include "travex/mapping/Render.hpp"

using travex::GridGeometry;
using travex::Layer;
using travex::Position2;
using travex::Rgb8;
using namespace travex::mapping;
namespace fs = std::filesystem;

namespace {

cv::Vec3b bgrOf(const Rgb8& c) { return cv::Vec3b(c.b, c.g, c.r); }
bool isUnknownColour(const cv::Vec3b& p) { return p == bgrOf(kUnknownA) || p == bgrOf(kUnknownB); }

}  // namespace

TEST(Render, RowZeroIsTheTopAndUnknownIsTheCheckerboard) {
  Layer l(3, 2);    // (ix, iy)
  l << 0.0f, 1.0f,  // ix = 0: iy = 0, 1
      0.5f, NAN,    // ix = 1
      1.0f, 0.25f;  // ix = 2
  const cv::Mat img = renderLayer(l, Colormap::Gray, {0.0f, 1.0f});
  ASSERT_EQ(img.rows, 2);
  ASSERT_EQ(img.cols, 3);
  // Row 0 is iy = 1 (the top).
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
  EXPECT_TRUE(isUnknownColour(img.at<cv::Vec3b>(0, 1)));
  EXPECT_EQ(img.at<cv::Vec3b>(1, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(img.at<cv::Vec3b>(1, 2), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(img.at<cv::Vec3b>(0, 2)[0], 64);  // 0.25 → 64
  // Colormaps never produce the unknown grays.
  Layer ramp(256, 1);
  for (int i = 0; i < 256; ++i) ramp(i, 0) = static_cast<float>(i);
  for (auto cm : {Colormap::Viridis, Colormap::Turbo}) {
    const cv::Mat r = renderLayer(ramp, cm);
    for (int i = 0; i < 256; ++i) EXPECT_FALSE(isUnknownColour(r.at<cv::Vec3b>(0, i))) << i;
  }
}

TEST(Render, GridRenderingsAndFiles) {
  const GridGeometry g{0.1, Position2::Zero(), 6, 4};
  ElevationGrid grid(g, {});
  const Rgb8 white{255, 255, 255}, red{170, 60, 50};
  for (int iy = 0; iy < 3; ++iy)
    for (int ix = 0; ix < 6; ++ix) {
      const auto p = g.center(ix, iy);
      (void)grid.addPoint({p.x(), p.y(), ix == 5 ? 1.0 : 0.0}, 1e-4f, ix < 3 ? &white : &red, 0.0);
    }
  grid.endCloud();
  grid.updatePassability(0.25);
  grid.updateDescriptors(0.0);
  const cv::Mat color = renderColor(grid);
  EXPECT_EQ(color.at<cv::Vec3b>(3, 0), cv::Vec3b(255, 255, 255));  // iy = 0: white, not unknown
  EXPECT_EQ(color.at<cv::Vec3b>(3, 4), bgrOf(red));
  EXPECT_TRUE(isUnknownColour(color.at<cv::Vec3b>(0, 0)));  // iy = 3 unknown
  const cv::Mat pass = renderPassability(grid);
  EXPECT_EQ(pass.at<cv::Vec3b>(3, 0), cv::Vec3b(245, 245, 245));
  EXPECT_EQ(pass.at<cv::Vec3b>(3, 5), cv::Vec3b(20, 20, 20));
  const cv::Mat desc = renderDominantDescriptor(grid);
  EXPECT_EQ(desc.at<cv::Vec3b>(3, 4),
            bgrOf(ColorQuantizer::prototypeColor(ColorQuantizer::quantize(red))));
  EXPECT_EQ(desc.at<cv::Vec3b>(3, 0), bgrOf(ColorQuantizer::prototypeColor(1)));

  const fs::path dir = fs::temp_directory_path() / ("travex_render_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  writeGridPngs(grid, dir, 0.25, 3);
  for (const char* f :
       {"color.png", "elevation.png", "roughness.png", "passability.png", "descriptor.png"}) {
    const cv::Mat back = cv::imread((dir / f).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(back.empty()) << f;
    EXPECT_EQ(back.cols, 18);
    EXPECT_EQ(back.rows, 12);
  }
  const cv::Mat back = cv::imread((dir / "color.png").string());
  EXPECT_EQ(back.at<cv::Vec3b>(11, 0), cv::Vec3b(255, 255, 255));
  Layer gain = g.makeLayer(0.0f);
  gain(1, 1) = 5.0f;
  writePng(renderInformationGain(grid, gain), dir / "gain.png");
  writeLayerPng(grid.elevation(), dir / "e.png", Colormap::Turbo);
  writeRgbPng(grid.colorR(), grid.colorG(), grid.colorB(), dir / "rgb.png");
  // Read back, pixel by pixel at the corners of each range. Expected colours are the published
  // colormap tables' end entries (matplotlib's viridis: (0.267004, 0.004874, 0.329415) → RGB
  // (68, 1, 84) and (0.993248, 0.906157, 0.143936) → (253, 231, 37); Google's Turbo: RGB
  // (48, 18, 59) and (122, 4, 3)), as BGR. Cell (ix, iy) is pixel (row 3 − iy, col ix).
  const cv::Vec3b viridis_lo(84, 1, 68), viridis_hi(37, 231, 253);
  const cv::Vec3b turbo_lo(59, 18, 48), turbo_hi(3, 4, 122);
  {
    // Gain over [0, 5]: the 5 is viridis' top, zeros its bottom, the unknown row the checkerboard.
    const cv::Mat gi = cv::imread((dir / "gain.png").string());
    ASSERT_EQ(gi.rows, 4);
    ASSERT_EQ(gi.cols, 6);
    EXPECT_EQ(gi.at<cv::Vec3b>(2, 1), viridis_hi);
    EXPECT_EQ(gi.at<cv::Vec3b>(3, 0), viridis_lo);
    EXPECT_EQ(gi.at<cv::Vec3b>(1, 5), viridis_lo);
    for (int ix = 0; ix < 6; ++ix) EXPECT_TRUE(isUnknownColour(gi.at<cv::Vec3b>(0, ix))) << ix;
  }
  {
    // Elevation over its known range [0, 1]: ix = 5 is at 1 m (Turbo's top), the rest at 0.
    const cv::Mat ei = cv::imread((dir / "e.png").string());
    ASSERT_EQ(ei.rows, 4);
    ASSERT_EQ(ei.cols, 6);
    for (int row = 1; row < 4; ++row) {
      EXPECT_EQ(ei.at<cv::Vec3b>(row, 0), turbo_lo) << row;
      EXPECT_EQ(ei.at<cv::Vec3b>(row, 4), turbo_lo) << row;
      EXPECT_EQ(ei.at<cv::Vec3b>(row, 5), turbo_hi) << row;
    }
    EXPECT_TRUE(isUnknownColour(ei.at<cv::Vec3b>(0, 5)));
  }
  {
    // The cells' own colours: white for ix < 3, red (170, 60, 50) for ix ≥ 3.
    const cv::Mat ri = cv::imread((dir / "rgb.png").string());
    ASSERT_EQ(ri.rows, 4);
    ASSERT_EQ(ri.cols, 6);
    for (int row = 1; row < 4; ++row)
      for (int ix = 0; ix < 6; ++ix)
        EXPECT_EQ(ri.at<cv::Vec3b>(row, ix),
                  ix < 3 ? cv::Vec3b(255, 255, 255) : cv::Vec3b(50, 60, 170))
            << row << "," << ix;
    for (int ix = 0; ix < 6; ++ix) EXPECT_TRUE(isUnknownColour(ri.at<cv::Vec3b>(0, ix))) << ix;
  }
  EXPECT_THROW(writePng(color, dir / "no_such_dir_file.unknownext"), travex::Error);
  fs::remove_all(dir);
}

TEST(Render, AnImageCutShortByAFullDiskIsAnErrorAndLeavesNoFile) {
  // cv::imwrite reported success for a PNG whose last bytes a full disk (or ulimit -f) refused:
  // travex world left truncated color.png and elevation.png under their final names.
  const fs::path dir =
      fs::temp_directory_path() / ("travex-render-limit-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  cv::Mat noise(200, 200, CV_16UC1);
  cv::randu(noise, 0, 65535);  // incompressible: about 80 kB of PNG
  writeImage(noise, dir / "whole.png");
  ASSERT_GT(fs::file_size(dir / "whole.png"), 20000u);
  const cv::Mat back = cv::imread((dir / "whole.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, noise, cv::NORM_INF), 0.0);
  EXPECT_TRUE(travex::test::underFileSizeLimit(10240, [&] {
    try {
      writeImage(noise, dir / "cut.png");
      std::cerr << "no error\n";
      return false;
    } catch (const travex::InvalidInput& e) {
      if (std::string(e.what()).find("cut.png: write failed") == std::string::npos) {
        std::cerr << "message: " << e.what() << "\n";
        return false;
      }
    }
    return !fs::exists(dir / "cut.png");
  }));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  fs::remove_all(dir);
}
