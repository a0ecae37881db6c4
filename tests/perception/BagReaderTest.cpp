#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/BagReader.hpp"
#include "travex/perception/BagWriter.hpp"
#include "travex/perception/CloudSource.hpp"

namespace fs = std::filesystem;
using travex::InvalidConfig;
using travex::InvalidInput;
using travex::Pose3;
using travex::Rgb8;
using travex::perception::BagImage;
using travex::perception::BagInfo;
using travex::perception::BagPointCloud2;
using travex::perception::BagPointField;
using travex::perception::BagReader;
using travex::perception::BagWriter;
using travex::perception::ColoredCloud;
using travex::perception::RealSenseIntrinsics;

using travex::perception::test::errorOf;
using travex::perception::test::TempDir;
namespace {

const std::string kBag = TRAVEX_SHARED_DATA "/realsense_bag/single_depth_color_640x480.bag";

#define REQUIRE_SAMPLE() \
  if (!fs::exists(kBag)) GTEST_SKIP() << "no RealSense sample " << kBag

/// Every chunk of a reader, grouped by frame (scan_index).
std::vector<std::vector<ColoredCloud>> framesOf(BagReader& r, std::size_t chunk = 100000) {
  std::vector<std::vector<ColoredCloud>> frames;
  int last = -1;
  while (auto c = r.next(chunk)) {
    EXPECT_FALSE(c->empty());
    EXPECT_LE(c->size(), std::max<std::size_t>(chunk, c->width > 0 ? c->width : 1));
    if (c->scan_index != last) frames.emplace_back();
    last = c->scan_index;
    frames.back().push_back(std::move(*c));
  }
  return frames;
}

std::size_t pointsOf(const std::vector<ColoredCloud>& chunks) {
  std::size_t n = 0;
  for (const auto& c : chunks) n += c.size();
  return n;
}

RealSenseIntrinsics camera(int w, int h, double f, const std::string& model = "Brown Conrady",
                           std::array<double, 5> d = {}) {
  RealSenseIntrinsics k;
  k.width = w;
  k.height = h;
  k.fx = f;
  k.fy = f * 1.01;
  k.cx = 0.5 * (w - 1) + 1.5;
  k.cy = 0.5 * (h - 1) - 2.0;
  k.model = model;
  k.coeffs = d;
  return k;
}

/// Writes a RealSense-layout bag of a plane at depth `z0` [m] seen by a depth camera, and a
/// colour camera `baseline` [m] to its right whose pixel (u, v) has colour (u, v, 77).
void writeRealSenseBag(const std::string& path, const RealSenseIntrinsics& kd,
                       const RealSenseIntrinsics& kc, double z0, double baseline, int depth_frames,
                       bool with_color = true, bool with_depth = true) {
  BagWriter w(path);
  const std::string d = "/device_0/sensor_0/Depth_0", c = "/device_0/sensor_1/Color_0";
  w.writeString("/device_0/info", 0.0, "travex test device");
  if (with_depth) {
    w.writeCameraInfo(d + "/info/camera_info", 0.0, kd);
    w.writeTransform(d + "/tf/0", 0.0, Pose3::Identity());
    w.writeFloat32("/device_0/sensor_0/option/Depth Units/value", 0.0, 0.0001f);
  }
  if (with_color) {
    w.writeCameraInfo(c + "/info/camera_info", 0.0, kc);
    Pose3 T = Pose3::Identity();  // extrinsics depth → colour: p_c = p_d − (baseline, 0, 0)
    T.translation() = Eigen::Vector3d(-baseline, 0, 0);
    w.writeTransform(c + "/tf/0", 0.0, T);
    BagImage img;
    img.stamp = 100.0;
    img.encoding = "bgr8";
    img.width = kc.width;
    img.height = kc.height;
    img.step = 3 * static_cast<std::size_t>(kc.width);
    img.data.resize(img.step * kc.height);
    for (int v = 0; v < kc.height; ++v)
      for (int u = 0; u < kc.width; ++u) {
        std::uint8_t* p = img.data.data() + v * img.step + 3 * u;
        p[0] = 77;  // b
        p[1] = static_cast<std::uint8_t>(v);
        p[2] = static_cast<std::uint8_t>(u);
      }
    w.writeImage(c + "/image/data", 0.01, img);
  }
  for (int f = 0; f < depth_frames && with_depth; ++f) {
    BagImage img;
    img.stamp = 100.0 + 0.1 * f;
    img.encoding = "mono16";
    img.width = kd.width;
    img.height = kd.height;
    img.step = 2 * static_cast<std::size_t>(kd.width);
    img.data.resize(img.step * kd.height);
    for (int v = 0; v < kd.height; ++v)
      for (int u = 0; u < kd.width; ++u) {
        // Zero (no return) on a diagonal, else the plane at z0 (depth unit 0.1 mm).
        const std::uint16_t raw = u == v ? 0 : static_cast<std::uint16_t>(std::lround(z0 / 0.0001));
        std::memcpy(img.data.data() + v * img.step + 2 * u, &raw, 2);
      }
    w.writeImage(d + "/image/data", 0.02 + 0.1 * f, img);
  }
}

}  // namespace

