#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "LasTestWriter.hpp"
#include "TestFiles.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Random.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/LasReader.hpp"

namespace fs = std::filesystem;
using travex::InvalidInput;
using travex::Rgb8;
using travex::perception::ColoredCloud;
using travex::perception::LasColorDepth;
using travex::perception::LasReader;
using travex::perception::readLasHeader;
using travex::test::LasPoint;
using travex::test::LasWriteOptions;
using travex::test::writeLas;

using travex::perception::test::errorOf;
using travex::perception::test::TempDir;
namespace {

const std::string kDir = TRAVEX_SHARED_DATA "/las_samples/";

#define REQUIRE_SAMPLES() \
  if (!fs::exists(kDir + "simple.las")) GTEST_SKIP() << "no LAS samples in " << kDir

struct All {
  ColoredCloud cloud;
  std::size_t chunks = 0;
};

All readAll(LasReader& r, std::size_t chunk = 1000) {
  All a;
  while (auto c = r.next(chunk)) {
    EXPECT_FALSE(c->empty());
    EXPECT_LE(c->size(), chunk);
    EXPECT_EQ(c->frame, "file");
    ++a.chunks;
    a.cloud.points.insert(a.cloud.points.end(), c->points.begin(), c->points.end());
    a.cloud.colors.insert(a.cloud.colors.end(), c->colors.begin(), c->colors.end());
    a.cloud.intensities.insert(a.cloud.intensities.end(), c->intensities.begin(),
                               c->intensities.end());
  }
  return a;
}

All readAll(const std::string& path, std::size_t chunk = 1000) {
  LasReader r(path);
  return readAll(r, chunk);
}

int maxChannel(const ColoredCloud& c) {
  int m = 0;
  for (const auto& x : c.colors) m = std::max({m, int{x.r}, int{x.g}, int{x.b}});
  return m;
}

std::vector<LasPoint> randomPoints(std::size_t n, std::uint64_t seed, Eigen::Vector3d base,
                                   std::uint16_t max_color) {
  auto rng = travex::makeRng(seed, "las");
  std::vector<LasPoint> pts(n);
  for (auto& q : pts) {
    // Coordinates on the 1 mm grid the writer stores (scale 0.001).
    for (int a = 0; a < 3; ++a)
      q.p[a] = base[a] + 0.001 * static_cast<double>(travex::uniformIndex(rng, 2000000));
    q.intensity = static_cast<std::uint16_t>(travex::uniformIndex(rng, 65536));
    q.r = static_cast<std::uint16_t>(travex::uniformIndex(rng, max_color + 1u));
    q.g = static_cast<std::uint16_t>(travex::uniformIndex(rng, max_color + 1u));
    q.b = static_cast<std::uint16_t>(travex::uniformIndex(rng, max_color + 1u));
    q.gps_time = travex::uniform01(rng);
  }
  return pts;
}

}  // namespace

