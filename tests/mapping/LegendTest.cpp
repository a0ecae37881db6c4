// Figure legends: the image copied unchanged under its title, colour bars that follow the
// colour map, swatches that wrap, text that fits the panel.

#include <gtest/gtest.h>

#include "travex/mapping/Legend.hpp"

namespace travex::mapping {
namespace {

TEST(Legend, FiniteRangeIgnoresUnknownCellsAndDefaultsToTheUnitInterval) {
  Layer l(3, 1);
  l << 2.f, kUnknown, -1.5f;
  EXPECT_EQ(finiteRange(l), std::make_pair(-1.5f, 2.f));
  EXPECT_EQ(finiteRange(Layer::Constant(2, 2, kUnknown)), std::make_pair(0.f, 1.f));
}

TEST(Legend, AnnotateKeepsTheImageAndDrawsItsScaleBelow) {
  const cv::Mat img(40, 400, CV_8UC3, cv::Scalar(10, 200, 30));
  const Legend legend{"A title", ColorBar{0.f, 1.f, Colormap::Viridis, "m"}, {}};
  const cv::Mat out = annotate(img, legend);
  ASSERT_EQ(out.cols, 400);
  ASSERT_GT(out.rows, img.rows + titleHeight());
  // The image is copied unchanged below the title line.
  const cv::Mat inside = out(cv::Rect(0, titleHeight(), img.cols, img.rows));
  EXPECT_EQ(cv::norm(inside, img, cv::NORM_INF), 0.0);
  // The title is drawn (dark ink on white) and the bar runs from the colour map's low end on the
  // left to its high end on the right.
  const cv::Mat title = out(cv::Rect(0, 0, out.cols, titleHeight()));
  double lo_ink = 0, hi_ink = 0;
  cv::minMaxLoc(title.reshape(1), &lo_ink, &hi_ink);
  EXPECT_LT(lo_ink, 100.0);
  Layer ends(2, 1);
  ends << 0.f, 1.f;
  const cv::Mat ref = renderLayer(ends, Colormap::Viridis, {0.f, 1.f});
  const int bar_row = titleHeight() + img.rows + 6 + 7;  // the bar's middle row
  const auto near = [](cv::Vec3b a, cv::Vec3b b) { return cv::norm(cv::Vec3d(a) - cv::Vec3d(b)); };
  EXPECT_LT(near(out.at<cv::Vec3b>(bar_row, 8 + 2), ref.at<cv::Vec3b>(0, 0)), 6.0);
  EXPECT_LT(near(out.at<cv::Vec3b>(bar_row, 400 - 8 - 3), ref.at<cv::Vec3b>(0, 1)), 6.0);
  EXPECT_GT(near(out.at<cv::Vec3b>(bar_row, 200), ref.at<cv::Vec3b>(0, 0)), 50.0);
}

TEST(Legend, AnnotateWidensNarrowImagesAndWrapsSwatches) {
  const cv::Mat img(10, 50, CV_8UC3, cv::Scalar(0, 0, 0));
  const Legend one{"t", {}, {{cv::Vec3b(0, 0, 255), "fast"}, {cv::Vec3b(255, 0, 255), "tall"}}};
  const cv::Mat a = annotate(img, one);
  EXPECT_EQ(a.cols, 360);  // the panel's minimum width
  EXPECT_EQ(a.at<cv::Vec3b>(titleHeight(), 100), cv::Vec3b(255, 255, 255));  // margin
  Legend many{"t", {}, {}};
  for (int i = 0; i < 30; ++i)
    many.swatches.push_back(
        {cv::Vec3b(static_cast<uchar>(8 * i), 0, 0), "terrain class " + std::to_string(i)});
  many.swatches.push_back(unknownSwatch());
  const cv::Mat b = annotate(img, many);
  EXPECT_EQ(b.cols, 360);
  EXPECT_GT(b.rows, a.rows + 5 * 20);  // thirty labels wrap over several rows
  // A title far wider than the panel is shrunk and cut, not drawn past the edge.
  const cv::Mat c = annotate(img, {std::string(400, 'W'), {}, {}});
  EXPECT_EQ(c.cols, 360);
  EXPECT_EQ(c.at<cv::Vec3b>(titleHeight() / 2, 359), cv::Vec3b(255, 255, 255));
}

}  // namespace
}  // namespace travex::mapping
