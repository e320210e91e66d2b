// Validated access to YAML configuration. Every tool and node reads its settings through this, so an
// invalid value always gets the same kind of message: the key, what is allowed and what was given.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace diffusion_facilitator {

// The names an enumeration is written by in configuration files, in the order they are listed in messages.
template <typename E>
using EnumNames = std::vector<std::pair<std::string, E>>;

// The name of `value` in `names` (the first, if it has several); throws std::logic_error for a value that has
// none (a table that misses one).
template <typename E>
const std::string& enumName(const EnumNames<E>& names, E value);

class ConfigNode {
 public:
  // Loads a YAML file; throws ConfigError naming the file if it is missing or not valid YAML.
  static ConfigNode loadFile(const std::string& path);
  static ConfigNode fromString(const std::string& yaml_text, const std::string& source_name = "<string>");
  // An empty mapping (all defaults).
  ConfigNode();

  bool has(const std::string& key) const;
  // A nested mapping; an absent key gives an empty one (so its keys take their defaults).
  ConfigNode child(const std::string& key) const;

  // Typed reads with a default for an absent key. A present key of the wrong type is a ConfigError.
  std::string getString(const std::string& key, const std::string& default_value) const;
  bool getBool(const std::string& key, bool default_value) const;
  std::int64_t getInt(const std::string& key, std::int64_t default_value, std::int64_t min_value = INT64_MIN,
                      std::int64_t max_value = INT64_MAX) const;
  double getDouble(const std::string& key, double default_value, double min_value = -1e300,
                   double max_value = 1e300) const;
  std::vector<double> getDoubleList(const std::string& key, const std::vector<double>& default_value) const;
  // A string that must be one of `allowed`.
  std::string getChoice(const std::string& key, const std::vector<std::string>& allowed,
                        const std::string& default_value) const;
  // An enumeration by its name: one of `names` (ConfigError listing them otherwise).
  template <typename E>
  E getEnum(const std::string& key, const EnumNames<E>& names, E default_value) const;
  // Lists of strings and of integers (each within [min, max]); a scalar where a list belongs is an error.
  std::vector<std::string> getStringList(const std::string& key, const std::vector<std::string>& default_value) const;
  std::vector<std::int64_t> getIntList(const std::string& key, const std::vector<std::int64_t>& default_value,
                                       std::int64_t min_value = INT64_MIN, std::int64_t max_value = INT64_MAX) const;
  // Required variants: an absent key is an error.
  std::string requireString(const std::string& key) const;

  // Overrides a value ("a.b.c" paths create mappings); used for command-line `--set key=value`.
  void set(const std::string& dotted_key, const std::string& value);
  // Applies "key=value" overrides; throws ConfigError for an item without '='.
  void applyOverrides(const std::vector<std::string>& assignments);

  // Keys present here that are not in `known`: typos are errors, not silently ignored settings.
  void rejectUnknownKeys(const std::vector<std::string>& known) const;

  const YAML::Node& yaml() const { return node_; }
  std::string dump() const;
  // The dotted path of this node from the root, for messages ("policy.sampler").
  const std::string& path() const { return path_; }

 private:
  ConfigNode(YAML::Node node, std::string source, std::string path);
  std::string qualified(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& allowed, const YAML::Node& given) const;
  YAML::Node lookup(const std::string& key) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;
};

template <typename E>
const std::string& enumName(const EnumNames<E>& names, E value) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  throw std::logic_error("an enumeration value has no name in its table");
}

template <typename E>
E ConfigNode::getEnum(const std::string& key, const EnumNames<E>& names, E default_value) const {
  std::vector<std::string> allowed;
  for (const auto& entry : names) allowed.push_back(entry.first);
  const std::string name = getChoice(key, allowed, enumName(names, default_value));
  for (const auto& [n, v] : names)
    if (n == name) return v;
  return default_value;  // not reached: getChoice allowed only these names
}

}  // namespace diffusion_facilitator
