#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "TestFiles.hpp"
#include "perception/E57TestWriter.hpp"
#include "travex/core/Error.hpp"
#include "travex/perception/CloudSource.hpp"
#include "travex/perception/E57Reader.hpp"

namespace fs = std::filesystem;
using travex::InvalidInput;
using travex::perception::ColoredCloud;
using travex::perception::E57File;
using travex::perception::E57Reader;
using travex::perception::E57Records;
using travex::test::E57Field;
using travex::test::E57Scan;

using travex::perception::test::errorOf;
using travex::perception::test::TempDir;
namespace {

const std::string kDir = TRAVEX_SHARED_DATA "/e57_samples/";

bool haveSamples() { return fs::exists(kDir + "bunnyDouble.e57"); }

#define REQUIRE_SAMPLES() \
  if (!haveSamples()) GTEST_SKIP() << "no E57 samples in " << kDir

/// All chunks of a reader, concatenated (colour kept only when every chunk has it).
struct Everything {
  ColoredCloud cloud;
  std::vector<int> scan_of_point;
  std::size_t chunks = 0;
  bool all_colored = true;
};

Everything readAll(E57Reader& r, std::size_t chunk = 1000) {
  Everything e;
  while (auto c = r.next(chunk)) {
    EXPECT_FALSE(c->empty());
    EXPECT_LE(c->size(), chunk);
    ++e.chunks;
    e.all_colored = e.all_colored && c->hasColor();
    e.cloud.points.insert(e.cloud.points.end(), c->points.begin(), c->points.end());
    e.cloud.colors.insert(e.cloud.colors.end(), c->colors.begin(), c->colors.end());
    e.cloud.intensities.insert(e.cloud.intensities.end(), c->intensities.begin(),
                               c->intensities.end());
    e.scan_of_point.insert(e.scan_of_point.end(), c->size(), c->scan_index);
  }
  return e;
}

Everything readAll(const std::string& path, std::size_t chunk = 1000) {
  E57Reader r(path);
  return readAll(r, chunk);
}

std::vector<unsigned char> bytesOf(const std::string& path) {
  const std::string s = travex::test::slurp(path);
  return std::vector<unsigned char>(s.begin(), s.end());
}

void writeBytes(const std::string& path, const std::vector<unsigned char>& b) {
  travex::test::writeFile(path, std::string(b.begin(), b.end()));
}

}  // namespace

// ---- The sample files (SOURCE.md's counts and fields) -------------------------------------

TEST(E57Reader, EverySampleReadsWithTheCountsAndFieldsOfSourceMd) {
  REQUIRE_SAMPLES();
  struct Expect {
    std::size_t points, scans;
    bool color, intensity;
  };
  const std::map<std::string, Expect> expect{
      {"bunnyDouble.e57", {30571, 1, false, false}},
      {"bunnyInt32.e57", {30571, 1, false, false}},
      {"ColouredCubeDouble.e57", {7680, 1, true, false}},
      {"ColouredCubeFloat.e57", {7680, 1, true, false}},
      {"ColourRepresentation.e57", {153, 1, true, false}},
      {"pdal_A4.e57", {4, 1, true, true}},
      {"pdal_B2.e57", {2, 1, true, true}},
      {"pdal_A_B.e57", {6, 2, true, true}},
      {"testWithNormals.e57", {2, 1, false, false}},
      {"translationWithoutRotation.e57", {4, 1, false, false}},
      {"ZeroPoints.e57", {0, 1, false, false}},
      {"empty.e57", {0, 0, false, false}},
      {"PinholeImageWithDistortionParameters.e57", {0, 0, false, false}},
  };
  for (const auto& [name, want] : expect) {
    SCOPED_TRACE(name);
    E57Reader r(kDir + name);
    EXPECT_EQ(r.file().scans().size(), want.scans);
    EXPECT_EQ(r.file().recordCount(), want.points);
    EXPECT_EQ(r.recordsTotal(), want.points);
    const Everything e = readAll(r);
    EXPECT_EQ(e.cloud.size(), want.points);
    EXPECT_EQ(r.recordsRead(), want.points);
    EXPECT_EQ(r.rejected().nan, 0u);
    if (want.points > 0) {
      EXPECT_EQ(e.all_colored, want.color);
      EXPECT_EQ(e.cloud.intensities.size(), want.intensity ? want.points : 0u);
    }
    for (const auto& s : r.file().scans()) {
      EXPECT_EQ(s.has_color, want.color);
      EXPECT_EQ(s.has_intensity, want.intensity);
      EXPECT_FALSE(s.spherical);
    }
  }
  EXPECT_EQ(E57File(kDir + "PinholeImageWithDistortionParameters.e57").imageCount(), 3u);
  EXPECT_TRUE(E57File(kDir + "bunnyDouble.e57").scans()[0].has_invalid_state);
  EXPECT_EQ(E57File(kDir + "bunnyDouble.e57").scans()[0].name, "bunny");
  const auto normals = E57File(kDir + "testWithNormals.e57").scans()[0].fields;
  EXPECT_EQ(normals, (std::vector<std::string>{"cartesianX", "cartesianY", "cartesianZ",
                                               "nor:normalX", "nor:normalY", "nor:normalZ"}));
}

