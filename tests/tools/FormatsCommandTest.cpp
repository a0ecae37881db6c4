// `travex map` on broken recordings in the field's formats (issue 7): a truncated copy of each
// format (E57, LAS, bag, PTX, PCD, PLY), an E57 with a bad CRC, a bag without depth and LAZ files
// each give exit 2, exactly one line on stderr naming the file, and no output at all.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/RunTravex.hpp"
#include "travex/perception/BagWriter.hpp"

namespace travex {
namespace {

namespace fs = std::filesystem;
using test::lineCount;
using test::RunResult;
using test::slurp;
using test::TempDir;
using test::writeFile;

const std::string kData = TRAVEX_SHARED_DATA;
/// Flags under which simple.las and 1.2-with-color.ptx (the same Autzen points) map whole.
const std::vector<std::string> kAutzen = {"--cell-size", "10", "--sensor-origin",
                                          "637301,851218,596"};

/// Runs `travex map FILE EXTRA... --out TMP/out` and checks the refusal: exit 2, one line on
/// stderr that names `file` (and contains `needle`), nothing on stdout, no out folder and no
/// temporary (dot) file left in `tmp`.
void expectRefused(const TempDir& tmp, const std::string& file, const std::string& needle = "",
                   const std::vector<std::string>& extra = {}) {
  SCOPED_TRACE(file);
  const fs::path out = tmp.path() / "out";
  std::vector<std::string> args{"map", file};
  args.insert(args.end(), extra.begin(), extra.end());
  args.insert(args.end(), {"--out", out.string()});
  const RunResult r = test::runTravex(args);
  EXPECT_EQ(r.signal, 0) << "killed by signal " << r.signal;
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  if (!needle.empty()) {
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  }
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(out)) << "outputs left in " << out;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  for (const auto& e : fs::directory_iterator(tmp.path()))
    EXPECT_EQ(e.path().filename().string().rfind(".", 0), std::string::npos)
        << "temporary file left: " << e.path();
}

/// Copies of `src` cut to each of `keeps` bytes, mapped one after the other, after checking that
/// `src` itself maps.
void expectTruncatedCopiesRefused(const std::string& src, const std::string& ext,
                                  const std::vector<std::size_t>& keeps,
                                  const std::vector<std::string>& extra = {}) {
  if (!fs::exists(src)) GTEST_SKIP() << "test data missing: " << src;
  const std::string bytes = slurp(src);
  {  // The whole file maps under the same flags: the refusals are about the cut alone.
    TempDir tmp("travex-formats");
    std::vector<std::string> args{"map", src};
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", tmp.file("out")});
    const RunResult whole = test::runTravex(args);
    ASSERT_EQ(whole.code, 0) << src << ": " << whole.err;
  }
  for (std::size_t keep : keeps) {
    ASSERT_LT(keep, bytes.size());
    TempDir tmp("travex-formats");
    const std::string cut = tmp.file("cut-" + std::to_string(keep) + ext);
    writeFile(cut, bytes.substr(0, keep));
    expectRefused(tmp, cut, "", extra);
  }
}

std::size_t sizeOf(const std::string& path) {
  return fs::exists(path) ? static_cast<std::size_t>(fs::file_size(path)) : 0;
}

TEST(FormatsCommand, TruncatedE57IsRefused) {
  const std::string f = kData + "/e57_samples/bunnyDouble.e57";
  const std::size_t n = sizeOf(f);
  expectTruncatedCopiesRefused(f, ".e57", {n - 1, n - 1024, n / 2, 700});
}

TEST(FormatsCommand, TruncatedLasIsRefused) {
  // simple.las spans 3.4 km x 4.6 km and records no sensor position: 10 m cells and a ray origin
  // over its points make the whole file map, so the only fault left is the truncation.
  const std::string f = kData + "/las_samples/simple.las";
  const std::size_t n = sizeOf(f);
  expectTruncatedCopiesRefused(f, ".las", {n - 1, n - 200, n / 2, 300, 100}, kAutzen);
}

TEST(FormatsCommand, TruncatedBagIsRefused) {
  const std::string f = kData + "/realsense_bag/single_depth_color_640x480.bag";
  const std::size_t n = sizeOf(f);
  expectTruncatedCopiesRefused(f, ".bag", {n - 1, n - 5000, n / 2, 4096, 20});
}

TEST(FormatsCommand, BagWithACorruptRecordHeaderIsRefusedInOneLine) {
  // ROS's header parser logs "Error: Received an invalid TCPROS header ..." through
  // console_bridge before rosbag throws; that log once came out as two more stderr lines. The
  // bag header record's first field "op=" loses its '=' here.
  const std::string f = kData + "/realsense_bag/single_depth_color_640x480.bag";
  if (!fs::exists(f)) GTEST_SKIP() << "test data missing: " << f;
  std::string bytes = slurp(f);
  const std::size_t eq = bytes.find("op=");
  ASSERT_NE(eq, std::string::npos);
  bytes[eq + 2] = '_';
  TempDir tmp("travex-formats");
  const std::string bad = tmp.file("no-equals.bag");
  writeFile(bad, bytes);
  expectRefused(tmp, bad, "cannot read ROS bag");
}

TEST(FormatsCommand, TruncatedPtxIsRefused) {
  // The same points as simple.las. Text: cuts that remove whole points (a cut inside the last
  // number could leave a valid file).
  const std::string f = kData + "/ptx_samples/1.2-with-color.ptx";
  const std::size_t n = sizeOf(f);
  expectTruncatedCopiesRefused(f, ".ptx", {n - 200, n / 2, 120, 10}, kAutzen);
}

/// The end of the compressed block of a binary_compressed PCD (after DATA: compressed size,
/// uncompressed size, data), 0 when `bytes` is not one. PCL pads such files beyond the block.
std::size_t compressedPcdDataEnd(const std::string& bytes) {
  const std::string tag = "DATA binary_compressed\n";
  const std::size_t at = bytes.find(tag);
  if (at == std::string::npos || at + tag.size() + 8 > bytes.size()) return 0;
  std::uint32_t compressed = 0;
  std::memcpy(&compressed, bytes.data() + at + tag.size(), 4);
  return at + tag.size() + 8 + compressed;
}

TEST(FormatsCommand, TruncatedPcdIsRefused) {
  const std::string compressed = kData + "/pcl_rgbd/milk_cartoon_all_small_clorox.pcd";
  if (!fs::exists(compressed)) GTEST_SKIP() << "test data missing: " << compressed;
  // milk_cartoon carries 3901 bytes of zero padding after its compressed block: cutting those
  // leaves a complete file, so the cuts go into the block (its last byte, the middle, header).
  const std::size_t end = compressedPcdDataEnd(slurp(compressed));
  ASSERT_GT(end, 1000u);
  ASSERT_LE(end, sizeOf(compressed));
  expectTruncatedCopiesRefused(compressed, ".pcd", {end - 1, end - 100000, end / 2, 300, 100});
  const std::string binary = kData + "/pcl_rgbd/colored_cloud.pcd";
  const std::size_t m = sizeOf(binary);
  expectTruncatedCopiesRefused(binary, ".pcd", {m - 1, m - 100, m / 2});
}

/// A binary little-endian PLY of `n` coloured points on a 1 m × 1 m floor.
std::string binaryPly(int n) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                  "\nproperty float x\nproperty float y\nproperty float z\n"
                  "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (int i = 0; i < n; ++i) {
    const float p[3] = {static_cast<float>(i % 20) * 0.05f, static_cast<float>(i / 20) * 0.05f,
                        0.0f};
    char buf[12];
    std::memcpy(buf, p, 12);
    s.append(buf, 12);
    s.append({static_cast<char>(200), static_cast<char>(30), static_cast<char>(20)});
  }
  return s;
}