TEST(LasReader, SamplesReadWithSourceMdCountsExtentsAndColourDepths) {
  REQUIRE_SAMPLES();
  struct Expect {
    std::size_t points;
    LasColorDepth depth;
    int max_channel;  ///< largest 8-bit channel value after scaling
    Eigen::Vector3d lo, hi;
  };
  const std::vector<std::pair<std::string, Expect>> expect{
      // simple.las: 8-bit values (max 249) in the 16-bit fields: kept as they are.
      {"simple.las",
       {1065,
        LasColorDepth::Bits8,
        249,
        {635619.85, 848899.70, 406.59},
        {638982.55, 853535.43, 586.38}}},
      // sample_c.las: true 16-bit colour, max 54272 → round(54272·255/65535) = 211.
      {"sample_c.las",
       {14408,
        LasColorDepth::Bits16,
        211,
        {674521.92, 1206740.08, 627.53},
        {674605.32, 1206814.96, 656.23}}},
      {"warsaw_small.las",
       {3000,
        LasColorDepth::Bits16,
        -1,
        {639913.26, 485143.14, 84.70},
        {639946.75, 485175.91, 104.55}}},
  };
  for (const auto& [name, want] : expect) {
    SCOPED_TRACE(name);
    LasReader r(kDir + name);
    EXPECT_EQ(r.header().version_major, 1);
    EXPECT_EQ(r.header().version_minor, 2);
    EXPECT_EQ(r.header().point_format, 3);
    EXPECT_EQ(r.header().point_count, want.points);
    EXPECT_EQ(r.recordsTotal(), want.points);
    EXPECT_EQ(r.colorDepth(), want.depth);
    const All a = readAll(r, 4000);
    EXPECT_EQ(a.cloud.size(), want.points);
    EXPECT_EQ(a.cloud.colors.size(), want.points);
    EXPECT_EQ(a.cloud.intensities.size(), want.points);
    EXPECT_EQ(r.recordsRead(), want.points);
    EXPECT_EQ(r.rejected().total(), 0u);
    EXPECT_EQ(r.colorClamped(), 0u);
    if (want.max_channel >= 0) {
      EXPECT_EQ(maxChannel(a.cloud), want.max_channel);
    }
    EXPECT_GT(maxChannel(a.cloud), 100);  // never the 1/257 darkening of 8-bit values
    // The header bounds (SOURCE.md's extents) hold every point, and are reached.
    Eigen::Vector3d lo = a.cloud.points[0], hi = lo;
    for (const auto& p : a.cloud.points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    EXPECT_LE((lo - want.lo).cwiseAbs().maxCoeff(), 0.006);
    EXPECT_LE((hi - want.hi).cwiseAbs().maxCoeff(), 0.006);
    EXPECT_LE((r.header().min - want.lo).cwiseAbs().maxCoeff(), 0.006);
    EXPECT_LE((r.header().max - want.hi).cwiseAbs().maxCoeff(), 0.006);
  }
}

TEST(LasReader, HeaderBoundsWithoutReadingPoints) {
  REQUIRE_SAMPLES();
  const auto h = readLasHeader(kDir + "warsaw_small.las");
  EXPECT_EQ(h.point_count, 3000u);
  EXPECT_NEAR(h.max.x() - h.min.x(), 33.49, 1e-6);  // SOURCE.md: 33 m × 33 m
  EXPECT_NEAR(h.max.y() - h.min.y(), 32.77, 1e-6);
  EXPECT_TRUE(h.hasColor());
  EXPECT_TRUE(h.hasGpsTime());
}

TEST(LasReader, LasAndPtxOfTheSameSceneGiveTheSamePoints) {
  // SOURCE.md (ptx_samples): 1.2-with-color.ptx holds simple.las's 1065 points on a PTX grid.
  REQUIRE_SAMPLES();
  const std::string ptx = TRAVEX_SHARED_DATA "/ptx_samples/1.2-with-color.ptx";
  if (!fs::exists(ptx)) GTEST_SKIP() << "no " << ptx;
  const All las = readAll(kDir + "simple.las");
  const ColoredCloud p = travex::perception::readCloud(ptx);
  ASSERT_EQ(p.size(), las.cloud.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_LE((p.points[i] - las.cloud.points[i]).cwiseAbs().maxCoeff(), 1e-6) << i;
    ASSERT_TRUE(p.colors[i] == las.cloud.colors[i]) << i;
  }
}

TEST(LasReader, LazIsRefusedWithTheLaszipMessage) {
  REQUIRE_SAMPLES();
  for (const char* name : {"simple.laz", "plane.laz", "append-bug.laz"}) {
    SCOPED_TRACE(name);
    const std::string path = kDir + name;
    const std::string via_dispatch = errorOf([&] { (void)travex::perception::openCloud(path); });
    EXPECT_NE(via_dispatch.find(path), std::string::npos) << via_dispatch;
    EXPECT_NE(via_dispatch.find("LASzip"), std::string::npos) << via_dispatch;
    EXPECT_NE(via_dispatch.find("Debian 12"), std::string::npos) << via_dispatch;
    // Opened as LAS, the compression bit of the point format id says the same.
    const std::string direct = errorOf([&] { LasReader r(path); });
    EXPECT_NE(direct.find("LASzip"), std::string::npos) << direct;
    EXPECT_EQ(direct.find('\n'), std::string::npos);
  }
  // append-bug.laz is LAS 1.4 point format 8 with LASzip's bit 7 set (id 136).
  const std::string h = errorOf([&] { (void)readLasHeader(kDir + "append-bug.laz"); });
  EXPECT_NE(h.find("point format id 136"), std::string::npos) << h;
}

TEST(LasReader, EveryVersionAndPointFormatReadsTheSamePoints) {
  TempDir tmp;
  const Eigen::Vector3d base(652000.0, 5412000.0, 250.0);  // UTM-sized coordinates
  const auto pts = randomPoints(2500, 3, base, 255);
  LasWriteOptions o;
  o.scale = Eigen::Vector3d::Constant(0.001);
  o.offset = Eigen::Vector3d(650000.0, 5410000.0, 0.0);
  for (int minor : {2, 3, 4}) {
    for (int format : {0, 1, 2, 3, 6, 7, 8}) {
      if (format >= 6 && minor < 4) continue;
      SCOPED_TRACE("LAS 1." + std::to_string(minor) + " format " + std::to_string(format));
      o.version_minor = minor;
      o.point_format = format;
      o.extra_bytes = format % 2 == 0 ? 3 : 0;
      o.vlr_bytes = format == 3 ? 17 : 0;
      const std::string path = tmp.file("f.las");
      writeLas(path, pts, o);
      LasReader r(path);
      EXPECT_EQ(r.header().point_format, format);
      const All a = readAll(r, 333);
      ASSERT_EQ(a.cloud.size(), pts.size());
      EXPECT_EQ(a.chunks, (pts.size() + 332) / 333);
      const bool color = format == 2 || format == 3 || format == 7 || format == 8;
      EXPECT_EQ(a.cloud.colors.size(), color ? pts.size() : 0u);
      for (std::size_t i = 0; i < pts.size(); ++i) {
        ASSERT_LE((a.cloud.points[i] - pts[i].p).cwiseAbs().maxCoeff(), 1e-6) << i;
        ASSERT_FLOAT_EQ(a.cloud.intensities[i], static_cast<float>(pts[i].intensity / 65535.0));
        if (color) {
          ASSERT_TRUE(a.cloud.colors[i] == (Rgb8{static_cast<std::uint8_t>(pts[i].r),
                                                 static_cast<std::uint8_t>(pts[i].g),
                                                 static_cast<std::uint8_t>(pts[i].b)}));
        }
      }
    }
  }
}

TEST(LasReader, Las14SixtyFourBitCountWithLegacyCountZero) {
  TempDir tmp;
  const auto pts = randomPoints(100, 4, Eigen::Vector3d::Zero(), 255);
  LasWriteOptions o;
  o.version_minor = 4;
  o.point_format = 6;
  o.legacy_count_zero = true;
  writeLas(tmp.file("a.las"), pts, o);
  EXPECT_EQ(readLasHeader(tmp.file("a.las")).point_count, 100u);
  EXPECT_EQ(readAll(tmp.file("a.las")).cloud.size(), 100u);
}

TEST(LasReader, SixteenBitColourIsScaledAndEightBitColourIsKept) {
  TempDir tmp;
  std::vector<LasPoint> pts(4);
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i].p = Eigen::Vector3d(double(i), 0, 0);
  // 16-bit: 65535 → 255, 65280 (255·256, a "<<8" writer) → 254, 32896 → 128, 128 → 0.
  pts[0].r = 65535;
  pts[1].r = 65280;
  pts[2].r = 32896;
  pts[3].r = 128;
  writeLas(tmp.file("c16.las"), pts);
  LasReader r16(tmp.file("c16.las"));
  EXPECT_EQ(r16.colorDepth(), LasColorDepth::Bits16);
  const All a = readAll(r16);
  EXPECT_EQ(a.cloud.colors[0].r, 255);
  EXPECT_EQ(a.cloud.colors[1].r, 254);
  EXPECT_EQ(a.cloud.colors[2].r, 128);
  EXPECT_EQ(a.cloud.colors[3].r, 0);

  // 8-bit values stored in 16-bit fields: taken as they are.
  for (std::size_t i = 0; i < pts.size(); ++i)
    pts[i].r = pts[i].g = pts[i].b = static_cast<std::uint16_t>(60 * i + 10);
  writeLas(tmp.file("c8.las"), pts);
  LasReader r8(tmp.file("c8.las"));
  EXPECT_EQ(r8.colorDepth(), LasColorDepth::Bits8);
  const All b = readAll(r8);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(b.cloud.colors[i].g, 60 * i + 10);

  // Forcing 16-bit on the 8-bit file darkens it (the option is honoured).
  LasReader::Options force;
  force.color_depth = LasColorDepth::Bits16;
  LasReader rf(tmp.file("c8.las"), force);
  const All c = readAll(rf);
  EXPECT_EQ(c.cloud.colors[3].g, 1);  // 190/257 → 1
}