TEST(E57Reader, PointsLieInsideTheBoundsTheFilesDeclare) {
  REQUIRE_SAMPLES();
  // pdal_A4's cartesianBounds (XML): x −44.9522…−44.3001, y −1.3493…−0.886, z −0.6077…0.3694.
  const Everything a4 = readAll(kDir + "pdal_A4.e57");
  Eigen::Vector3d lo = a4.cloud.points[0], hi = lo;
  for (const auto& p : a4.cloud.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  EXPECT_NEAR(lo.x(), -44.9522018, 1e-6);
  EXPECT_NEAR(hi.x(), -44.3000984, 1e-6);
  EXPECT_NEAR(lo.y(), -1.3493000, 1e-6);
  EXPECT_NEAR(hi.y(), -0.8860000, 1e-6);
  EXPECT_NEAR(lo.z(), -0.6077000, 1e-6);
  EXPECT_NEAR(hi.z(), 0.3694000, 1e-6);
  // A4's colours are 8-bit with colorLimits 0…255 and its intensities are all 0 (limits 0…257.9).
  for (const auto& c : a4.cloud.colors) EXPECT_TRUE(c == (travex::Rgb8{0, 255, 0}));
  for (float i : a4.cloud.intensities) EXPECT_EQ(i, 0.0f);
}

TEST(E57Reader, DoubleAndScaledIntegerBunniesAreTheSamePoints) {
  REQUIRE_SAMPLES();
  const Everything d = readAll(kDir + "bunnyDouble.e57", 4096);
  const Everything i = readAll(kDir + "bunnyInt32.e57", 777);
  ASSERT_EQ(d.cloud.size(), i.cloud.size());
  double worst = 0;
  for (std::size_t k = 0; k < d.cloud.size(); ++k)
    worst = std::max(worst, (d.cloud.points[k] - i.cloud.points[k]).cwiseAbs().maxCoeff());
  EXPECT_LE(worst, 0.5e-6 + 1e-12);  // ScaledInteger scale 1e-6: rounding error at most half a step
  // The bunny sits in its declared prototype range (−0.0947…0.1873 on each axis).
  for (const auto& p : d.cloud.points) {
    EXPECT_GE(p.minCoeff(), -0.094689 - 1e-9);
    EXPECT_LE(p.maxCoeff(), 0.187321 + 1e-9);
  }
}

TEST(E57Reader, DoubleAndFloatCubesAreTheSamePointsAndColours) {
  REQUIRE_SAMPLES();
  const Everything d = readAll(kDir + "ColouredCubeDouble.e57");
  const Everything f = readAll(kDir + "ColouredCubeFloat.e57");
  ASSERT_EQ(d.cloud.size(), 7680u);
  ASSERT_EQ(f.cloud.size(), 7680u);
  std::size_t on_faces = 0;
  for (std::size_t k = 0; k < d.cloud.size(); ++k) {
    EXPECT_LE((d.cloud.points[k] - f.cloud.points[k]).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_TRUE(d.cloud.colors[k] == f.cloud.colors[k]);
    on_faces += std::abs(d.cloud.points[k].cwiseAbs().maxCoeff() - 0.5) < 1e-9;
  }
  EXPECT_EQ(on_faces, d.cloud.size());  // a unit cube's surface
}

TEST(E57Reader, MultiScanFileIsItsTwoSingleScanFiles) {
  REQUIRE_SAMPLES();
  const Everything ab = readAll(kDir + "pdal_A_B.e57");
  const Everything b = readAll(kDir + "pdal_B2.e57");
  const Everything a = readAll(kDir + "pdal_A4.e57");
  ASSERT_EQ(ab.cloud.size(), 6u);
  EXPECT_EQ(ab.chunks, 2u);  // chunks never mix scans
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(ab.cloud.points[k], b.cloud.points[k]);
    EXPECT_TRUE(ab.cloud.colors[k] == b.cloud.colors[k]);
    EXPECT_EQ(ab.scan_of_point[k], 0);
  }
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(ab.cloud.points[2 + k], a.cloud.points[k]);
    EXPECT_TRUE(ab.cloud.colors[2 + k] == a.cloud.colors[k]);
    EXPECT_EQ(ab.scan_of_point[2 + k], 1);
  }
}

