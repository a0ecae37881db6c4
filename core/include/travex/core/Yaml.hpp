#pragma once
// What every YAML file travex reads is checked for besides its own keys: --config files, a
// world's world.yaml, terrain rules, a map's grid.yaml and a model's model.yaml.

#include <yaml-cpp/yaml.h>

#include <optional>
#include <set>
#include <string>

namespace travex {

/// The path ("a.b[2].c") of the first key that appears twice in one map of `node`, or nullopt.
/// YAML requires unique keys, but yaml-cpp keeps both entries and `map[key]` returns the first,
/// so a repeated key further down a file would be silently ignored. Keys that are themselves
/// lists or maps are skipped: the readers reject those by name.
inline std::optional<std::string> firstRepeatedKey(const YAML::Node& node,
                                                   const std::string& where = "") {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) continue;
      const std::string& key = kv.first.Scalar();
      const std::string path = where.empty() ? key : where + "." + key;
      if (!seen.insert(key).second) return path;
      if (auto inner = firstRepeatedKey(kv.second, path)) return inner;
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      if (auto inner = firstRepeatedKey(node[i], where + "[" + std::to_string(i) + "]"))
        return inner;
  }
  return std::nullopt;
}

/// The message of a repeated key's error, after the file's name.
inline std::string repeatedKeyMessage(const std::string& path) {
  return "key '" + path + "' appears twice (YAML keys must be unique)";
}

}  // namespace travex
