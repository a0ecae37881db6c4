// The exploration figures: gait colours, labels, layer colour maps through mapping's Render,
// overlays, paths drawn at the right pixels, strip charts of run times, and atomic PNG writing.

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "tools/RunTravex.hpp"
#include "travex/core/Error.hpp"
#include "travex/robot/Figures.hpp"

namespace travex::robot {
namespace {

GridGeometry geometry(int w, int h) {
  GridGeometry g;
  g.resolution = 0.1;
  g.origin = Position2(0.0, 0.0);
  g.width = w;
  g.height = h;
  return g;
}

TEST(Figures, GaitColoursAreDistinctAndNegativeIsGray) {
  EXPECT_NE(figures::gaitColor(0), figures::gaitColor(1));
  EXPECT_EQ(figures::gaitColor(-1), cv::Vec3b(128, 128, 128));
  EXPECT_EQ(figures::gaitColor(0), figures::gaitColor(4));  // four colours, then they repeat
}

TEST(Figures, LayersPutRowZeroAtTheTopAndUnknownAsRenderDoes) {
  Layer l(3, 2);                           // (ix, iy), iy = 0 at the bottom
  l << 0.f, 1.f, 2.f, 3.f, 4.f, kUnknown;  // column-major: l(0,0)=0, l(1,0)=1, l(2,0)=2, l(0,1)=3…
  const cv::Mat img = figures::colorize(l, 0.f, 4.f);
  ASSERT_EQ(img.rows, 2);
  ASSERT_EQ(img.cols, 3);
  // Same as mapping's renderer, pixel for pixel.
  const cv::Mat ref = mapping::renderLayer(l, mapping::Colormap::Viridis, {0.f, 4.f});
  EXPECT_EQ(cv::norm(img, ref, cv::NORM_INF), 0.0);
  // l(0,0) = 0 (bottom-left) is image row 1; the top row holds iy = 1.
  EXPECT_EQ(img.at<cv::Vec3b>(1, 0), ref.at<cv::Vec3b>(1, 0));
  EXPECT_NE(img.at<cv::Vec3b>(1, 0), img.at<cv::Vec3b>(0, 1));  // 0 vs 4: ends of the map
  // The unknown cell l(2,1) (top right) is drawn like Render's unknown cells, not as a value.
  const cv::Mat all_unknown =
      mapping::renderLayer(Layer::Constant(3, 2, kUnknown), mapping::Colormap::Viridis);
  EXPECT_EQ(img.at<cv::Vec3b>(0, 2), all_unknown.at<cv::Vec3b>(0, 2));
  // lo >= hi picks the layer's own range: the same image as [0, 4] here.
  EXPECT_EQ(cv::norm(figures::colorize(l), img, cv::NORM_INF), 0.0);
}

TEST(Figures, LabelsGiveNeighbouringClassesDifferentColours) {
  IntLayer l(3, 1);
  l << 0, 1, -1;
  const cv::Mat img = figures::labels(l);
  EXPECT_NE(img.at<cv::Vec3b>(0, 0), img.at<cv::Vec3b>(0, 1));
  EXPECT_EQ(img.at<cv::Vec3b>(0, 2), cv::Vec3b(128, 128, 128));
  const cv::Mat g = figures::gaits(l);
  EXPECT_EQ(g.at<cv::Vec3b>(0, 1), figures::gaitColor(1));
}

TEST(Figures, OverlayKeepsTheDimmedBackgroundWhereValuesAreUnknown) {
  Layer v = Layer::Constant(2, 1, kUnknown);
  v(1, 0) = 1.f;
  const cv::Mat bg(1, 2, CV_8UC3, cv::Scalar(200, 100, 50));
  const cv::Mat out = figures::overlay(bg, v, 0.f, 1.f);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(90, 45, 22));  // 0.45 × background (cvRound)
  EXPECT_EQ(out.at<cv::Vec3b>(0, 1), figures::colorize(v, 0.f, 1.f).at<cv::Vec3b>(0, 1));
}

TEST(Figures, PathsAreDrawnAtTheirCellsWithTheStartMarked) {
  const GridGeometry g = geometry(20, 10);
  cv::Mat img(10 * 3, 20 * 3, CV_8UC3, cv::Scalar(0, 0, 0));
  // A fast-gait path along y = 0.55 m from x = 0.25 to 1.75 m, at scale 3.
  figures::drawPath(img, g, 3, {{Position2(0.25, 0.55), 0}, {Position2(1.75, 0.55), 0}}, 1);
  const int row = static_cast<int>(std::lround((10 - 5.5) * 3));  // y = 0.55 m → 4.5 cells down
  const cv::Vec3b fast = figures::gaitColor(0);
  const cv::Vec3b mid = img.at<cv::Vec3b>(row, static_cast<int>(std::lround(10.0 * 3)));
  EXPECT_LT(cv::norm(cv::Vec3d(mid) - cv::Vec3d(fast)), 40.0);  // anti-aliased, on the line
  EXPECT_EQ(img.at<cv::Vec3b>(row - 3, static_cast<int>(std::lround(10.0 * 3))), cv::Vec3b());
  EXPECT_EQ(img.at<cv::Vec3b>(row, static_cast<int>(std::lround(2.5 * 3))),
            cv::Vec3b(255, 255, 255));  // the start disc
  EXPECT_EQ(img.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(figures::upscale(img, 2).cols, img.cols * 2);
  EXPECT_EQ(figures::defaultScale(g), 30);  // 600 px / 20 cells
}

TEST(Figures, GaitSwatchesNameTheGaitColoursInOrder) {
  const auto sw = figures::gaitSwatches({"fast", "tall"});
  ASSERT_EQ(sw.size(), 2u);
  EXPECT_EQ(sw[0].color, figures::gaitColor(0));
  EXPECT_EQ(sw[1].color, figures::gaitColor(1));
  EXPECT_EQ(sw[1].label, "tall");
  EXPECT_FALSE(sw[0].unknown);
}

TEST(Figures, PngsAreWrittenWholeOrNotAtAll) {
  test::TempDir dir;
  const cv::Mat img(4, 5, CV_8UC3, cv::Scalar(10, 20, 30));
  const auto file = dir.path() / "a.png";
  figures::writePng(file, img);
  const cv::Mat back = cv::imread(file.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(cv::norm(back, img, cv::NORM_INF), 0.0);
  // Under a regular file no folder can be made: an error, and a.png is untouched.
  EXPECT_THROW(figures::writePng(file / "b.png", img), std::exception);
  EXPECT_TRUE(std::filesystem::is_regular_file(file));
  EXPECT_EQ(cv::norm(cv::imread(file.string(), cv::IMREAD_COLOR), img, cv::NORM_INF), 0.0);
}

/// Columns of row band [y0, y1) holding the strip chart's dot colour.
std::vector<int> dotColumns(const cv::Mat& img, int y0, int y1) {
  std::vector<int> xs;
  for (int x = 0; x < img.cols; ++x)
    for (int y = y0; y < y1; ++y)
      if (img.at<cv::Vec3b>(y, x) == cv::Vec3b(180, 110, 30)) {
        xs.push_back(x);
        break;
      }
  return xs;
}

/// Centre columns of the dots among sorted `columns`: a dot is a run of columns with gaps of at
/// most 3 (the 2 px red mean tick may cross a dot and split it).
std::vector<double> dotCentres(const std::vector<int>& columns) {
  std::vector<double> c;
  for (std::size_t i = 0; i < columns.size();) {
    std::size_t j = i;
    while (j + 1 < columns.size() && columns[j + 1] <= columns[j] + 4) ++j;
    c.push_back(0.5 * (columns[i] + columns[j]));
    i = j + 1;
  }
  return c;
}

TEST(Figures, StripChartPlacesEachRunOnOneSharedAxis) {
  const figures::StripChartLayout L;
  const cv::Mat img = figures::stripChart(
      {{"low", {100.0, 110.0}}, {"high", {200.0, NAN}}, {"none", {}}}, "time [s]", L);
  ASSERT_EQ(img.cols, L.width);
  ASSERT_EQ(img.rows, 2 * L.margin + 3 * L.row_height + L.axis_height);
  const auto band = [&](int r) {
    return dotColumns(img, L.margin + r * L.row_height, L.margin + (r + 1) * L.row_height);
  };
  const std::vector<int> low = band(0), high = band(1), none = band(2);
  ASSERT_FALSE(low.empty());
  ASSERT_FALSE(high.empty());
  EXPECT_TRUE(none.empty());  // "no data", no dots
  // One axis for all rows: 100 s lies left of 110 s, which lies left of 200 s. The axis is
  // linear (the 5 % padding shifts and scales it, which a ratio of differences cancels), so the
  // 110 s dot's centre lies exactly a tenth of the way from the 100 s dot's to the 200 s dot's
  // (up to a pixel of rounding in ~750 px: ±0.002). A log axis would put it at 0.14.
  EXPECT_LT(low.back(), high.front());
  const std::vector<double> lows = dotCentres(low), highs = dotCentres(high);
  ASSERT_EQ(lows.size(), 2u);
  ASSERT_EQ(highs.size(), 1u);
  const double frac_110 = (lows[1] - lows[0]) / (highs[0] - lows[0]);
  EXPECT_NEAR(frac_110, 0.1, 0.01);
}

TEST(Figures, StripChartKeepsAWideStdBarOffTheLabels) {
  // mean 240, std 430: mean - std lies far left of the smallest value.
  const figures::StripChartLayout L;
  const cv::Mat img = figures::stripChart({{"wide", {0.0, 0.0, 100.0, 100.0, 1000.0}}}, "s", L);
  const int yc = L.margin + L.row_height / 2;
  for (int x = 0; x < L.margin; ++x)
    EXPECT_EQ(img.at<cv::Vec3b>(yc, x), cv::Vec3b(255, 255, 255)) << "column " << x;
}

TEST(Figures, StripChartOfEqualOrMissingValuesStillDraws) {
  const cv::Mat same = figures::stripChart({{"a", {5.0, 5.0, 5.0}}}, "s");
  EXPECT_FALSE(dotColumns(same, 0, same.rows).empty());
  const cv::Mat empty = figures::stripChart({{"a", {}}, {"b", {NAN}}}, "s");
  EXPECT_TRUE(dotColumns(empty, 0, empty.rows).empty());
  EXPECT_EQ(figures::stripChart({}, "s").rows,
            2 * figures::StripChartLayout{}.margin + figures::StripChartLayout{}.axis_height);
}

}  // namespace
}  // namespace travex::robot