// ---- The RealSense sample ------------------------------------------------------------------

TEST(BagReader, RealSenseSampleHasTheStreamsOfSourceMd) {
  REQUIRE_SAMPLE();
  BagReader r(kBag);
  const BagInfo& info = r.info();
  EXPECT_EQ(info.kind, BagInfo::Kind::RealSense);
  EXPECT_EQ(info.topic, "/device_0/sensor_0/Depth_0/image/data");
  EXPECT_EQ(info.color_topic, "/device_0/sensor_1/Color_0/image/data");
  EXPECT_EQ(info.frames, 2u);
  EXPECT_EQ(info.color_frames, 1u);
  EXPECT_TRUE(info.depth_unit_recorded);
  EXPECT_EQ(info.depth_unit, 0.001);  // the float 0.001f read as the decimal it stands for
  EXPECT_EQ(info.depth.width, 640);
  EXPECT_EQ(info.depth.height, 480);
  EXPECT_NEAR(info.depth.fx, 390.431, 1e-3);
  EXPECT_NEAR(info.depth.fy, 390.431, 1e-3);
  EXPECT_NEAR(info.depth.cx, 331.388, 1e-3);
  EXPECT_NEAR(info.depth.cy, 242.187, 1e-3);
  EXPECT_NEAR(info.color.fx, 613.204, 1e-3);
  EXPECT_NEAR(info.color.fy, 613.419, 1e-3);
  EXPECT_NEAR(info.color.cx, 319.939, 1e-3);
  EXPECT_NEAR(info.color.cy, 239.183, 1e-3);
  EXPECT_EQ(info.depth.model, "Brown Conrady");
  EXPECT_TRUE(info.depth.pinhole());
  // D435: the colour imager sits about 15 mm beside the depth origin, nearly parallel.
  EXPECT_NEAR(info.T_color_depth.translation().x(), 0.0143, 5e-4);
  EXPECT_LT(Eigen::AngleAxisd(info.T_color_depth.linear()).angle(), 0.02);
  EXPECT_EQ(r.recordsTotal(), 2u * 640 * 480);
}

TEST(BagReader, RealSenseSampleGivesTwoColouredOrganizedFramesInTheDepthOpticalFrame) {
  REQUIRE_SAMPLE();
  BagReader r(kBag);
  const auto frames = framesOf(r, 50000);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(r.framesRead(), 2u);
  EXPECT_EQ(r.recordsRead(), 2u * 640 * 480);
  std::size_t finite = 0;
  for (std::size_t f = 0; f < 2; ++f) {
    int rows = 0;
    for (const ColoredCloud& c : frames[f]) {
      EXPECT_EQ(c.scan_index, static_cast<int>(f));
      EXPECT_EQ(c.frame, "camera_depth_optical_frame");
      EXPECT_TRUE(c.hasColor());
      EXPECT_EQ(c.width, 640);  // whole image rows of a depth camera
      EXPECT_EQ(c.size(), static_cast<std::size_t>(c.width) * c.height);
      rows += c.height;
      EXPECT_NEAR(c.stamp, f == 0 ? 360.815 : 360.982, 2e-3);
      for (const auto& p : c.points) {
        if (!p.allFinite()) continue;
        ++finite;
        // SOURCE.md: raw depth 341…3182 at 1 mm per count.
        ASSERT_GE(p.z(), 0.341 - 1e-9);
        ASSERT_LE(p.z(), 3.182 + 1e-9);
      }
    }
    EXPECT_EQ(rows, 480);
    EXPECT_EQ(pointsOf(frames[f]), 640u * 480);
  }
  // Every pixel is delivered once: a point, or NaN for no depth or no colour.
  EXPECT_EQ(r.rejected().total(), 0u);
  EXPECT_EQ(finite + r.pixelsWithoutDepth() + r.pixelsOutsideColor(), 2u * 640 * 480);
  // SOURCE.md: about 286.5k of 307.2k pixels per frame are non-zero.
  EXPECT_NEAR(static_cast<double>(2u * 640 * 480 - r.pixelsWithoutDepth()) / 2.0, 286.5e3, 1.5e3);
  // The colour camera's narrower view (fx 613 vs 390 px at the same 640 × 480) covers about
  // (390/613)² ≈ 40 % of the depth image: the rest has no colour.
  const double seen =
      static_cast<double>(finite) / static_cast<double>(finite + r.pixelsOutsideColor());
  EXPECT_GT(seen, 0.33);
  EXPECT_LT(seen, 0.50);
}

