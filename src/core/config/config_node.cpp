#include "diffusion_facilitator/core/config/config_node.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "a list";
  return "a mapping";
}

std::string joinChoices(const std::vector<std::string>& allowed) {
  std::string out;
  for (std::size_t i = 0; i < allowed.size(); ++i) out += (i ? ", " : "") + allowed[i];
  return out;
}

std::vector<std::string> splitDotted(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '.'))
    if (!part.empty()) parts.push_back(part);
  return parts;
}

}  // namespace

ConfigNode::ConfigNode() : node_(YAML::NodeType::Map), source_("<defaults>") {}

ConfigNode::ConfigNode(YAML::Node node, std::string source, std::string path)
    : node_(std::move(node)), source_(std::move(source)), path_(std::move(path)) {}

namespace {

// yaml-cpp keeps both entries of a key written twice and returns the first: a setting edited further down a
// file would be silently ignored. Any repeated key, at any depth, is an error naming it.
void rejectDuplicateKeys(const YAML::Node& node, const std::string& source, const std::string& path) {
  if (node.IsSequence()) {
    for (const auto& item : node) rejectDuplicateKeys(item, source, path);
    return;
  }
  if (!node.IsMap()) return;
  std::vector<std::string> seen;
  for (const auto& item : node) {
    const std::string key = item.first.Scalar();
    const std::string qualified = path.empty() ? key : path + "." + key;
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw ConfigError(source + ": key '" + qualified + "' is given twice (only the first would count); keep one");
    seen.push_back(key);
    rejectDuplicateKeys(item.second, source, qualified);
  }
}

}  // namespace

ConfigNode ConfigNode::loadFile(const std::string& path) {
  try {
    YAML::Node node = YAML::LoadFile(path);
    if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) throw ConfigError(path + ": the top level must be a mapping of keys to values");
    rejectDuplicateKeys(node, path, "");
    return ConfigNode(node, path, "");
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": configuration file not found or not readable");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": not valid YAML: " + e.what());
  }
}

ConfigNode ConfigNode::fromString(const std::string& yaml_text, const std::string& source_name) {
  try {
    YAML::Node node = YAML::Load(yaml_text);
    if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap()) throw ConfigError(source_name + ": the top level must be a mapping of keys to values");
    rejectDuplicateKeys(node, source_name, "");
    return ConfigNode(node, source_name, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ": not valid YAML: " + e.what());
  }
}

std::string ConfigNode::qualified(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

void ConfigNode::fail(const std::string& key, const std::string& allowed, const YAML::Node& given) const {
  throw ConfigError(source_ + ": key '" + qualified(key) + "': allowed " + allowed + "; given " + describe(given));
}

YAML::Node ConfigNode::lookup(const std::string& key) const {
  if (!node_.IsMap()) return YAML::Node();
  // yaml-cpp's operator[] on a const node does not insert.
  const YAML::Node& self = node_;
  return self[key];
}

bool ConfigNode::has(const std::string& key) const {
  const YAML::Node n = lookup(key);
  return n.IsDefined() && !n.IsNull();
}

ConfigNode ConfigNode::child(const std::string& key) const {
  YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return ConfigNode(YAML::Node(YAML::NodeType::Map), source_, qualified(key));
  if (!n.IsMap()) fail(key, "a mapping of settings", n);
  return ConfigNode(n, source_, qualified(key));
}

std::string ConfigNode::getString(const std::string& key, const std::string& default_value) const {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return default_value;
  if (!n.IsScalar()) fail(key, "a string", n);
  return n.Scalar();
}

std::string ConfigNode::requireString(const std::string& key) const {
  if (!has(key)) throw ConfigError(source_ + ": key '" + qualified(key) + "' is required and missing");
  return getString(key, "");
}

bool ConfigNode::getBool(const std::string& key, bool default_value) const {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return default_value;
  bool value = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) fail(key, "values are true, false", n);
  return value;
}

std::int64_t ConfigNode::getInt(const std::string& key, std::int64_t default_value, std::int64_t min_value,
                                std::int64_t max_value) const {
  const YAML::Node n = lookup(key);
  const std::string range = "an integer in [" + std::to_string(min_value) + ", " + std::to_string(max_value) + "]";
  if (!n.IsDefined() || n.IsNull()) return default_value;
  long long value = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, value)) fail(key, range, n);
  if (value < min_value || value > max_value) fail(key, range, n);
  return value;
}

