// Validated access to YAML configuration. Every tool and node reads its settings through this, so an
// invalid value always gets the same kind of message: the key, what is allowed and what was given.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace diffusion_facilitator {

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

}  // namespace diffusion_facilitator