TEST(BagReader, KeepUncoloredDeliversTheCroppedPointsWithoutColour) {
  REQUIRE_SAMPLE();
  BagReader::Options o;
  o.keep_uncolored = true;
  BagReader r(kBag, o);
  const auto frames = framesOf(r);
  std::size_t colored = 0, plain = 0;
  for (const auto& f : frames)
    for (const auto& c : f) (c.hasColor() ? colored : plain) += c.size();
  EXPECT_EQ(r.rejected().range, 0u);
  EXPECT_EQ(r.rejected().no_return, r.pixelsWithoutDepth());
  EXPECT_EQ(plain, r.pixelsOutsideColor());
  EXPECT_GT(plain, colored);
  EXPECT_EQ(colored + plain + r.rejected().no_return, 2u * 640 * 480);
  for (const auto& f : frames)
    for (const auto& c : f) {
      EXPECT_FALSE(c.organized());
      for (const auto& p : c.points) ASSERT_TRUE(p.allFinite());
    }
}

TEST(BagReader, FrameRangeSelectsFrames) {
  REQUIRE_SAMPLE();
  BagReader::Options o;
  travex::perception::parseBagFrameRange("1:", o);
  BagReader second(kBag, o);
  const auto a = framesOf(second);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0][0].scan_index, 1);
  EXPECT_NEAR(a[0][0].stamp, 360.982, 2e-3);
  EXPECT_EQ(second.recordsRead(), 640u * 480);
  EXPECT_EQ(second.recordsTotal(), 640u * 480);

  travex::perception::parseBagFrameRange("0", o);
  BagReader first(kBag, o);
  const auto b = framesOf(first);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0][0].scan_index, 0);

  travex::perception::parseBagFrameRange("5:", o);
  EXPECT_THROW(BagReader(kBag, o), InvalidConfig);
}

TEST(BagReader, ParseFrameRange) {
  BagReader::Options o;
  travex::perception::parseBagFrameRange("3:7", o);
  EXPECT_EQ(o.first_frame, 3u);
  EXPECT_EQ(o.end_frame, 7u);
  travex::perception::parseBagFrameRange(":4", o);
  EXPECT_EQ(o.first_frame, 0u);
  EXPECT_EQ(o.end_frame, 4u);
  travex::perception::parseBagFrameRange("2:", o);
  EXPECT_EQ(o.first_frame, 2u);
  EXPECT_FALSE(o.end_frame);
  travex::perception::parseBagFrameRange("9", o);
  EXPECT_EQ(o.first_frame, 9u);
  EXPECT_EQ(o.end_frame, 10u);
  for (const char* bad : {"", "a:b", "3:3", "5:2", "-1:", "1:2:3", "1.5"})
    EXPECT_THROW(travex::perception::parseBagFrameRange(bad, o), InvalidConfig) << bad;
}

