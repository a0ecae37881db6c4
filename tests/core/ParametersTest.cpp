#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "travex/core/Parameters.hpp"

using travex::InvalidConfig;
using travex::Parameters;
using travex::Profile;

TEST(Parameters, ProfilesCarryTable3Columns) {
  const Parameters small(Profile::Small), large(Profile::Large), real(Profile::Real);
  EXPECT_DOUBLE_EQ(small.get("cell_size"), 0.05);
  EXPECT_DOUBLE_EQ(large.get("cell_size"), 0.10);
  EXPECT_DOUBLE_EQ(small.get("cost_loss"), 10.0);
  EXPECT_DOUBLE_EQ(real.get("cost_loss"), 15.0);
  EXPECT_DOUBLE_EQ(large.get("cost_loss"), 7.5);
  EXPECT_DOUBLE_EQ(large.get("sample_duration"), 12.0);
  EXPECT_EQ(small.getInt("igng_batch"), 5000);
  EXPECT_DOUBLE_EQ(small.get("gp_noise"), 0.5);
}

TEST(Parameters, UnknownNameAndOutOfRangeAreErrorsNamingTheParameter) {
  Parameters p;
  try {
    p.applyAssignment("no_such_thing=3");
    FAIL();
  } catch (const InvalidConfig& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_thing"), std::string::npos);
  }
  try {
    p.applyAssignment("sensor_range=-4");
    FAIL();
  } catch (const InvalidConfig& e) {
    // The numbers as a person writes them, not std::to_string's "-4.000000".
    EXPECT_NE(std::string(e.what()).find("'sensor_range' = -4 is out of range [0.01, 10000]"),
              std::string::npos)
        << e.what();
  }
  try {
    p.applyAssignment("cell_size=-1");
    FAIL();
  } catch (const InvalidConfig& e) {
    EXPECT_NE(std::string(e.what()).find("cell_size"), std::string::npos);
  }
  EXPECT_THROW(p.applyAssignment("igng_batch=2.5"), InvalidConfig);
  EXPECT_THROW(p.applyAssignment("cell_size=abc"), InvalidConfig);
  EXPECT_THROW(p.applyAssignment("color_mode=purple"), InvalidConfig);
}

TEST(Parameters, YamlAndSetOverride) {
  Parameters p;
  p.applyYaml(YAML::Load("{cell_size: 0.1, color_mode: mean}"), "cfg.yaml");
  EXPECT_DOUBLE_EQ(p.get("cell_size"), 0.1);
  EXPECT_EQ(p.getChoice("color_mode"), "mean");
  p.applyAssignment("cell_size=0.2");
  EXPECT_DOUBLE_EQ(p.get("cell_size"), 0.2);
  EXPECT_EQ(p.toJson()["color_mode"], "mean");
  EXPECT_EQ(p.toJson()["profile"], "small");
}

namespace {
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidConfig& e) {
    return e.what();
  }
  return "(no InvalidConfig)";
}
}  // namespace

TEST(Parameters, ErrorsNameTheFileOrFlagTheyCameFrom) {
  Parameters p;
  // An unknown name names its source: the --config file, a world's parameters:, or --set.
  EXPECT_EQ(errorOf([&] { p.applyYaml(YAML::Load("{bogus: 1}"), "cfg.yaml"); }),
            "cfg.yaml: unknown parameter 'bogus' (travex params lists them)");
  EXPECT_EQ(errorOf([&] { p.applyAssignment("bogus=1"); }),
            "--set: unknown parameter 'bogus' (travex params lists them)");
  EXPECT_EQ(errorOf([] { (void)travex::parseProfile("huge", "--profile"); }),
            "--profile: 'huge' is not one of small|large|real");
  // A key that is a list or a map is bad input, not an internal yaml-cpp conversion error.
  EXPECT_EQ(errorOf([&] { p.applyYaml(YAML::Load("{[a, b]: 1}"), "cfg.yaml"); }),
            "cfg.yaml: a parameter name must be a plain name, not a list or map");
  // A folder given as --config is named as such (it ended as an internal error, exit 1).
  const std::string folder = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(errorOf([&] { p.applyYamlFile(folder); }), folder + ": is a folder, not a config file");
}
