#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "travex/core/Parameters.hpp"

using travex::InvalidConfig;
using travex::Parameters;
using travex::Profile;

// Every row of the paper's Table 3 (paper.md), values typed from the paper's two columns
// ("Real/Small Sim." and "Large Sim."); cli.md's parameter table lists the same 30 rows with the
// same values. Two notes on where they differ in words only:
//  - c_loss is "10.00/15.00*" in the Real/Small column with the footnote "Different value used in
//    small simulation/real deployment"; cli.md reads it as small 10, real 15 (the footnote's order;
//    the column header's "Real/Small" order would give the opposite). Typed as cli.md states it.
//  - the paper's c_loss unit is "-", cli.md's "1/m"; σ_sense, σ_s and σ_ε carry the paper's values
//    under the names cli.md gives (sense_variance, gp_output_variance, gp_noise).
namespace {
struct Table3Row {
  const char* name;  // cli.md's name
  double small;      // paper: Real/Small Sim.
  double real;       // the same, except c_loss
  double large;      // paper: Large Sim.
};
constexpr Table3Row kTable3[] = {
    {"cell_size", 0.05, 0.05, 0.10},           // d_ν [m]
    {"sensor_range", 2.5, 2.5, 10.0},          // r_sensor [m]
    {"cluster_radius", 0.50, 0.50, 2.00},      // c_radius [m]
    {"cluster_min_cells", 10, 10, 10},         // c_min_cells
    {"robot_radius", 0.25, 0.25, 0.40},        // r_robot [m]
    {"obstacle_roughness", 0.25, 0.25, 0.25},  // ρ_obstacle [m]
    {"hist_radius", 0.25, 0.25, 0.30},         // r_hist [m]
    {"cost_window", 5.0, 5.0, 1.0},            // Δt [s]
    {"v_max", 0.05, 0.05, 0.25},               // v_max [m/s]
    {"cost_loss", 10.0, 15.0, 7.5},            // c_loss (10.00/15.00*, 7.5)
    {"cost_high", 20, 20, 20},                 // c_high
    {"cost_max", 20, 20, 20},                  // c_max
    {"sense_variance", 0.10, 0.10, 0.10},      // σ_sense
    {"initial_variance", 1.0, 1.0, 1.0},       // σ_0²
    {"gp_output_variance", 1.0, 1.0, 1.0},     // σ_s
    {"gp_noise", 0.5, 0.5, 0.5},               // σ_ε
    {"gp_length_scale", 0.4, 0.4, 0.4},        // l
    {"min_learning_set", 25, 25, 25},          // n_L^min
    {"erode_steps", 2, 2, 2},                  // n_erode^steps
    {"min_class_size", 10, 10, 10},            // m_T
    {"lattice_size", 0.44, 0.44, 0.44},        // d_S [m]
    {"dilate_steps", 3, 3, 3},                 // n_dilate^steps
    {"dilate_size", 2, 2, 2},                  // n_dilate^size
    {"igng_eps_winner", 1e-3, 1e-3, 1e-3},     // ε_1^IGNG
    {"igng_eps_neighbor", 1e-5, 1e-5, 1e-5},   // ε_nb^IGNG
    {"igng_age_mature", 100, 100, 100},        // a_mature^IGNG (1.00e2)
    {"igng_age_max", 50, 50, 50},              // a_max^IGNG
    {"igng_batch", 5000, 5000, 5000},          // n^IGNG (5.00e3)
    {"sample_duration", 30, 30, 12},           // Δt_sample [s]
    {"fallback_duration", 30, 30, 3},          // Δt_fallback [s]
};
}  // namespace

TEST(Parameters, ProfilesCarryTable3Columns) {
  static_assert(sizeof(kTable3) / sizeof(kTable3[0]) == 30, "Table 3 has 30 rows");
  const Parameters small(Profile::Small), large(Profile::Large), real(Profile::Real);
  for (const Table3Row& row : kTable3) {
    SCOPED_TRACE(row.name);
    EXPECT_DOUBLE_EQ(small.get(row.name), row.small);
    EXPECT_DOUBLE_EQ(real.get(row.name), row.real);
    EXPECT_DOUBLE_EQ(large.get(row.name), row.large);
  }
  EXPECT_EQ(small.getInt("igng_batch"), 5000);
  EXPECT_EQ(large.getInt("cluster_min_cells"), 10);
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
  // A footprint radius takes -1 (r_robot) or a radius; -0.5 was silently taken as -1.
  EXPECT_EQ(errorOf([&] { p.applyAssignment("cost_footprint_radius=-0.5"); }),
            "--set: parameter 'cost_footprint_radius' = -0.5 must be -1 (its special value) or in "
            "[0, 100]");
  p.applyAssignment("gait_footprint_radius=-1");
  EXPECT_DOUBLE_EQ(p.get("gait_footprint_radius"), -1.0);
  p.set("gait_footprint_radius", Parameters().get("gait_footprint_radius"));
  // A repeated name: yaml-cpp returned the first value, so the second was silently ignored.
  EXPECT_EQ(errorOf([&] { p.applyYaml(YAML::Load("{cost_loss: 12, cost_loss: 14}"), "cfg.yaml"); }),
            "cfg.yaml: key 'cost_loss' appears twice (YAML keys must be unique)");
  // A folder given as --config is named as such (it ended as an internal error, exit 1).
  const std::string folder = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(errorOf([&] { p.applyYamlFile(folder); }), folder + ": is a folder, not a config file");
  // std::stod reads hexadecimal and throws out_of_range for 1e400, which read "not a number".
  EXPECT_EQ(errorOf([&] { p.applyAssignment("cost_loss=0x10"); }),
            "--set: parameter 'cost_loss' = '0x10' is not a number");
  EXPECT_EQ(errorOf([&] { p.applyAssignment("cost_loss=1e400"); }),
            "--set: parameter 'cost_loss' = '1e400' is beyond the range of a double");
  // A config wrapped like a world's parameters: block, and a file of two YAML documents (the
  // second was ignored).
  EXPECT_EQ(errorOf([&] { p.applyYaml(YAML::Load("{parameters: {cost_loss: 12}}"), "c.yaml"); }),
            "c.yaml: the parameters go at the file's top level (name: value), not under "
            "'parameters:'");
  const std::string two = (std::filesystem::temp_directory_path() /
                           ("travex-two-docs-" + std::to_string(::getpid()) + ".yaml"))
                              .string();
  std::ofstream(two) << "cost_loss: 12\n---\ncost_loss: 14\n";
  EXPECT_EQ(errorOf([&] { p.applyYamlFile(two); }),
            two + ": holds 2 YAML documents (---); a config file holds one");
  // A closing "---" (an empty second document) is one document.
  std::ofstream(two) << "cost_loss: 12\n---\n# nothing more\n";
  p.applyYamlFile(two);
  EXPECT_DOUBLE_EQ(p.get("cost_loss"), 12.0);
  p.set("cost_loss", Parameters().get("cost_loss"));
  std::filesystem::remove(two);
  // std::stod throws out_of_range on underflow too: a tiny value is checked against the range.
  const std::string tiny = errorOf([&] { p.applyAssignment("cell_size=1e-310"); });
  EXPECT_EQ(tiny.find("beyond the range of a double"), std::string::npos) << tiny;
  EXPECT_NE(tiny.find("cell_size"), std::string::npos) << tiny;
  EXPECT_DOUBLE_EQ(p.get("cost_loss"), Parameters().get("cost_loss"));  // nothing applied
}