TEST(BagReader, TruncatedCopiesOfTheSampleAreInvalidInput) {
  REQUIRE_SAMPLE();
  TempDir tmp;
  const std::string bytes = travex::test::slurp(kBag);
  for (std::size_t keep : {bytes.size() - 1, bytes.size() - 5000, bytes.size() / 2,
                           std::size_t{4096}, std::size_t{20}}) {
    const std::string path = tmp.file("cut.bag");
    travex::test::writeFile(path, bytes.substr(0, keep));
    const std::string msg = errorOf([&] {
      auto s = travex::perception::openCloud(path);
      while (s->next(100000)) {
      }
    });
    EXPECT_NE(msg.find(path), std::string::npos) << keep << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

// ---- Synthetic RealSense recordings --------------------------------------------------------

TEST(BagReader, AlignsColourToDepthThroughTheExtrinsics) {
  TempDir tmp;
  const auto kd = camera(64, 48, 50.0);
  const auto kc = camera(100, 80, 60.0);  // wider than the depth camera: sees every point
  const double z0 = 2.0, baseline = 0.05;
  const std::string path = tmp.file("plane.bag");
  writeRealSenseBag(path, kd, kc, z0, baseline, 2);
  BagReader r(path);
  EXPECT_EQ(r.info().depth_unit, 0.0001);
  EXPECT_EQ(r.info().color_encoding, "");  // known once a colour frame is decoded
  const auto frames = framesOf(r);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(r.info().color_encoding, "bgr8");
  EXPECT_EQ(r.pixelsWithoutDepth(), 2u * 48);  // the zero diagonal
  EXPECT_EQ(r.pixelsOutsideColor(), 0u);
  ASSERT_EQ(frames[0].size(), 1u);
  const ColoredCloud& c = frames[0][0];
  ASSERT_EQ(c.width, 64);
  ASSERT_EQ(c.height, 48);
  for (int v = 0; v < 48; ++v)
    for (int u = 0; u < 64; ++u) {
      const Eigen::Vector3d& p = c.points[static_cast<std::size_t>(v) * 64 + u];
      if (u == v) {
        EXPECT_TRUE(std::isnan(p.z()));
        continue;
      }
      // The depth pixel (u, v) sits at ((u − cx)/fx·z, (v − cy)/fy·z, z) …
      ASSERT_NEAR(p.z(), z0, 1e-12);
      ASSERT_NEAR(p.x(), (u - kd.cx) / kd.fx * z0, 1e-12);
      ASSERT_NEAR(p.y(), (v - kd.cy) / kd.fy * z0, 1e-12);
      // … and sees the colour pixel u' = fx'·(x − b)/z + cx', v' = fy'·y/z + cy'.
      const double uc = kc.fx * (p.x() - baseline) / p.z() + kc.cx;
      const double vc = kc.fy * p.y() / p.z() + kc.cy;
      const Rgb8 want{static_cast<std::uint8_t>(std::lround(uc)),
                      static_cast<std::uint8_t>(std::lround(vc)), 77};
      ASSERT_TRUE(c.colors[static_cast<std::size_t>(v) * 64 + u] == want) << u << "," << v;
    }
}

TEST(BagReader, NoColourFrameCloseInTimeGivesColourlessFrames) {
  TempDir tmp;
  const auto kd = camera(16, 12, 15.0), kc = camera(16, 12, 15.0);
  const std::string path = tmp.file("late.bag");
  writeRealSenseBag(path, kd, kc, 1.0, 0.0, 8);  // depth stamps 100.0 … 100.7, colour 100.0
  BagReader::Options o;
  o.max_color_offset = 0.25;
  BagReader r(path, o);
  const auto frames = framesOf(r);
  ASSERT_EQ(frames.size(), 8u);
  for (std::size_t f = 0; f < 8; ++f)
    for (const auto& c : frames[f]) EXPECT_EQ(c.hasColor(), f <= 2) << f;  // |Δt| ≤ 0.25 s
  // A depth-only recording: colourless, nothing cropped.
  const std::string depth_only = tmp.file("depth.bag");
  writeRealSenseBag(depth_only, kd, kc, 1.0, 0.0, 1, false);
  BagReader d(depth_only);
  EXPECT_TRUE(d.info().color_topic.empty());
  const auto f = framesOf(d);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_FALSE(f[0][0].hasColor());
  EXPECT_TRUE(f[0][0].organized());
  std::size_t finite = 0;
  for (const auto& p : f[0][0].points) finite += p.allFinite();
  EXPECT_EQ(finite, 16u * 12 - 12);
}

TEST(BagReader, DistortionModelsProjectAndDeprojectConsistently) {
  for (const char* model :
       {"Brown Conrady", "Modified Brown Conrady", "Inverse Brown Conrady", "plumb_bob"}) {
    SCOPED_TRACE(model);
    const auto k = camera(640, 480, 600.0, model, {0.08, -0.05, 0.001, -0.002, 0.01});
    EXPECT_FALSE(k.pinhole());
    for (double u : {5.0, 100.0, 320.0, 600.0})
      for (double v : {3.0, 240.0, 470.0}) {
        const Eigen::Vector3d p = k.deproject(u, v, 1.7);
        EXPECT_NEAR(p.z(), 1.7, 1e-12);
        const auto px = k.project(p);
        ASSERT_TRUE(px);
        EXPECT_NEAR(px->x(), u, 1e-6);
        EXPECT_NEAR(px->y(), v, 1e-6);
      }
  }
  // Brown–Conrady projection against the closed form at one point.
  const auto k = camera(640, 480, 600.0, "Brown Conrady", {0.1, 0.01, 0.002, 0.003, 0.0});
  const double x = 0.2, y = -0.1, r2 = x * x + y * y, f = 1 + 0.1 * r2 + 0.01 * r2 * r2;
  const double xd = x * f + 2 * 0.002 * x * y + 0.003 * (r2 + 2 * x * x);
  const double yd = y * f + 2 * 0.003 * x * y + 0.002 * (r2 + 2 * y * y);
  const auto px = k.project(Eigen::Vector3d(x, y, 1.0));
  EXPECT_NEAR(px->x(), k.fx * xd + k.cx, 1e-9);
  EXPECT_NEAR(px->y(), k.fy * yd + k.cy, 1e-9);
  EXPECT_FALSE(k.project(Eigen::Vector3d(0, 0, -1)));
  // plumb_bob is ROS's name for the same model: the same closed form.
  const auto pb = camera(640, 480, 600.0, "plumb_bob", {0.1, 0.01, 0.002, 0.003, 0.0});
  EXPECT_NEAR(pb.project(Eigen::Vector3d(x, y, 1.0))->x(), pb.fx * xd + pb.cx, 1e-9);
  EXPECT_NEAR(pb.project(Eigen::Vector3d(x, y, 1.0))->y(), pb.fy * yd + pb.cy, 1e-9);
  {
    // Modified Brown–Conrady (librealsense: "tangential distortion is applied to radially
    // distorted points"; r² stays that of the undistorted point): x' = x·f, y' = y·f, then
    // x_d = x' + 2·p1·x'y' + p2·(r² + 2x'²), y_d = y' + 2·p2·x'y' + p1·(r² + 2y'²). The
    // coefficients include k3 = c[4] so that a dropped r⁶ term shows too.
    const auto km =
        camera(640, 480, 600.0, "Modified Brown Conrady", {0.1, 0.01, 0.02, 0.03, 0.02});
    const double fm = 1 + 0.1 * r2 + 0.01 * r2 * r2 + 0.02 * r2 * r2 * r2;
    const double xr = x * fm, yr = y * fm;
    const double xm = xr + 2 * 0.02 * xr * yr + 0.03 * (r2 + 2 * xr * xr);
    const double ym = yr + 2 * 0.03 * xr * yr + 0.02 * (r2 + 2 * yr * yr);
    const auto pm = km.project(Eigen::Vector3d(2 * x, 2 * y, 2.0));  // same ray, z = 2
    ASSERT_TRUE(pm);
    EXPECT_NEAR(pm->x(), km.fx * xm + km.cx, 1e-9);
    EXPECT_NEAR(pm->y(), km.fy * ym + km.cy, 1e-9);
    // It differs from plain Brown–Conrady with the same coefficients by ≫ the tolerance [px].
    EXPECT_GT(km.fx * std::abs(xm - (x * fm + 2 * 0.02 * x * y + 0.03 * (r2 + 2 * x * x))), 1e-3);
  }
  {
    // Inverse Brown–Conrady ("undistorts image instead of distorting it"): the coefficients map
    // the pixel's normalised coordinates (x_n, y_n) to undistorted ones in closed form, so
    // deprojection is x_u = x_n·f + 2·p1·x_n·y_n + p2·(r² + 2x_n²), and likewise y_u, with r² and
    // f of (x_n, y_n); the point is (x_u·z, y_u·z, z).
    const auto ki =
        camera(640, 480, 600.0, "Inverse Brown Conrady", {0.1, 0.01, 0.002, 0.003, 0.02});
    const double u = 470.0, v = 180.0,
                 z = 1.5;  // x_n = 0.25, y_n = −0.1 (fx = 600, c = (320, 240))
    const double xn = (u - ki.cx) / ki.fx, yn = (v - ki.cy) / ki.fy;
    const double rn2 = xn * xn + yn * yn;
    const double fi = 1 + 0.1 * rn2 + 0.01 * rn2 * rn2 + 0.02 * rn2 * rn2 * rn2;
    const double xu = xn * fi + 2 * 0.002 * xn * yn + 0.003 * (rn2 + 2 * xn * xn);
    const double yu = yn * fi + 2 * 0.003 * xn * yn + 0.002 * (rn2 + 2 * yn * yn);
    const Eigen::Vector3d pi = ki.deproject(u, v, z);
    EXPECT_NEAR(pi.x(), xu * z, 1e-9);
    EXPECT_NEAR(pi.y(), yu * z, 1e-9);
    EXPECT_DOUBLE_EQ(pi.z(), z);
    // … and projection is its inverse: that undistorted point lands back on (u, v).
    const auto back = ki.project(Eigen::Vector3d(xu, yu, 1.0));
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->x(), u, 1e-6);
    EXPECT_NEAR(back->y(), v, 1e-6);
  }
  const auto fisheye = camera(64, 48, 50.0, "Kannala Brandt4", {0.1, 0, 0, 0, 0});
  EXPECT_THROW((void)fisheye.project(Eigen::Vector3d(0, 0, 1)), InvalidInput);
}

TEST(BagReader, BagWithoutDepthIsInvalidInput) {
  TempDir tmp;
  const auto kc = camera(16, 12, 15.0);
  const std::string path = tmp.file("colour_only.bag");
  writeRealSenseBag(path, kc, kc, 1.0, 0.0, 0, true, false);
  const std::string msg = errorOf([&] { BagReader r(path); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("no depth"), std::string::npos) << msg;
  // A depth stream without camera_info cannot be deprojected.
  {
    BagWriter w(tmp.file("no_info.bag"));
    BagImage img;
    img.encoding = "mono16";
    img.width = img.height = 2;
    img.step = 4;
    img.data.assign(8, 1);
    w.writeImage("/device_0/sensor_0/Depth_0/image/data", 0.0, img);
  }
  EXPECT_NE(errorOf([&] { BagReader r(tmp.file("no_info.bag")); }).find("camera_info"),
            std::string::npos);
  // Not a bag at all.
  std::ofstream(tmp.file("junk.bag")) << "hello";
  EXPECT_NE(errorOf([&] { BagReader r(tmp.file("junk.bag")); }).find("not a ROS bag"),
            std::string::npos);
}

// ---- PointCloud2 bags ----------------------------------------------------------------------

TEST(BagReader, PointCloud2FramesWithPackedColourAndIntensity) {
  TempDir tmp;
  const std::string path = tmp.file("clouds.bag");
  std::vector<ColoredCloud> written;
  {
    BagWriter w(path);
    w.writeString("/note", 0.0, "two clouds");
    for (int f = 0; f < 3; ++f) {
      ColoredCloud c;
      c.frame = "velodyne";
      c.stamp = 50.0 + f;
      for (int i = 0; i < 1000; ++i) {
        c.points.emplace_back(0.01 * i, -0.5 * f, 0.25 * (i % 7));
        c.colors.push_back(
            Rgb8{static_cast<std::uint8_t>(i % 256), static_cast<std::uint8_t>(f * 40), 255});
        c.intensities.push_back(static_cast<float>(i) / 1000.0f);
      }
      w.writeCloud("/points", 50.0 + f, c);
      written.push_back(c);
    }
    w.close();
  }
  BagReader r(path);
  EXPECT_EQ(r.info().kind, BagInfo::Kind::PointCloud2);
  EXPECT_EQ(r.info().topic, "/points");
  EXPECT_EQ(r.info().frames, 3u);
  const auto frames = framesOf(r, 400);
  ASSERT_EQ(frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    ASSERT_EQ(frames[f].size(), 3u);  // 400 + 400 + 200
    std::size_t k = 0;
    for (const auto& c : frames[f]) {
      EXPECT_EQ(c.frame, "velodyne");
      EXPECT_DOUBLE_EQ(c.stamp, 50.0 + f);
      EXPECT_FALSE(c.organized());
      for (std::size_t i = 0; i < c.size(); ++i, ++k) {
        ASSERT_LE((c.points[i] - written[f].points[k]).norm(), 1e-6);
        ASSERT_TRUE(c.colors[i] == written[f].colors[k]);
        ASSERT_FLOAT_EQ(c.intensities[i], written[f].intensities[k]);
      }
    }
    EXPECT_EQ(k, 1000u);
  }
  EXPECT_EQ(r.recordsRead(), 3000u);
}

TEST(BagReader, PointCloud2LayoutsDoublesSeparateColourOrganizedNan) {
  TempDir tmp;
  const std::string path = tmp.file("layouts.bag");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    BagWriter w(path);
    // FLOAT64 x, y, z with padding, separate UINT8 r, g, b; organized 4 × 3 with a NaN pixel.
    BagPointCloud2 m;
    m.frame_id = "lidar";
    m.stamp = 7.5;
    m.width = 4;
    m.height = 3;
    m.fields = {{"x", 0, BagPointField::kFloat64, 1},  {"y", 8, BagPointField::kFloat64, 1},
                {"z", 16, BagPointField::kFloat64, 1}, {"r", 28, BagPointField::kUint8, 1},
                {"g", 29, BagPointField::kUint8, 1},   {"b", 30, BagPointField::kUint8, 1}};
    m.point_step = 32;
    m.row_step = 4 * 32 + 8;  // row padding
    m.data.assign(m.row_step * 3, 0);
    for (int v = 0; v < 3; ++v)
      for (int u = 0; u < 4; ++u) {
        std::uint8_t* p = m.data.data() + v * m.row_step + u * m.point_step;
        const double xyz[3] = {u == 2 && v == 1 ? nan : 1000000.0 + u, 2.0 * v, 0.125};
        std::memcpy(p, xyz, 24);
        p[28] = static_cast<std::uint8_t>(10 * u);
        p[29] = static_cast<std::uint8_t>(10 * v);
        p[30] = 5;
      }
    w.writePointCloud2("/organized", 1.0, m);
    // A second topic with fewer messages: not chosen by default.
    ColoredCloud one;
    one.points = {Eigen::Vector3d(1, 2, 3)};
    w.writeCloud("/other", 2.0, one);
    w.writeCloud("/organized_not", 3.0, one);
    w.writePointCloud2("/organized", 4.0, m);
  }
  BagReader r(path);
  EXPECT_EQ(r.info().topic, "/organized");
  EXPECT_EQ(r.info().frames, 2u);
  auto c = r.next(9);  // 9 points allow two whole rows of 4
  ASSERT_TRUE(c);
  EXPECT_EQ(c->width, 4);
  EXPECT_EQ(c->height, 2);
  ASSERT_EQ(c->size(), 8u);
  EXPECT_EQ(c->points[5], Eigen::Vector3d(1000001.0, 2.0, 0.125));
  EXPECT_TRUE(std::isnan(c->points[6].x()));  // NaN kept in an organized cloud
  EXPECT_TRUE(c->colors[5] == (Rgb8{10, 10, 5}));
  EXPECT_EQ(c->frame, "lidar");
  EXPECT_DOUBLE_EQ(c->stamp, 7.5);
  c = r.next(2);  // narrower than a row: still one whole row
  ASSERT_TRUE(c);
  EXPECT_EQ(c->size(), 4u);
  EXPECT_EQ(c->height, 1);

  BagReader::Options o;
  o.topic = "/other";
  BagReader other(path, o);
  auto d = other.next(10);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->points.at(0), Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(d->hasColor());
  o.topic = "/missing";
  EXPECT_NE(errorOf([&] { BagReader x(path, o); }).find("/missing"), std::string::npos);
}

TEST(BagReader, OpenCloudReadsBags) {
  REQUIRE_SAMPLE();
  EXPECT_TRUE(travex::perception::isCloudFormat("x.bag"));
  const auto file = travex::perception::readCloudFile(kBag);
  ASSERT_EQ(file.scans.size(), 2u);
  EXPECT_EQ(file.records, 2u * 640 * 480);
  EXPECT_TRUE(file.scans[0].hasColor());
}
