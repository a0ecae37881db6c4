#pragma once
// The terrain rules file of `travex world --terrain-rules` (cli.md): the gaits and robot of the
// world to build (as in world.yaml), and an ordered list of terrains, each with its per-gait
// speeds and a condition on a cell's colour or descriptor; the first matching rule wins and a
// cell matching none gets `default`.
//
//   gaits: [{name: fast, max_speed: 0.05, ...}, ...]     # as in world.yaml
//   robot: {footprint_radius: 0.25, sensor: {...}}       # as in world.yaml
//   terrains:
//     - {id: 0, name: pavement, speed: {fast: 1.0, tall: 1.0}, when: {descriptor_bin: 2, min_share:
//     0.5}}
//     - {id: 1, name: turf, speed: {fast: 0.03, tall: 0.8}, when: {rgb_min: [0, 80, 0], rgb_max:
//     [120, 255, 120]}}
//   default: 0
//   # optional, passed to world.yaml: name, speed_noise, profile, parameters
//
// `when` keys: `descriptor_bin` (0..8, ColorQuantizer's bins) with `min_share` (default 0.5): the
// share of that bin in the cell's descriptor ta(ν) is at least min_share; `rgb_min` / `rgb_max`
// ([r, g, b], 0..255, inclusive; a missing side is 0 / 255): the cell's colour lies in the box.
// Given together, all must hold. A terrain without `when` matches no cell by itself (it can be
// the default).

#include <yaml-cpp/yaml.h>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Types.hpp"
#include "travex/robot/World.hpp"

namespace travex::robot {

/// A rule's `when`.
struct TerrainCondition {
  std::optional<int> descriptor_bin;                   ///< 0..8
  double min_share = 0.5;                              ///< in [0, 1]
  std::optional<std::array<int, 3>> rgb_min, rgb_max;  ///< inclusive, 0..255

  /// @param color the cell's colour, nullptr when it has none
  /// @param descriptor the cell's 9 descriptor shares (NaN = undescribed), nullptr when none
  [[nodiscard]] bool matches(const Rgb8* color, const float* descriptor) const;
};

struct TerrainRule {
  TerrainType terrain;  ///< id, name, speed per gait (in the rules' gait order)
  std::optional<TerrainCondition> when;
};

/// A parsed and validated rules file.
struct TerrainRules {
  std::string source;  ///< the file, for messages
  std::vector<Gait> gaits;
  RobotSpec robot;
  std::vector<TerrainRule> rules;  ///< in file order (first match wins)
  int default_id = 0;
  std::optional<std::string> name, profile;
  double speed_noise = 0.0;
  YAML::Node parameters;  ///< world `parameters:` (may be null)

  /// Reads and validates `file`.
  /// @throws InvalidInput naming the file (and the rule) when it is missing or malformed, a key
  ///         is missing or unknown, a rule gives a speed for a gait `gaits` lacks or lacks one,
  ///         two rules share an id, `default` names no rule, or a condition is out of range.
  [[nodiscard]] static TerrainRules load(const std::filesystem::path& file);
  /// The same from a YAML node; `source` names it in messages.
  [[nodiscard]] static TerrainRules parse(const YAML::Node& node, const std::string& source);

  /// Index into `rules` of the terrain a cell gets: the first matching rule, else the default's.
  [[nodiscard]] std::size_t classify(const Rgb8* color, const float* descriptor) const;
  /// Index into `rules` of the default terrain.
  [[nodiscard]] std::size_t defaultIndex() const;
};

}  // namespace travex::robot
