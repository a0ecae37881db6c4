// The exploration figures: gait colours, labels, layer colour maps through mapping's Render,
// overlays, paths drawn at the right pixels, and atomic PNG writing.

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "../tools/RunTravex.hpp"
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

TEST(Figures, FiniteRangeIgnoresUnknownCellsAndDefaultsToTheUnitInterval) {
  Layer l(3, 1);
  l << 2.f, kUnknown, -1.5f;
  EXPECT_EQ(figures::finiteRange(l), std::make_pair(-1.5f, 2.f));
  EXPECT_EQ(figures::finiteRange(Layer::Constant(2, 2, kUnknown)), std::make_pair(0.f, 1.f));
}

TEST(Figures, AnnotateKeepsTheImageAndDrawsItsScaleBelow) {
  const cv::Mat img(40, 400, CV_8UC3, cv::Scalar(10, 200, 30));
  const figures::Legend legend{
      "A title", figures::ColorBar{0.f, 1.f, mapping::Colormap::Viridis, "m"}, {}};
  const cv::Mat out = figures::annotate(img, legend);
  ASSERT_EQ(out.cols, 400);
  ASSERT_GT(out.rows, img.rows + figures::titleHeight());
  // The image is copied unchanged below the title line.
  const cv::Mat inside = out(cv::Rect(0, figures::titleHeight(), img.cols, img.rows));
  EXPECT_EQ(cv::norm(inside, img, cv::NORM_INF), 0.0);
  // The title is drawn (dark ink on white) and the bar runs from the colour map's low end on the
  // left to its high end on the right.
  const cv::Mat title = out(cv::Rect(0, 0, out.cols, figures::titleHeight()));
  double lo_ink = 0, hi_ink = 0;
  cv::minMaxLoc(title.reshape(1), &lo_ink, &hi_ink);
  EXPECT_LT(lo_ink, 100.0);
  Layer ends(2, 1);
  ends << 0.f, 1.f;
  const cv::Mat ref = mapping::renderLayer(ends, mapping::Colormap::Viridis, {0.f, 1.f});
  const int bar_row = figures::titleHeight() + img.rows + 6 + 7;  // the bar's middle row
  const auto near = [](cv::Vec3b a, cv::Vec3b b) { return cv::norm(cv::Vec3d(a) - cv::Vec3d(b)); };
  EXPECT_LT(near(out.at<cv::Vec3b>(bar_row, 8 + 2), ref.at<cv::Vec3b>(0, 0)), 6.0);
  EXPECT_LT(near(out.at<cv::Vec3b>(bar_row, 400 - 8 - 3), ref.at<cv::Vec3b>(0, 1)), 6.0);
  EXPECT_GT(near(out.at<cv::Vec3b>(bar_row, 200), ref.at<cv::Vec3b>(0, 0)), 50.0);
}

TEST(Figures, AnnotateWidensNarrowImagesAndWrapsSwatches) {
  const cv::Mat img(10, 50, CV_8UC3, cv::Scalar(0, 0, 0));
  const figures::Legend one{"t", {}, figures::gaitSwatches({"fast", "tall"})};
  const cv::Mat a = figures::annotate(img, one);
  EXPECT_EQ(a.cols, 360);  // the panel's minimum width
  EXPECT_EQ(a.at<cv::Vec3b>(figures::titleHeight(), 100), cv::Vec3b(255, 255, 255));  // margin
  figures::Legend many{"t", {}, {}};
  for (int i = 0; i < 30; ++i)
    many.swatches.push_back({figures::gaitColor(i), "terrain class " + std::to_string(i)});
  many.swatches.push_back(figures::unknownSwatch());
  const cv::Mat b = figures::annotate(img, many);
  EXPECT_EQ(b.cols, 360);
  EXPECT_GT(b.rows, a.rows + 5 * 20);  // thirty labels wrap over several rows
  // A title far wider than the panel is shrunk and cut, not drawn past the edge.
  const cv::Mat c = figures::annotate(img, {std::string(400, 'W'), {}, {}});
  EXPECT_EQ(c.cols, 360);
  EXPECT_EQ(c.at<cv::Vec3b>(figures::titleHeight() / 2, 359), cv::Vec3b(255, 255, 255));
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

}  // namespace
}  // namespace travex::robot
