// Required fields of a YAML record written by this package (checkpoint manifests, observation specs, rest
// poses): a missing or malformed field is a FormatError naming the file and the field, never a yaml-cpp
// exception from deep inside a reader.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

// node[key] as T. `what` names the record in the message ("observation spec field", "" for plain keys).
template <typename T>
T requiredField(const YAML::Node& node, const std::string& key, const std::string& source,
                const std::string& what = "") {
  const std::string name = (what.empty() ? "" : what + " ") + "'" + key + "'";
  if (!node || !node.IsMap() || !node[key]) throw FormatError(source + ": " + name + " is missing");
  try {
    return node[key].as<T>();
  } catch (const YAML::Exception& e) {
    throw FormatError(source + ": " + name + " is malformed (" + e.what() + ")");
  }
}

}  // namespace diffusion_facilitator
