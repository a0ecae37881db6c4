#pragma once
// One parameter set for the whole system: the paper's Table 3 plus each module's own parameters,
// under the names of cli.md. Values start from a profile's column and are overridden, lowest
// first, by what a world implies, the world's `parameters:`, `--config` YAML and `--set`.
// Unknown names and out-of-range values throw InvalidConfig naming the parameter.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Yaml.hpp"

namespace travex {

enum class Profile { Small, Large, Real };

/// @throws InvalidConfig naming `source` (the flag or file the name came from).
inline Profile parseProfile(const std::string& s, const std::string& source = "profile") {
  if (s == "small") return Profile::Small;
  if (s == "large") return Profile::Large;
  if (s == "real") return Profile::Real;
  throw InvalidConfig(source + ": '" + s + "' is not one of small|large|real");
}
inline const char* profileName(Profile p) {
  return p == Profile::Small ? "small" : p == Profile::Large ? "large" : "real";
}

/// One row of the parameter table.
struct ParameterSpec {
  std::string name, symbol, unit;
  double small = 0, large = 0, real = 0;  ///< profile defaults (choice: index into choices)
  /// Inclusive valid range. A non-integer parameter with min -1 takes -1 as a special value
  /// (its meaning says which, e.g. "-1 = r_robot") and otherwise values in [0, max].
  double min = 0, max = 0;
  bool integer = false;
  std::string meaning;
  std::vector<std::string> choices;  ///< non-empty for an enumerated (string) parameter
};

inline std::vector<std::string> splitChoices(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == '|') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

/// Every parameter travex knows, in a stable order.
inline const std::vector<ParameterSpec>& parameterTable() {
  static const std::vector<ParameterSpec> table = [] {
    std::vector<ParameterSpec> t;
#define TRAVEX_PARAM(name, symbol, unit, small, large, real, min, max, integer, meaning) \
  t.push_back(                                                                           \
      ParameterSpec{#name, symbol, unit, small, large, real, min, max, integer, meaning, {}});
#define TRAVEX_CHOICE(name, def, choices, meaning)                                           \
  {                                                                                          \
    auto ch = splitChoices(choices);                                                         \
    double idx = 0;                                                                          \
    for (std::size_t i = 0; i < ch.size(); ++i)                                              \
      if (ch[i] == def) idx = static_cast<double>(i);                                        \
    t.push_back(ParameterSpec{#name, "", "-", idx, idx, idx, 0, double(ch.size() - 1), true, \
                              meaning, ch});                                                 \
  }
#include "travex/core/params/Explore.inc"
#include "travex/core/params/Learning.inc"
#include "travex/core/params/Mapping.inc"
#include "travex/core/params/Planning.inc"
#include "travex/core/params/Robot.inc"
#include "travex/core/params/Table3.inc"
#undef TRAVEX_PARAM
#undef TRAVEX_CHOICE
    return t;
  }();
  return table;
}

/// The effective parameters of a run. Value type; cheap to copy.
class Parameters {
 public:
  explicit Parameters(Profile profile = Profile::Small) : profile_(profile) {
    for (const auto& s : parameterTable())
      values_[s.name] = profile == Profile::Small   ? s.small
                        : profile == Profile::Large ? s.large
                                                    : s.real;
  }

  [[nodiscard]] Profile profile() const { return profile_; }

  /// @throws InvalidConfig for an unknown name.
  [[nodiscard]] double get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw InvalidConfig("unknown parameter '" + name + "'");
    return it->second;
  }
  [[nodiscard]] int getInt(const std::string& name) const {
    return static_cast<int>(std::lround(get(name)));
  }
  /// Value of an enumerated parameter as its name (e.g. color_mode → "first").
  [[nodiscard]] std::string getChoice(const std::string& name) const {
    const auto& s = spec(name);
    return s.choices.at(static_cast<std::size_t>(getInt(name)));
  }

  /// Sets a numeric value. `source` names where it came from, for the error message.
  /// @throws InvalidConfig for an unknown name, a non-integer for an integer parameter, or a
  ///         value outside [min, max].
  void set(const std::string& name, double value, const std::string& source = "--set") {
    const auto& s = spec(name, source);
    if (!s.choices.empty())
      throw InvalidConfig(source + ": parameter '" + name + "' takes one of " + joinChoices(s));
    check(s, value, source);
    values_[name] = value;
  }

  /// Sets a value given as text (numbers, or a choice name for an enumerated parameter).
  void setFromString(const std::string& name, const std::string& text,
                     const std::string& source = "--set") {
    const auto& s = spec(name, source);
    if (!s.choices.empty()) {
      for (std::size_t i = 0; i < s.choices.size(); ++i)
        if (s.choices[i] == text) {
          values_[name] = static_cast<double>(i);
          return;
        }
      throw InvalidConfig(source + ": parameter '" + name + "' = '" + text + "' is not one of " +
                          joinChoices(s));
    }
    double v = 0;
    std::size_t used = 0;
    try {
      v = std::stod(text, &used);
    } catch (const std::out_of_range&) {
      // Overflow or underflow (a subnormal, or below it): strtod gives ±HUGE_VAL or the tiny
      // value, which the parameter's own range check then names.
      char* end = nullptr;
      v = std::strtod(text.c_str(), &end);
      used = static_cast<std::size_t>(end - text.c_str());
      if (std::isinf(v))
        throw InvalidConfig(source + ": parameter '" + name + "' = '" + text +
                            "' is beyond the range of a double");
    } catch (...) {
      used = 0;
    }
    // std::stod also reads hexadecimal ("0x10" = 16), which no parameter means.
    const bool hex = text.find_first_of("xX") != std::string::npos;
    if (used == 0 || used != text.size() || hex)
      throw InvalidConfig(source + ": parameter '" + name + "' = '" + text + "' is not a number");
    check(s, v, source);
    values_[name] = v;
  }

  /// Parses "name=value".
  void applyAssignment(const std::string& assignment, const std::string& source = "--set") {
    const auto eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InvalidConfig(source + ": '" + assignment + "' is not name=value");
    setFromString(assignment.substr(0, eq), assignment.substr(eq + 1), source);
  }

  /// Applies a YAML map of overrides (a --config file or a world's `parameters:`).
  void applyYaml(const YAML::Node& node, const std::string& source) {
    if (!node || node.IsNull()) return;
    if (!node.IsMap()) throw InvalidConfig(source + ": parameters must be a YAML map");
    if (const auto k = firstRepeatedKey(node))
      throw InvalidConfig(source + ": " + repeatedKeyMessage(*k));
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        throw InvalidConfig(source + ": a parameter name must be a plain name, not a list or map");
      const std::string name = kv.first.Scalar();
      if (name == "parameters" && kv.second.IsMap())
        throw InvalidConfig(source +
                            ": the parameters go at the file's top level (name: value), not "
                            "under 'parameters:'");
      if (!kv.second.IsScalar())
        throw InvalidConfig(source + ": parameter '" + name + "' must be a scalar");
      setFromString(name, kv.second.Scalar(), source);
    }
  }

  /// Loads a --config YAML file. @throws InvalidConfig when missing or malformed.
  void applyYamlFile(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
      throw InvalidConfig(path + ": is a folder, not a config file");
    YAML::Node node;
    try {
      // Every document: yaml-cpp's LoadFile reads the first and ignores the rest.
      // Empty documents (a closing "---", one of comments only) hold nothing to ignore.
      std::vector<YAML::Node> docs;
      for (const YAML::Node& d : YAML::LoadAllFromFile(path))
        if (d && !d.IsNull()) docs.push_back(d);
      if (docs.size() > 1)
        throw InvalidConfig(path + ": holds " + std::to_string(docs.size()) +
                            " YAML documents (---); a config file holds one");
      if (!docs.empty()) node = docs.front();
    } catch (const InvalidConfig&) {
      throw;
    } catch (const YAML::BadFile&) {
      throw InvalidConfig(path + ": cannot read config file");
    } catch (const YAML::Exception& e) {
      throw InvalidConfig(path + ": malformed YAML: " + e.what());
    } catch (const std::exception& e) {  // a stream failure (a device, an unreadable file)
      throw InvalidConfig(path + ": cannot read config file: " + e.what());
    }
    applyYaml(node, path);
  }

  /// {name: value} with choices as names, for summary.json.
  [[nodiscard]] nlohmann::json toJson() const {
    nlohmann::json j = nlohmann::json::object();
    j["profile"] = profileName(profile_);
    for (const auto& s : parameterTable()) {
      const double v = values_.at(s.name);
      if (!s.choices.empty())
        j[s.name] = s.choices.at(static_cast<std::size_t>(v));
      else if (s.integer)
        j[s.name] = static_cast<long long>(std::llround(v));
      else
        j[s.name] = v;
    }
    return j;
  }

  /// @throws InvalidConfig for an unknown name; `source` (a flag or a file) starts the message.
  [[nodiscard]] static const ParameterSpec& spec(const std::string& name,
                                                 const std::string& source = "") {
    for (const auto& s : parameterTable())
      if (s.name == name) return s;
    throw InvalidConfig((source.empty() ? "" : source + ": ") + "unknown parameter '" + name +
                        "' (travex params lists them)");
  }

 private:
  static std::string joinChoices(const ParameterSpec& s) {
    std::string out;
    for (const auto& c : s.choices) out += (out.empty() ? "" : "|") + c;
    return out;
  }
  static void check(const ParameterSpec& s, double v, const std::string& source) {
    if (!std::isfinite(v) || v < s.min || v > s.max)
      throw InvalidConfig(source + ": parameter '" + s.name + "' = " + formatNumber(v) +
                          " is out of range [" + formatNumber(s.min) + ", " + formatNumber(s.max) +
                          "]");
    if (s.integer && std::abs(v - std::round(v)) > 1e-9)
      throw InvalidConfig(source + ": parameter '" + s.name + "' must be an integer");
    // -0.5 was taken as -1 (r_robot) by every reader's "< 0" test.
    if (!s.integer && s.min == -1.0 && v < 0.0 && v != -1.0)
      throw InvalidConfig(source + ": parameter '" + s.name + "' = " + formatNumber(v) +
                          " must be -1 (its special value) or in [0, " + formatNumber(s.max) + "]");
  }

  Profile profile_;
  std::map<std::string, double> values_;
};

}  // namespace travex
