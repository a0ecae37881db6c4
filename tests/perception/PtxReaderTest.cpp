// The PTX reader, through openCloud() (PtxReader is private to perception).

#include <gtest/gtest.h>

#include "TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/CloudSource.hpp"

namespace travex::perception {
namespace {

using test::sharedData;
using test::TempDir;
using test::writeFile;

// SOURCE.md of ptx_samples: 1065 (15 x 71, RGB + intensity), 15 (15 x 1, intensity only),
// 2 scans of 4 (2x2 and 4x1), 12 records of which 8 are "0 0 0".
TEST(PtxReader, SamplesLoadWithTheirStatedCounts) {
  struct Case {
    const char* file;
    std::size_t records, points, no_return, scans;
    bool color;
  };
  const Case cases[] = {
      {"/ptx_samples/1.2-with-color.ptx", 1065, 1065, 0, 1, true},
      {"/ptx_samples/no-color.ptx", 15, 15, 0, 1, false},
      {"/ptx_samples/multiple-and-transform.ptx", 8, 8, 0, 2, false},
      {"/ptx_samples/complex-transform.ptx", 12, 4, 8, 1, true},
  };
  for (const auto& c : cases) {
    const std::string path = sharedData(c.file);
    TRAVEX_REQUIRE_FILE(path);
    const CloudFile f = readCloudFile(path);
    std::size_t points = 0;
    for (const auto& s : f.scans) {
      points += s.size();
      EXPECT_EQ(s.hasColor(), c.color) << c.file;
      EXPECT_EQ(s.intensities.size(), s.size()) << c.file;
      EXPECT_FALSE(s.organized()) << c.file;  // no-return cells are dropped
    }
    EXPECT_EQ(f.records, c.records) << c.file;
    EXPECT_EQ(points, c.points) << c.file;
    EXPECT_EQ(f.rejected.no_return, c.no_return) << c.file;
    EXPECT_EQ(f.scans.size(), c.scans) << c.file;
  }
}

// Scan 1 holds scan 2's points in scanner coordinates under a matrix that translates by
// (600000, 800000, 400) and scales z by 2: applied once, the scans coincide.
TEST(PtxReader, MultiScanMatricesPutBothScansInOneFrame) {
  const std::string path = sharedData("/ptx_samples/multiple-and-transform.ptx");
  TRAVEX_REQUIRE_FILE(path);
  const CloudFile f = readCloudFile(path);
  ASSERT_EQ(f.scans.size(), 2u);
  const ColoredCloud& a = f.scans[0];
  const ColoredCloud& b = f.scans[1];
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_LT((a.points[i] - b.points[i]).norm(), 1e-6) << "point " << i;
  EXPECT_NEAR(a.points[0].x(), 637012.24, 1e-9);  // 37012.24 + 600000
  EXPECT_NEAR(a.points[0].z(), 431.66, 1e-9);     // 15.83·2 + 400
  EXPECT_EQ(a.scan_index, 0);
  EXPECT_EQ(b.scan_index, 1);
  EXPECT_EQ(a.sensor_origin, Eigen::Vector3d(600000, 800000, 400));
  EXPECT_EQ(b.sensor_origin, Eigen::Vector3d::Zero());
  // The recorded pose is the (non-rigid) matrix itself, so sensor coordinates can be recovered.
  const Eigen::Vector3d raw = a.T_frame_sensor.inverse(Eigen::Affine) * a.points[1];
  EXPECT_NEAR(raw.x(), 36896.33, 1e-6);
  EXPECT_NEAR(raw.z(), 23.195, 1e-9);
}

// complex-transform.ptx: a small rotation and translation; the first valid line is
// "-0.005630 0.645218 -0.440506 0.494911 33 38 24". Expected value computed here from the
// header's matrix with the row-vector convention p' = [p 1]·M.
TEST(PtxReader, RegistrationMatrixActsOnRowVectors) {
  const std::string path = sharedData("/ptx_samples/complex-transform.ptx");
  TRAVEX_REQUIRE_FILE(path);
  Eigen::Matrix4d m;
  m << 0.999979, -0.003604, -0.005365, 0,  //
      0.003613, 0.999992, 0.001630, 0,     //
      0.005359, -0.001650, 0.999984, 0,    //
      -3.028748, -3.819741, -1.384333, 1;
  const Eigen::RowVector4d row(-0.005630, 0.645218, -0.440506, 1.0);
  const Eigen::RowVector4d expected = row * m;
  const ColoredCloud c = readCloud(path);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NEAR(c.points[0].x(), expected(0), 1e-12);
  EXPECT_NEAR(c.points[0].y(), expected(1), 1e-12);
  EXPECT_NEAR(c.points[0].z(), expected(2), 1e-12);
  EXPECT_EQ(c.colors[0], (Rgb8{33, 38, 24}));
  EXPECT_FLOAT_EQ(c.intensities[0], 0.494911f);
  EXPECT_NEAR((c.sensor_origin - Eigen::Vector3d(-3.028748, -3.819741, -1.384333)).norm(), 0,
              1e-12);
}

TEST(PtxReader, TinyChunksGiveTheSamePoints) {
  const std::string path = sharedData("/ptx_samples/1.2-with-color.ptx");
  TRAVEX_REQUIRE_FILE(path);
  const ColoredCloud all = readCloud(path);
  auto source = openCloud(path);
  std::size_t i = 0;
  while (auto chunk = source->next(7)) {
    ASSERT_LE(chunk->size(), 7u);
    for (std::size_t k = 0; k < chunk->size(); ++k, ++i) {
      ASSERT_EQ(chunk->points[k], all.points[i]);
      ASSERT_EQ(chunk->colors[k], all.colors[i]);
    }
  }
  EXPECT_EQ(i, 1065u);
}

const char* kHeader = "2\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";

TEST(PtxReader, NoReturnCellsAreCountedAndWindowsLineEndsRead) {
  TempDir dir;
  writeFile(dir.file("crlf.ptx"), std::string("1\r\n3\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n0 0 1\r\n") +
                                      "1 0 0 0\r\n0 1 0 0\r\n0 0 1 0\r\n0 0 0 1\r\n" +
                                      "0 0 0 0.5\r\n1 2 3 0.25\r\n0 0 0 0.5\r\n");
  const CloudFile f = readCloudFile(dir.file("crlf.ptx"));
  EXPECT_EQ(f.records, 3u);
  EXPECT_EQ(f.rejected.no_return, 2u);
  ASSERT_EQ(f.scans.at(0).size(), 1u);
  EXPECT_EQ(f.scans[0].points[0], Eigen::Vector3d(1, 2, 3));
}

TEST(PtxReader, MalformedFilesNameTheFileAndTheProblem) {
  TempDir dir;
  const std::string pts = "1 2 3 0.5\n4 5 6 0.5\n7 8 9 0.5\n";
  writeFile(dir.file("short.ptx"), kHeader + pts);  // 3 of 4 points
  writeFile(dir.file("header.ptx"), "2\n2\n0 0 0\n1 0 0\n");
  writeFile(dir.file("mixed.ptx"), kHeader + pts + "1 2 3\n");
  writeFile(dir.file("word.ptx"), kHeader + pts + "1 2 x 0.5\n");
  writeFile(dir.file("size.ptx"), "-2\n2\n");
  writeFile(dir.file("matrix.ptx"),
            "1\n1\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 1\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 2 3 0.5\n");
  writeFile(dir.file("allnoreturn.ptx"),
            "1\n2\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
            "0 0 0 0.5\n0 0 0 0.5\n");
  const std::pair<const char*, const char*> cases[] = {{"short.ptx", "truncated"},
                                                       {"header.ptx", "truncated"},
                                                       {"mixed.ptx", "4 values"},
                                                       {"word.ptx", ":14:"},
                                                       {"size.ptx", "invalid size"},
                                                       {"matrix.ptx", "affine"},
                                                       {"allnoreturn.ptx", "no valid point"}};
  for (const auto& [name, needle] : cases) {
    const std::string path = dir.file(name);
    try {
      (void)readCloud(path);
      ADD_FAILURE() << name << " was read";
    } catch (const InvalidInput& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

}  // namespace
}  // namespace travex::perception