TEST(LasReader, ColourDetectionSamplesLargeFilesAndClampsLateOutliers) {
  TempDir tmp;
  // 5000 points, 8-bit colour except one 16-bit value near the end; probing 64 records in
  // blocks misses it: the file is read as 8-bit and the outlier clamped and counted.
  auto pts = randomPoints(5000, 5, Eigen::Vector3d::Zero(), 200);
  pts[4321].g = 40000;
  writeLas(tmp.file("late.las"), pts);
  LasReader::Options probe;
  probe.color_probe_records = 64;
  LasReader sampled(tmp.file("late.las"), probe);
  EXPECT_EQ(sampled.colorDepth(), LasColorDepth::Bits8);
  const All a = readAll(sampled);
  EXPECT_EQ(a.cloud.colors[4321].g, 255);
  EXPECT_EQ(sampled.colorClamped(), 1u);
  // With the default probe (every record of a file up to 2^20 points) it is found: 16-bit.
  LasReader full(tmp.file("late.las"));
  EXPECT_EQ(full.colorDepth(), LasColorDepth::Bits16);
  EXPECT_EQ(full.colorClamped(), 0u);
}

TEST(LasReader, TruncatedAndBrokenFilesAreInvalidInput) {
  REQUIRE_SAMPLES();
  TempDir tmp;
  const std::string bytes = travex::test::slurp(kDir + "sample_c.las");
  for (std::size_t keep :
       {bytes.size() - 1, bytes.size() / 2, std::size_t{300}, std::size_t{100}}) {
    const std::string path = tmp.file("cut.las");
    travex::test::writeFile(path, bytes.substr(0, keep));
    const std::string msg = errorOf([&] {
      auto s = travex::perception::openCloud(path);
      while (s->next(10000)) {
      }
    });
    EXPECT_NE(msg.find(path), std::string::npos) << keep << ": " << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  const std::string junk = tmp.file("junk.las");
  std::ofstream(junk) << "not a las file at all";
  EXPECT_NE(errorOf([&] { LasReader r(junk); }).find("not a LAS file"), std::string::npos);
  // An unsupported point format.
  auto pts = randomPoints(3, 6, Eigen::Vector3d::Zero(), 255);
  auto raw = writeLas(tmp.file("fmt.las"), pts);
  raw[104] = 11;
  std::ofstream(tmp.file("fmt11.las"), std::ios::binary)
      .write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size()));
  EXPECT_NE(errorOf([&] { LasReader r(tmp.file("fmt11.las")); }).find("point format 11"),
            std::string::npos);
}

TEST(LasReader, StreamsAFileInBoundedChunks) {
  // 200k points read 10k at a time: every chunk within the bound, every point once, in order.
  TempDir tmp;
  const auto pts = randomPoints(200000, 7, Eigen::Vector3d(3e5, 6e6, 0), 65535);
  LasWriteOptions o;
  o.scale = Eigen::Vector3d::Constant(0.001);
  o.offset = Eigen::Vector3d(3e5, 6e6, 0);
  writeLas(tmp.file("big.las"), pts, o);
  auto source = travex::perception::openCloud(tmp.file("big.las"));
  std::size_t seen = 0, chunks = 0;
  while (auto c = source->next(10000)) {
    ASSERT_LE(c->size(), 10000u);
    for (std::size_t i = 0; i < c->size(); ++i)
      ASSERT_LE((c->points[i] - pts[seen + i].p).cwiseAbs().maxCoeff(), 1e-6);
    seen += c->size();
    ++chunks;
    EXPECT_EQ(source->recordsRead(), seen);
  }
  EXPECT_EQ(seen, pts.size());
  EXPECT_EQ(chunks, 20u);
  EXPECT_EQ(source->recordsTotal(), pts.size());
}