TEST(FormatsCommand, TruncatedPlyIsRefused) {
  TempDir src("travex-formats");
  const std::string whole = src.file("floor.ply");
  writeFile(whole, binaryPly(400));
  // The whole file maps (so the refusals below are about the truncation alone).
  {
    TempDir tmp("travex-formats");
    const RunResult ok =
        test::runTravex({"map", whole, "--sensor-origin", "0.5,0.5,1", "--out", tmp.file("out")});
    ASSERT_EQ(ok.code, 0) << ok.err;
  }
  const std::size_t n = sizeOf(whole);
  expectTruncatedCopiesRefused(whole, ".ply", {n - 1, n - 15 * 10, n / 2, 100},
                               {"--sensor-origin", "0.5,0.5,1"});
}

TEST(FormatsCommand, E57WithABadCrcIsRefused) {
  const std::string f = kData + "/e57_samples/bad-crc.e57";
  if (!fs::exists(f)) GTEST_SKIP() << "test data missing: " << f;
  TempDir tmp("travex-formats");
  expectRefused(tmp, f, "CRC");
}

TEST(FormatsCommand, BagWithoutDepthIsRefused) {
  TempDir tmp("travex-formats");
  const std::string path = tmp.file("colour-only.bag");
  {
    // A RealSense-layout recording with only its colour stream.
    perception::BagWriter w(path);
    perception::RealSenseIntrinsics k;
    k.width = 16;
    k.height = 12;
    k.fx = k.fy = 15.0;
    k.cx = 7.5;
    k.cy = 5.5;
    k.model = "Brown Conrady";
    const std::string c = "/device_0/sensor_1/Color_0";
    w.writeString("/device_0/info", 0.0, "travex test device");
    w.writeCameraInfo(c + "/info/camera_info", 0.0, k);
    w.writeTransform(c + "/tf/0", 0.0, Pose3::Identity());
    perception::BagImage img;
    img.stamp = 100.0;
    img.encoding = "rgb8";
    img.width = k.width;
    img.height = k.height;
    img.step = 3 * static_cast<std::size_t>(k.width);
    img.data.assign(img.step * static_cast<std::size_t>(k.height), 128);
    w.writeImage(c + "/image/data", 0.01, img);
    w.close();
  }
  expectRefused(tmp, path, "depth");
}

TEST(FormatsCommand, LazIsRefused) {
  for (const char* name : {"simple.laz", "plane.laz", "append-bug.laz"}) {
    const std::string f = kData + "/las_samples/" + name;
    if (!fs::exists(f)) GTEST_SKIP() << "test data missing: " << f;
    TempDir tmp("travex-formats");
    expectRefused(tmp, f, "LASzip");
  }
}

}  // namespace
}  // namespace travex