double ConfigNode::getDouble(const std::string& key, double default_value, double min_value, double max_value) const {
  const YAML::Node n = lookup(key);
  std::ostringstream range;
  range << "a number in [" << min_value << ", " << max_value << "]";
  if (!n.IsDefined() || n.IsNull()) return default_value;
  double value = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, value) || !std::isfinite(value)) fail(key, range.str(), n);
  if (value < min_value || value > max_value) fail(key, range.str(), n);
  return value;
}

std::vector<double> ConfigNode::getDoubleList(const std::string& key, const std::vector<double>& default_value) const {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return default_value;
  if (!n.IsSequence()) fail(key, "a list of numbers", n);
  std::vector<double> out;
  for (const auto& item : n) {
    double value = 0;
    if (!item.IsScalar() || !YAML::convert<double>::decode(item, value) || !std::isfinite(value))
      fail(key, "a list of numbers", item);
    out.push_back(value);
  }
  return out;
}

std::vector<std::string> ConfigNode::getStringList(const std::string& key,
                                                   const std::vector<std::string>& default_value) const {
  const YAML::Node n = lookup(key);
  if (!n.IsDefined() || n.IsNull()) return default_value;
  if (!n.IsSequence()) fail(key, "a list of strings", n);
  std::vector<std::string> out;
  for (const auto& item : n) {
    if (!item.IsScalar()) fail(key, "a list of strings", item);
    out.push_back(item.Scalar());
  }
  return out;
}

std::vector<std::int64_t> ConfigNode::getIntList(const std::string& key, const std::vector<std::int64_t>& default_value,
                                                 std::int64_t min_value, std::int64_t max_value) const {
  const YAML::Node n = lookup(key);
  const std::string range =
      "a list of integers in [" + std::to_string(min_value) + ", " + std::to_string(max_value) + "]";
  if (!n.IsDefined() || n.IsNull()) return default_value;
  if (!n.IsSequence()) fail(key, range, n);
  std::vector<std::int64_t> out;
  for (const auto& item : n) {
    long long value = 0;
    if (!item.IsScalar() || !YAML::convert<long long>::decode(item, value)) fail(key, range, item);
    if (value < min_value || value > max_value) fail(key, range, item);
    out.push_back(value);
  }
  return out;
}

std::string ConfigNode::getChoice(const std::string& key, const std::vector<std::string>& allowed,
                                  const std::string& default_value) const {
  const std::string value = getString(key, default_value);
  if (std::find(allowed.begin(), allowed.end(), value) == allowed.end())
    fail(key, "values are " + joinChoices(allowed), lookup(key));
  return value;
}

void ConfigNode::set(const std::string& dotted_key, const std::string& value) {
  const auto parts = splitDotted(dotted_key);
  if (parts.empty()) throw ConfigError("empty configuration key in override");
  // yaml-cpp nodes are handles: walking with operator[] and reassigning edits the tree in place.
  std::vector<YAML::Node> chain{node_};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = chain.back()[parts[i]];
    if (!next.IsMap()) next = YAML::Node(YAML::NodeType::Map);
    chain.back()[parts[i]] = next;
    chain.push_back(chain.back()[parts[i]]);
  }
  chain.back()[parts.back()] = YAML::Load(value);
}

void ConfigNode::applyOverrides(const std::vector<std::string>& assignments) {
  for (const std::string& a : assignments) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("override '" + a + "' is not of the form key=value (e.g. train.epochs=5)");
    // "key=" would load as null, which every reader takes as "absent": the default, silently.
    if (a.find_first_not_of(" \t", eq + 1) == std::string::npos)
      throw ConfigError("override '" + a + "' has no value; give one (e.g. " + a.substr(0, eq) +
                        "=5), or leave the key out "
                        "for its default");
    set(a.substr(0, eq), a.substr(eq + 1));
  }
}

void ConfigNode::rejectUnknownKeys(const std::vector<std::string>& known) const {
  if (!node_.IsMap()) return;
  for (const auto& item : node_) {
    const std::string key = item.first.as<std::string>();
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw ConfigError(source_ + ": unknown key '" + qualified(key) + "': allowed keys are " + joinChoices(known));
  }
}

std::string ConfigNode::dump() const {
  YAML::Emitter out;
  out << node_;
  return out.c_str();
}

}  // namespace diffusion_facilitator