TEST(E57Reader, TranslationWithoutRotationMovesThePoints) {
  REQUIRE_SAMPLES();
  E57Reader r(kDir + "translationWithoutRotation.e57");
  const auto& scan = r.file().scans().at(0);
  EXPECT_TRUE(scan.T_file_scan.linear().isIdentity(0.0));
  EXPECT_EQ(scan.T_file_scan.translation(), Eigen::Vector3d(4, 5, 6));
  auto c = r.next(100);
  ASSERT_TRUE(c);
  ASSERT_EQ(c->size(), 4u);
  // Local points lie in [0, 1]² × {0} (prototype ranges); the pose adds (4, 5, 6).
  for (const auto& p : c->points) {
    EXPECT_GE(p.x(), 4.0);
    EXPECT_LE(p.x(), 5.0);
    EXPECT_GE(p.y(), 5.0);
    EXPECT_LE(p.y(), 6.0);
    EXPECT_EQ(p.z(), 6.0);
  }
  EXPECT_EQ(c->sensor_origin, Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(c->T_frame_sensor.isApprox(Eigen::Affine3d(Eigen::Translation3d(4, 5, 6))));
  EXPECT_EQ(c->frame, "file");
}

TEST(E57Reader, BadChecksumIsRejectedWithAClearMessage) {
  REQUIRE_SAMPLES();
  const std::string msg = errorOf([] { E57Reader r(kDir + "bad-crc.e57"); });
  EXPECT_NE(msg.find("bad-crc.e57"), std::string::npos) << msg;
  EXPECT_NE(msg.find("CRC-32C"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(E57Reader, TruncatedCopiesAreInvalidInput) {
  REQUIRE_SAMPLES();
  TempDir tmp;
  for (const char* name :
       {"bunnyDouble.e57", "bunnyInt32.e57", "ColouredCubeFloat.e57", "pdal_A_B.e57"}) {
    SCOPED_TRACE(name);
    const auto bytes = bytesOf(kDir + name);
    for (std::size_t keep :
         {bytes.size() / 2, bytes.size() - 1024, bytes.size() - 1, std::size_t{700}}) {
      const std::string path = tmp.file(std::string("cut_") + name);
      writeBytes(path, std::vector<unsigned char>(bytes.begin(), bytes.begin() + keep));
      const std::string msg = errorOf([&] {
        E57Reader r(path);
        while (r.next(4096)) {
        }
      });
      EXPECT_NE(msg.find(path), std::string::npos) << keep << ": " << msg;
      EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    }
  }
}

TEST(E57Reader, FilesWithoutPointsYieldNothingAndOpenCloudRefusesThem) {
  REQUIRE_SAMPLES();
  for (const char* name :
       {"ZeroPoints.e57", "empty.e57", "PinholeImageWithDistortionParameters.e57"}) {
    SCOPED_TRACE(name);
    E57Reader r(kDir + name);
    EXPECT_FALSE(r.next(10).has_value());
    EXPECT_EQ(r.recordsRead(), 0u);
    // Through the dispatch, a source without a record is bad input for `travex map`.
    const std::string msg = errorOf([&] {
      auto s = travex::perception::openCloud(kDir + name);
      while (s->next(10)) {
      }
    });
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
  }
}

TEST(E57Reader, OpenCloudDispatchesE57) {
  REQUIRE_SAMPLES();
  EXPECT_TRUE(travex::perception::isCloudFormat("x.E57"));
  const auto file = travex::perception::readCloudFile(kDir + "pdal_A_B.e57");
  ASSERT_EQ(file.scans.size(), 2u);
  EXPECT_EQ(file.scans[0].size(), 2u);
  EXPECT_EQ(file.scans[1].size(), 4u);
  EXPECT_EQ(file.records, 6u);
}

// ---- Synthetic files for what no sample has ------------------------------------------------

TEST(E57Reader, SphericalCoordinatesInFloatAndScaledInteger) {
  TempDir tmp;
  // Records on known directions: range r, azimuth az, elevation el.
  const std::vector<double> r{1.0, 2.0, 3.5, 10.0, 0.25};
  const std::vector<double> az{0.0, M_PI / 2, M_PI, -M_PI / 4, 0.3};
  const std::vector<double> el{0.0, 0.0, M_PI / 6, -M_PI / 3, M_PI / 2};
  auto expected = [&](std::size_t i) {
    return Eigen::Vector3d(r[i] * std::cos(el[i]) * std::cos(az[i]),
                           r[i] * std::cos(el[i]) * std::sin(az[i]), r[i] * std::sin(el[i]));
  };
  E57Scan doubles;
  doubles.fields = {E57Field::float64("sphericalRange", r),
                    E57Field::float64("sphericalAzimuth", az),
                    E57Field::float64("sphericalElevation", el)};
  E57Scan scaled;
  scaled.fields = {E57Field::scaled("sphericalRange", 0, 1 << 20, 1e-4, 0.0, r),
                   E57Field::scaled("sphericalAzimuth", -40000, 40000, 1e-4, 0.0, az),
                   E57Field::float32("sphericalElevation", el)};
  const std::string path = tmp.file("spherical.e57");
  travex::test::writeE57(path, {doubles, scaled});
  E57File file(path);
  ASSERT_EQ(file.scans().size(), 2u);
  EXPECT_TRUE(file.scans()[0].spherical);
  EXPECT_TRUE(file.scans()[1].spherical);
  const Everything e = readAll(path);
  ASSERT_EQ(e.cloud.size(), 10u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_LE((e.cloud.points[i] - expected(i)).norm(), 1e-12) << i;
    // 1e-4 steps in range and azimuth, float elevation: a few 1e-4 m at 10 m.
    EXPECT_LE((e.cloud.points[5 + i] - expected(i)).norm(), 1e-3) << i;
  }
}

TEST(E57Reader, RowColumnIndicesAndInvalidStates) {
  TempDir tmp;
  // A 3×4 grid; cartesianInvalidState 1 (direction only) and 2 (no point) are dropped.
  std::vector<double> x, y, z, row, col, state;
  for (int rr = 0; rr < 3; ++rr)
    for (int cc = 0; cc < 4; ++cc) {
      x.push_back(cc);
      y.push_back(rr);
      z.push_back(rr * 10 + cc);
      row.push_back(rr);
      col.push_back(cc);
      state.push_back((rr * 4 + cc) % 5 == 1 ? 1 : (rr * 4 + cc) % 5 == 3 ? 2 : 0);
    }
  E57Scan s;
  s.fields = {E57Field::float64("cartesianX", x),
              E57Field::float64("cartesianY", y),
              E57Field::float64("cartesianZ", z),
              E57Field::integer("rowIndex", 0, 2, row),
              E57Field::integer("columnIndex", 0, 3, col),
              E57Field::integer("cartesianInvalidState", 0, 2, state)};
  const std::string path = tmp.file("grid.e57");
  travex::test::writeE57(path, {s});

  E57File file(path);
  ASSERT_TRUE(file.scans()[0].has_grid_index);
  ASSERT_TRUE(file.scans()[0].has_invalid_state);
  auto stream = file.openScan(0);
  E57Records rec;
  ASSERT_EQ(stream.read(100, rec), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(rec.rows[i], static_cast<std::int64_t>(row[i]));
    EXPECT_EQ(rec.columns[i], static_cast<std::int64_t>(col[i]));
    EXPECT_EQ(rec.invalid[i], static_cast<std::uint8_t>(state[i]));
    EXPECT_EQ(rec.xyz[i], Eigen::Vector3d(x[i], y[i], z[i]));
  }
  EXPECT_EQ(stream.read(100, rec), 0u);

  E57Reader reader(path);
  const Everything e = readAll(reader);
  std::size_t valid = 0;
  for (double v : state) valid += v == 0;
  EXPECT_EQ(e.cloud.size(), valid);
  EXPECT_EQ(reader.rejected().nan, 12 - valid);
  EXPECT_EQ(reader.recordsRead(), 12u);
  for (const auto& p : e.cloud.points) {
    const auto i = static_cast<std::size_t>(p.y() * 4 + p.x());
    EXPECT_EQ(state[i], 0.0);
  }
}

TEST(E57Reader, SphericalInvalidStateAndNanCoordinatesAreCountedAsNan) {
  TempDir tmp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  E57Scan s;
  s.fields = {E57Field::float64("sphericalRange", {1, 0, 2, nan, 3}),
              E57Field::float64("sphericalAzimuth", {0, 0, 0, 0, 0}),
              E57Field::float64("sphericalElevation", {0, 0, 0, 0, 0}),
              E57Field::integer("sphericalInvalidState", 0, 2, {0, 1, 2, 0, 0})};
  const std::string path = tmp.file("sph_invalid.e57");
  travex::test::writeE57(path, {s});
  E57Reader r(path);
  const Everything e = readAll(r);
  ASSERT_EQ(e.cloud.size(), 2u);
  EXPECT_EQ(e.cloud.points[0], Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(e.cloud.points[1], Eigen::Vector3d(3, 0, 0));
  EXPECT_EQ(r.rejected().nan, 3u);
  EXPECT_EQ(r.recordsRead(), 5u);
}

TEST(E57Reader, ColourIsScaledByColorLimitsAndInvalidColourIsNeverFaked) {
  TempDir tmp;
  // 12-bit colour (colorLimits 0…4095) stored in 16-bit fields; one record without colour.
  E57Scan s;
  s.fields = {E57Field::float64("cartesianX", {0, 1, 2, 3}),
              E57Field::float64("cartesianY", {0, 0, 0, 0}),
              E57Field::float64("cartesianZ", {0, 0, 0, 0}),
              E57Field::integer("colorRed", 0, 65535, {0, 4095, 2048, 100}),
              E57Field::integer("colorGreen", 0, 65535, {4095, 0, 1024, 100}),
              E57Field::integer("colorBlue", 0, 65535, {16, 4095, 3000, 100}),
              E57Field::integer("isColorInvalid", 0, 1, {0, 0, 0, 1}),
              E57Field::float32("intensity", {0.0, 50.0, 100.0, 25.0}),
              E57Field::integer("isIntensityInvalid", 0, 1, {0, 0, 1, 0})};
  s.extra_xml =
      "<colorLimits type=\"Structure\"><colorRedMinimum type=\"Integer\"/>"
      "<colorRedMaximum type=\"Integer\">4095</colorRedMaximum><colorGreenMinimum "
      "type=\"Integer\"/><colorGreenMaximum type=\"Integer\">4095</colorGreenMaximum>"
      "<colorBlueMinimum type=\"Integer\"/><colorBlueMaximum type=\"Integer\">4095"
      "</colorBlueMaximum></colorLimits><intensityLimits type=\"Structure\">"
      "<intensityMinimum type=\"Float\"/><intensityMaximum type=\"Float\">100</intensityMaximum>"
      "</intensityLimits>";
  const std::string path = tmp.file("colour.e57");
  travex::test::writeE57(path, {s});
  E57Reader r(path);
  auto a = r.next(100);
  ASSERT_TRUE(a);
  ASSERT_EQ(a->size(), 3u);
  ASSERT_TRUE(a->hasColor());
  EXPECT_TRUE(a->colors[0] == (travex::Rgb8{0, 255, 1}));  // 16·255/4095 = 0.996
  EXPECT_TRUE(a->colors[1] == (travex::Rgb8{255, 0, 255}));
  EXPECT_TRUE(a->colors[2] == (travex::Rgb8{128, 64, 187}));
  ASSERT_EQ(a->intensities.size(), 3u);
  EXPECT_FLOAT_EQ(a->intensities[0], 0.0f);
  EXPECT_FLOAT_EQ(a->intensities[1], 0.5f);
  EXPECT_TRUE(std::isnan(a->intensities[2]));
  auto b = r.next(100);  // the record with isColorInvalid comes colourless, in its own chunk
  ASSERT_TRUE(b);
  ASSERT_EQ(b->size(), 1u);
  EXPECT_FALSE(b->hasColor());
  EXPECT_EQ(b->points[0], Eigen::Vector3d(3, 0, 0));
  EXPECT_FLOAT_EQ(b->intensities[0], 0.25f);
  EXPECT_EQ(b->scan_index, a->scan_index);
  EXPECT_FALSE(r.next(100));
}

TEST(E57Reader, ColourWithoutColorLimitsUsesTheFieldRange) {
  TempDir tmp;
  E57Scan s;
  s.fields = {E57Field::float64("cartesianX", {0, 1}),
              E57Field::float64("cartesianY", {0, 0}),
              E57Field::float64("cartesianZ", {0, 0}),
              E57Field::integer("colorRed", 0, 65535, {65535, 257}),
              E57Field::integer("colorGreen", 0, 255, {255, 1}),
              E57Field::float32("colorBlue", {1.0, 0.5})};
  const std::string path = tmp.file("limits.e57");
  travex::test::writeE57(path, {s});
  const Everything e = readAll(path);
  ASSERT_EQ(e.cloud.colors.size(), 2u);
  EXPECT_TRUE(e.cloud.colors[0] == (travex::Rgb8{255, 255, 255}));
  EXPECT_TRUE(e.cloud.colors[1] == (travex::Rgb8{1, 1, 128}));
}

TEST(E57Reader, OddBitWidthsStraddlePacketsAndPosesRotate) {
  TempDir tmp;
  // 13-, 61- and 64-bit integers, 0-bit constant fields, a nested structure and an extension
  // field, split over 40-byte packets so records straddle packet boundaries.
  const std::size_t n = 997;
  std::vector<double> x(n), y(n), z(n), wide(n), full(n), constant(n, 7.0), ext(n);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = -4.0 + 0.001 * static_cast<double>((i * 7919) % 8192);  // 13 bits of 1 mm steps
    y[i] = static_cast<double>(i % 97) * 0.5;
    z[i] = static_cast<double>(i);
    wide[i] = static_cast<double>((i * 104729) % 1000);
    full[i] = -static_cast<double>(i);
    ext[i] = static_cast<double>(i % 3);
  }
  E57Scan s;
  s.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  s.translation = Eigen::Vector3d(100.0, -50.0, 2.0);
  s.fields = {E57Field::scaled("cartesianX", -4000, 4191, 0.001, 0.0, x),
              E57Field::float32("cartesianY", y),
              E57Field::scaled("cartesianZ", 0, (std::int64_t{1} << 60), 1.0, 0.0, z),
              E57Field::integer("ext:wide", -(std::int64_t{1} << 60), std::int64_t{1} << 60, wide),
              E57Field::integer("ext:full", std::numeric_limits<std::int64_t>::min(),
                                std::numeric_limits<std::int64_t>::max(), full),
              E57Field::integer("ext:constant", 7, 7, constant),
              E57Field::integer("group/ext:inner", 0, 2, ext)};
  EXPECT_EQ(s.fields[0].bits(), 13u);
  EXPECT_EQ(s.fields[2].bits(), 61u);
  EXPECT_EQ(s.fields[4].bits(), 64u);
  EXPECT_EQ(s.fields[5].bits(), 0u);
  const std::string path = tmp.file("bits.e57");
  const auto bytes = travex::test::writeE57(path, {s});
  EXPECT_GT(bytes.size(), 8 * 1024u);  // several pages

  E57File file(path);
  EXPECT_EQ(file.scans()[0].fields.size(), 7u);
  EXPECT_EQ(file.scans()[0].fields[6], "group/ext:inner");
  const Everything e = readAll(path, 100);
  ASSERT_EQ(e.cloud.size(), n);
  for (std::size_t i = 0; i < n; ++i) {
    // Rz(90°): (x, y) → (−y, x); then the translation.
    const Eigen::Vector3d want(100.0 - static_cast<double>(static_cast<float>(y[i])), -50.0 + x[i],
                               2.0 + z[i]);
    ASSERT_LE((e.cloud.points[i] - want).norm(), 1e-9) << i;
  }
  EXPECT_TRUE(e.cloud.points.size() == n);
  const auto& pose = file.scans()[0].T_file_scan;
  EXPECT_TRUE(pose.translation().isApprox(Eigen::Vector3d(100.0, -50.0, 2.0)));
}

TEST(E57Reader, CorruptDataPageAndNonE57FileAreInvalidInput) {
  TempDir tmp;
  std::vector<double> v(3000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0.01 * static_cast<double>(i);
  E57Scan s;
  s.fields = {E57Field::float64("cartesianX", v), E57Field::float64("cartesianY", v),
              E57Field::float64("cartesianZ", v)};
  const std::string path = tmp.file("good.e57");
  auto bytes = travex::test::writeE57(path, {s});
  // Flip one bit in page 20 (point data).
  bytes[20 * 1024 + 100] ^= 0x10;
  const std::string bad = tmp.file("flipped.e57");
  writeBytes(bad, bytes);
  // Pages are verified in blocks as they are first read, so the error may come at open.
  const std::string msg = errorOf([&] {
    E57Reader r(bad);
    while (r.next(512)) {
    }
  });
  EXPECT_NE(msg.find("flipped.e57"), std::string::npos) << msg;
  EXPECT_NE(msg.find("page 20"), std::string::npos) << msg;

  // Not an E57 file at all.
  const std::string text = tmp.file("text.e57");
  writeBytes(text, std::vector<unsigned char>(2048, 'a'));
  EXPECT_NE(errorOf([&] { E57File f(text); }).find("not an E57 file"), std::string::npos);
}

TEST(E57Reader, MalformedXmlIsInvalidInput) {
  TempDir tmp;
  E57Scan s;
  s.fields = {E57Field::float64("cartesianX", {1}), E57Field::float64("cartesianY", {2}),
              E57Field::float64("cartesianZ", {3})};
  auto bytes = travex::test::writeE57(tmp.file("ok.e57"), {s});
  ASSERT_EQ(readAll(tmp.file("ok.e57")).cloud.points.at(0), Eigen::Vector3d(1, 2, 3));
  // Break the XML (an unclosed tag) and re-seal the page checksum, so only the XML is wrong.
  const std::string needle = "<data3D";
  auto it = std::search(bytes.begin(), bytes.end(), needle.begin(), needle.end());
  ASSERT_NE(it, bytes.end());
  *(it + 1) = '<';
  const std::size_t page = static_cast<std::size_t>(it - bytes.begin()) / 1024;
  const std::uint32_t crc = travex::perception::crc32c(&bytes[page * 1024], 1020);
  for (int k = 0; k < 4; ++k)
    bytes[page * 1024 + 1020 + k] = static_cast<unsigned char>(crc >> (24 - 8 * k));
  const std::string path = tmp.file("badxml.e57");
  writeBytes(path, bytes);
  const std::string msg = errorOf([&] { E57File f(path); });
  EXPECT_NE(msg.find("badxml.e57"), std::string::npos) << msg;
  EXPECT_NE(msg.find("XML"), std::string::npos) << msg;
}

TEST(E57Reader, E57OfThePtxScanGivesThePtxReadersPoints) {
  // complex-transform.ptx is a posed scan (small rotation, translation (−3.03, −3.82, −1.38))
  // with 8 of 12 cells "0 0 0". The same scan as E57: scanner-frame points, the registration as
  // the scan pose, no-return cells as cartesianInvalidState 2. Both readers must agree.
  const std::string ptx = TRAVEX_SHARED_DATA "/ptx_samples/complex-transform.ptx";
  if (!fs::exists(ptx)) GTEST_SKIP() << "no " << ptx;
  std::ifstream in(ptx);
  int cols = 0, rows = 0;
  in >> cols >> rows;
  double skip;
  for (int i = 0; i < 12; ++i) in >> skip;  // scanner position and axes
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> M(r, c);
  E57Scan s;
  s.fields = {E57Field::float64("cartesianX", {}),
              E57Field::float64("cartesianY", {}),
              E57Field::float64("cartesianZ", {}),
              E57Field::float32("intensity", {}),
              E57Field::integer("colorRed", 0, 255, {}),
              E57Field::integer("colorGreen", 0, 255, {}),
              E57Field::integer("colorBlue", 0, 255, {}),
              E57Field::integer("cartesianInvalidState", 0, 2, {})};
  for (int i = 0; i < cols * rows; ++i) {
    double v[7];
    for (double& x : v) in >> x;
    for (int k = 0; k < 7; ++k) s.fields[k].values.push_back(v[k]);
    s.fields[7].values.push_back(v[0] == 0 && v[1] == 0 && v[2] == 0 ? 2 : 0);
  }
  ASSERT_TRUE(in) << "could not parse " << ptx;
  // PTX: p' = [x y z 1]·M, so the rotation is the transpose of M's upper-left block.
  Eigen::Matrix3d R = M.topLeftCorner<3, 3>().transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.rotation = Eigen::Quaterniond(svd.matrixU() * svd.matrixV().transpose());
  s.translation = M.block<1, 3>(3, 0).transpose();
  TempDir tmp;
  const std::string e57 = tmp.file("complex-transform.e57");
  travex::test::writeE57(e57, {s});

  E57Reader r(e57);
  const Everything e = readAll(r);
  const auto p = travex::perception::readCloudFile(ptx);
  ASSERT_EQ(p.scans.size(), 1u);
  const ColoredCloud& want = p.scans[0];
  ASSERT_EQ(e.cloud.size(), 4u);
  ASSERT_EQ(want.size(), 4u);
  EXPECT_EQ(r.rejected().nan, p.rejected.no_return);  // 8 cells dropped by both, one reason each
  EXPECT_EQ(r.recordsRead(), p.records);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_LE((e.cloud.points[i] - want.points[i]).norm(), 1e-5) << i;  // 6-digit matrix
    EXPECT_TRUE(e.cloud.colors[i] == want.colors[i]);
    EXPECT_FLOAT_EQ(e.cloud.intensities[i], want.intensities[i]);
  }
  EXPECT_LE((r.file().scans()[0].T_file_scan.translation() - want.sensor_origin).norm(), 1e-12);
}
