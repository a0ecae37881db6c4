#pragma once
// Options every subcommand shares (cli.md): --config, --set, --profile, --seed, --out, --progress,
// the parameter resolution with its precedence, and summary.json writing.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/core/Parameters.hpp"

namespace travex::tools {

struct CommonOptions {
  std::string config;             ///< --config FILE
  std::vector<std::string> sets;  ///< --set name=value (repeatable)
  std::string profile;            ///< --profile small|large|real (empty = world's or small)
  std::uint64_t seed = 1;         ///< --seed N
  std::string out;                ///< --out DIR
  bool progress = false;          ///< --progress

  /// Adds the shared flags to a subcommand. `default_out` is the --out default ("" = required).
  void add(CLI::App& app, const std::string& default_out, bool with_seed = true);

  /// Effective parameters: profile (flag, else `world_profile`, else small) < world-implied values
  /// < world `parameters:` < --config < --set. @throws InvalidConfig naming the bad parameter.
  [[nodiscard]] Parameters resolve(const std::optional<std::string>& world_profile = std::nullopt,
                                   const std::vector<std::pair<std::string, double>>& implied = {},
                                   const YAML::Node& world_parameters = YAML::Node(),
                                   const std::string& world_source = "world.yaml") const;

  /// Progress is shown when stderr is a terminal or --progress is given.
  [[nodiscard]] bool showProgress() const;

  /// The output folder, created if missing and checked writable; a summary.json in it (the mark
  /// of a complete previous run) is removed, since this run is about to replace the outputs.
  /// @throws InvalidInput when it cannot be created or written.
  [[nodiscard]] std::filesystem::path outDir() const;
};

/// CLI11 check for an unsigned integer flag: decimal digits only, from `min` to `max`. CLI11 itself
/// converts "-3" to 2^64 − 3 and saturates overflow, which would run with a seed or count the user
/// never gave.
[[nodiscard]] CLI::Validator unsignedInteger(
    std::uint64_t min = 0, std::uint64_t max = std::numeric_limits<std::uint64_t>::max());

/// CLI11 check for a real-number flag (--max-time, --time-limit): refuses hexadecimal text.
/// CLI11 converts with strtod, which reads "0x10" as 16 (and "0x1p3" as 8); the parameters
/// (--set, --config) refuse it, since no value means that.
[[nodiscard]] CLI::Validator decimalNumber();

/// Writes `j` (with "parameters" added from `params`) to DIR/summary.json atomically.
void writeSummary(const std::filesystem::path& dir, nlohmann::json j, const Parameters& params);

/// Writes a JSON value to a file atomically (pretty-printed).
void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& j);

/// Runs `use` (a tour or an evaluation with a model) and returns its result. A model learned on
/// another world (`model_world` set and not `world`) is allowed, a transfer experiment, but
/// said: on success a note on stderr after the work, so that a refusal stays one line, which
/// then names the model's world. Models written before navigation.yaml's `world` key have none.
template <class Use>
auto withModelWorld(const std::string& command, const std::string& model_world,
                    const std::string& world, Use&& use) {
  const bool foreign = !model_world.empty() && model_world != world;
  const auto run = [&] {
    try {
      return use();
    } catch (const InvalidInput& e) {
      if (!foreign) throw;
      throw InvalidInput(std::string(e.what()) + " (the model was learned on world '" +
                         model_world + "')");
    }
  };
  auto result = run();
  if (foreign)
    std::cerr << "travex " << command << ": note: --model was learned on world '" << model_world
              << "', not on '" << world << "'\n";
  return result;
}

/// Parses "a,b,c" of exactly n numbers for flag `flag`. @throws InvalidConfig.
std::vector<double> parseNumberList(const std::string& text, std::size_t n,
                                    const std::string& flag);

}  // namespace travex::tools
