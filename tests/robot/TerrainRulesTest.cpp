// TerrainRules: the cli.md schema, first-match classification, and one clear error per bad file.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "travex/core/Error.hpp"
#include "travex/robot/TerrainRules.hpp"

namespace travex::robot {
namespace {

namespace fs = std::filesystem;

const char* kHead = R"(gaits:
  - {name: fast, max_speed: 0.05, cycle: 1.1, step_height: 0.04, turn_rate: 0.5}
  - {name: tall, max_speed: 0.0125, cycle: 2.9, step_height: 0.07, turn_rate: 0.2}
robot:
  footprint_radius: 0.25
  sensor: {type: ring, range: 3.0, rate_hz: 5, mount_height: 0.3}
)";

/// cli.md's example.
const char* kTerrains = R"(terrains:
  - {id: 0, name: pavement, speed: {fast: 1.0, tall: 1.0}, when: {descriptor_bin: 2, min_share: 0.5}}
  - {id: 1, name: turf, speed: {fast: 0.03, tall: 0.8}, when: {rgb_min: [0, 80, 0], rgb_max: [120, 255, 120]}}
default: 0
)";

TerrainRules parse(const std::string& text) {
  return TerrainRules::parse(YAML::Load(text), "rules.yaml");
}

/// The message of the InvalidInput that parsing `text` throws ("" when none).
std::string errorOf(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(TerrainRules, ParsesTheCliExample) {
  const TerrainRules r = parse(std::string(kHead) + kTerrains);
  ASSERT_EQ(r.gaits.size(), 2u);
  EXPECT_EQ(r.gaits[1].name, "tall");
  EXPECT_DOUBLE_EQ(r.gaits[1].max_speed, 0.0125);
  EXPECT_EQ(r.robot.sensor.type, SensorType::Ring);
  ASSERT_EQ(r.rules.size(), 2u);
  EXPECT_EQ(r.rules[1].terrain.name, "turf");
  EXPECT_DOUBLE_EQ(r.rules[1].terrain.speed[0], 0.03);
  EXPECT_DOUBLE_EQ(r.rules[1].terrain.speed[1], 0.8);
  ASSERT_TRUE(r.rules[0].when && r.rules[0].when->descriptor_bin);
  EXPECT_EQ(*r.rules[0].when->descriptor_bin, 2);
  EXPECT_DOUBLE_EQ(r.rules[0].when->min_share, 0.5);
  EXPECT_EQ(r.default_id, 0);
  EXPECT_EQ(r.defaultIndex(), 0u);
}

TEST(TerrainRules, TheFirstMatchingRuleWinsAndTheRestGetTheDefault) {
  const TerrainRules r = parse(std::string(kHead) + R"(terrains:
  - {id: 3, name: green, speed: {fast: 0.03, tall: 0.8}, when: {rgb_min: [0, 80, 0], rgb_max: [120, 255, 120]}}
  - {id: 4, name: greenish, speed: {fast: 0.5, tall: 0.5}, when: {rgb_min: [0, 80, 0]}}
  - {id: 5, name: gray, speed: {fast: 1, tall: 1}, when: {descriptor_bin: 2, min_share: 0.6}}
  - {id: 9, name: other, speed: {fast: 0.7, tall: 0.7}}
default: 9
)");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  float gray[9] = {0, 0, 0.6f, 0.4f, 0, 0, 0, 0, 0};  // 60 % gray: exactly min_share
  float little[9] = {0, 0, 0.5f, 0.5f, 0, 0, 0, 0, 0};
  float none[9] = {nan, nan, nan, nan, nan, nan, nan, nan, nan};
  const Rgb8 green{60, 160, 60}, edge{120, 255, 120}, pale{200, 230, 200}, red{200, 40, 40};
  EXPECT_EQ(r.classify(&green, none), 0u);   // inside the box
  EXPECT_EQ(r.classify(&edge, none), 0u);    // the box is inclusive
  EXPECT_EQ(r.classify(&pale, none), 1u);    // only rule 1's open box (g >= 80)
  EXPECT_EQ(r.classify(&red, gray), 2u);     // the descriptor rule
  EXPECT_EQ(r.classify(&red, little), 3u);   // 50 % < 60 %: default
  EXPECT_EQ(r.classify(nullptr, gray), 2u);  // colourless cells still have a descriptor
  EXPECT_EQ(r.classify(nullptr, nullptr), 3u);
  EXPECT_EQ(r.classify(&green, gray), 0u);  // first match wins
}

TEST(TerrainRules, BadFilesNameTheFileAndTheRule) {
  const std::string head(kHead);
  // A rule naming a gait the rules' gaits lack.
  std::string e = errorOf(head + R"(terrains:
  - {id: 0, name: pavement, speed: {fast: 1, tall: 1, crawl: 1}}
default: 0
)");
  EXPECT_NE(e.find("rules.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("terrains[0] (pavement)"), std::string::npos) << e;
  EXPECT_NE(e.find("'crawl'"), std::string::npos) << e;
  // Two rules with one id.
  e = errorOf(head + R"(terrains:
  - {id: 1, name: a, speed: {fast: 1, tall: 1}}
  - {id: 1, name: b, speed: {fast: 1, tall: 1}}
default: 1
)");
  EXPECT_NE(e.find("terrains[1] (b)"), std::string::npos) << e;
  EXPECT_NE(e.find("already used by terrains[0] (a)"), std::string::npos) << e;
  // A name with a newline would split the one-line messages that name it.
  e = errorOf(head + "terrains:\n  - {id: 0, name: \"two\\nlines\", speed: {fast: 1, tall: 1}}\n" +
              "default: 0\n");
  EXPECT_NE(e.find("'terrains[0].name' holds a control character"), std::string::npos) << e;
  // Two rules with one name: the world's reports would merge them.
  e = errorOf(head + R"(terrains:
  - {id: 1, name: turf, speed: {fast: 0.1, tall: 1}}
  - {id: 2, name: turf, speed: {fast: 0.2, tall: 1}}
default: 1
)");
  EXPECT_NE(e.find("terrains[1] (turf): the name is already used by terrains[0]"),
            std::string::npos)
      << e;
  // A terrain without a speed for every gait.
  e = errorOf(head + "terrains:\n  - {id: 0, name: a, speed: {fast: 1}}\ndefault: 0\n");
  EXPECT_NE(e.find("no speed for gait 'tall'"), std::string::npos) << e;
  // The default names no rule.
  e = errorOf(head + "terrains:\n  - {id: 0, name: a, speed: {fast: 1, tall: 1}}\ndefault: 7\n");
  EXPECT_NE(e.find("'default' = 7"), std::string::npos) << e;
  // Missing keys, unknown keys, out-of-range conditions.
  e = errorOf(std::string(kTerrains));
  EXPECT_NE(e.find("missing required key 'gaits'"), std::string::npos) << e;
  e = errorOf(head + "colour: red\n" + kTerrains);
  EXPECT_NE(e.find("unknown key 'colour'"), std::string::npos) << e;
  e = errorOf(head + R"(terrains:
  - {id: 0, name: a, speed: {fast: 1, tall: 1}, when: {descriptor_bin: 9}}
default: 0
)");
  EXPECT_NE(e.find("descriptor_bin 9"), std::string::npos) << e;
  e = errorOf(head + R"(terrains:
  - {id: 0, name: a, speed: {fast: 1, tall: 1}, when: {rgb_min: [0, 300, 0]}}
default: 0
)");
  EXPECT_NE(e.find("0..255"), std::string::npos) << e;
  e = errorOf(head + R"(terrains:
  - {id: 0, name: a, speed: {fast: 1, tall: 1}, when: {rgb_min: [100, 0, 0], rgb_max: [50, 255, 255]}}
default: 0
)");
  EXPECT_NE(e.find("rgb_min exceeds rgb_max"), std::string::npos) << e;
  e = errorOf(head + R"(terrains:
  - {id: 0, name: a, speed: {fast: 1.5, tall: 1}}
default: 0
)");
  EXPECT_NE(e.find("[0, 1]"), std::string::npos) << e;
  // A profile that is none of the three, named with its file (travex world reported it without).
  e = errorOf(head + "profile: huge\n" + kTerrains);
  EXPECT_NE(e.find("rules.yaml: 'profile' = 'huge' is not one of small|large|real"),
            std::string::npos)
      << e;
  // A list as a key: bad input naming the file, not a yaml-cpp conversion error.
  e = errorOf(head + "? [a, b]\n: 1\n" + kTerrains);
  EXPECT_NE(e.find("rules.yaml: a key is a list or map, not a name"), std::string::npos) << e;
}

TEST(TerrainRules, ARepeatedKeyIsAnError) {
  // yaml-cpp returns the first of two equal keys: a second `default:` was silently ignored.
  std::string e = errorOf(std::string(kHead) + kTerrains + "default: 1\n");
  EXPECT_NE(e.find("rules.yaml: key 'default' appears twice"), std::string::npos) << e;
  e = errorOf(std::string(kHead) + R"(terrains:
  - {id: 0, name: pavement, speed: {fast: 1.0, tall: 1.0, fast: 0.5}}
default: 0
)");
  EXPECT_NE(e.find("key 'terrains[0].speed.fast' appears twice"), std::string::npos) << e;
  EXPECT_EQ(errorOf(std::string(kHead) + kTerrains), "");
}

TEST(TerrainRules, MissingOrMalformedFilesAreInvalidInput) {
  const fs::path dir = fs::temp_directory_path() / ("travex-rules-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  try {
    (void)TerrainRules::load(dir / "none.yaml");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("none.yaml"), std::string::npos) << e.what();
  }
  { std::ofstream(dir / "bad.yaml") << "gaits: [unclosed\n"; }
  try {
    (void)TerrainRules::load(dir / "bad.yaml");
    FAIL() << "no error";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml: malformed YAML"), std::string::npos)
        << e.what();
  }
  { std::ofstream(dir / "good.yaml") << kHead << kTerrains; }
  EXPECT_EQ(TerrainRules::load(dir / "good.yaml").rules.size(), 2u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace travex::robot
