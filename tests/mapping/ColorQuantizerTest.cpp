#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "travex/mapping/ColorQuantizer.hpp"

using travex::Rgb8;
using travex::mapping::ColorQuantizer;
using travex::mapping::kDescriptorBins;

namespace {

/// Every representative colour of a terrain must land in the same bin; returns it.
int binOf(const std::string& terrain, const std::vector<Rgb8>& colors) {
  const int bin = ColorQuantizer::quantize(colors.front());
  for (const auto& c : colors)
    EXPECT_EQ(ColorQuantizer::quantize(c), bin)
        << terrain << " (" << int(c.r) << "," << int(c.g) << "," << int(c.b) << ") went to "
        << ColorQuantizer::prototypeName(ColorQuantizer::quantize(c)) << ", not "
        << ColorQuantizer::prototypeName(bin);
  return bin;
}

// Representative camera colours (sun and shade) of the terrains of the paper's courtyard.
const std::vector<Rgb8> kGrayPavement{
    {128, 128, 125}, {110, 110, 112}, {150, 150, 148}, {95, 95, 98}};
const std::vector<Rgb8> kRedPavement{{150, 70, 60}, {170, 80, 70}, {130, 55, 50}, {180, 95, 85}};
const std::vector<Rgb8> kGreenTurf{{80, 130, 50}, {60, 110, 40}, {100, 150, 70}, {70, 120, 60}};
const std::vector<Rgb8> kBrownTurf{{140, 115, 70}, {120, 100, 60}, {150, 125, 80}, {110, 90, 55}};
const std::vector<Rgb8> kSand{{205, 185, 145}, {220, 200, 160}, {190, 170, 130}, {194, 178, 128}};
const std::vector<Rgb8> kGravel{{150, 145, 135}, {135, 130, 122}, {165, 160, 150}, {120, 118, 112}};
const std::vector<Rgb8> kSnow{{240, 242, 248}, {225, 230, 240}, {250, 250, 250}, {210, 215, 225}};
const std::vector<Rgb8> kDarkSoil{{65, 50, 40}, {80, 60, 45}, {90, 70, 50}, {75, 55, 40}};
const std::vector<Rgb8> kFoliage{{50, 80, 35}, {40, 70, 30}, {60, 95, 40}, {35, 60, 25}};

}  // namespace

TEST(ColorQuantizer, PavementsAndTurfsAreDistinct) {
  const std::set<int> bins{binOf("gray pavement", kGrayPavement),
                           binOf("red pavement", kRedPavement), binOf("green turf", kGreenTurf),
                           binOf("brown turf", kBrownTurf)};
  EXPECT_EQ(bins.size(), 4u);
}

TEST(ColorQuantizer, NaturalTerrainsAreDistinct) {
  const std::set<int> bins{binOf("sand", kSand), binOf("gravel", kGravel), binOf("snow", kSnow),
                           binOf("dark soil", kDarkSoil), binOf("foliage", kFoliage)};
  EXPECT_EQ(bins.size(), 5u);
}

TEST(ColorQuantizer, WhiteAndBlackHaveHomes) {
  EXPECT_EQ(ColorQuantizer::quantize({255, 255, 255}), binOf("snow", kSnow));
  EXPECT_STREQ(ColorQuantizer::prototypeName(ColorQuantizer::quantize({255, 255, 255})), "white");
  EXPECT_STREQ(ColorQuantizer::prototypeName(ColorQuantizer::quantize({0, 0, 0})), "dark");
  EXPECT_STREQ(ColorQuantizer::prototypeName(ColorQuantizer::quantize({15, 15, 15})), "dark");
  // Asphalt is dark gray, not dark brown.
  EXPECT_STREQ(ColorQuantizer::prototypeName(ColorQuantizer::quantize({70, 70, 72})), "dark");
}

TEST(ColorQuantizer, PrototypesQuantizeToThemselves) {
  for (int b = 0; b < kDescriptorBins; ++b)
    EXPECT_EQ(ColorQuantizer::quantize(ColorQuantizer::prototypeColor(b)), b);
  EXPECT_EQ(ColorQuantizer::prototypeColor(-1), (Rgb8{0, 0, 0}));
  EXPECT_EQ(ColorQuantizer::prototypeColor(kDescriptorBins), (Rgb8{0, 0, 0}));
}

TEST(ColorQuantizer, LabOfReferenceColours) {
  // CIELAB (D65) references: white is L* = 100, a* = b* = 0; sRGB red is (53.24, 80.09, 67.20).
  const auto white = ColorQuantizer::toLab({255, 255, 255});
  EXPECT_NEAR(white[0], 100.0f, 0.01f);
  EXPECT_NEAR(white[1], 0.0f, 0.01f);
  EXPECT_NEAR(white[2], 0.0f, 0.01f);
  const auto red = ColorQuantizer::toLab({255, 0, 0});
  EXPECT_NEAR(red[0], 53.24f, 0.05f);
  EXPECT_NEAR(red[1], 80.09f, 0.1f);
  EXPECT_NEAR(red[2], 67.20f, 0.1f);
  const auto black = ColorQuantizer::toLab({0, 0, 0});
  EXPECT_NEAR(black[0], 0.0f, 1e-4f);
}
