#include "diffusion_facilitator/core/config/command_line.h"

#include <iostream>
#include <sstream>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

CommandLine::CommandLine(std::string program, std::string summary, std::vector<CommandLineOption> options)
    : program_(std::move(program)), summary_(std::move(summary)), options_(std::move(options)) {
  options_.push_back({"config", "YAML configuration file", "", false});
  options_.push_back({"set", "override a configuration value, key=value (repeatable)", "", false});
  options_.push_back({"help", "print this help", "", true});
}

const CommandLineOption* CommandLine::find(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

bool CommandLine::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) throw ConfigError(program_ + ": unexpected argument '" + arg + "'\n" + usage());
    arg = arg.substr(2);
    std::string value;
    bool inline_value = false;
    if (const auto eq = arg.find('='); eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    const CommandLineOption* option = find(arg);
    if (!option) throw ConfigError(program_ + ": unknown option --" + arg + "\n" + usage());
    if (option->name == "help") {
      std::cout << usage();
      return false;
    }
    if (option->is_flag) {
      values_[arg] = "true";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw ConfigError(program_ + ": option --" + arg + " needs a value");
      value = argv[++i];
    }
    if (arg == "set")
      overrides_.push_back(value);
    else
      values_[arg] = value;
  }
  return true;
}

std::string CommandLine::get(const std::string& name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second;
  const CommandLineOption* option = find(name);
  return option ? option->default_value : "";
}

bool CommandLine::has(const std::string& name) const { return !get(name).empty(); }

bool CommandLine::flag(const std::string& name) const { return values_.count(name) > 0; }

long CommandLine::getInt(const std::string& name) const {
  const std::string text = get(name);
  try {
    std::size_t used = 0;
    const long value = std::stol(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw ConfigError(program_ + ": option --" + name + " needs an integer, got '" + text + "'");
}

double CommandLine::getDouble(const std::string& name) const {
  const std::string text = get(name);
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size()) return value;
  } catch (const std::exception&) {
  }
  throw ConfigError(program_ + ": option --" + name + " needs a number, got '" + text + "'");
}

std::string CommandLine::require(const std::string& name) const {
  const std::string value = get(name);
  if (value.empty()) throw ConfigError(program_ + ": option --" + name + " is required\n" + usage());
  return value;
}

ConfigNode CommandLine::config(const std::string& default_config) const {
  const std::string path = has("config") ? get("config") : default_config;
  ConfigNode node = path.empty() ? ConfigNode() : ConfigNode::loadFile(path);
  node.applyOverrides(overrides_);
  return node;
}

std::string CommandLine::usage() const {
  std::ostringstream out;
  out << "usage: " << program_ << " [options]\n" << summary_ << "\n\noptions:\n";
  for (const auto& o : options_) {
    out << "  --" << o.name << (o.is_flag ? "" : " VALUE") << "\n      " << o.help;
    if (!o.default_value.empty()) out << " (default: " << o.default_value << ")";
    out << "\n";
  }
  return out.str();
}

int runTool(const std::string& program, int (*body)(int, char**), int argc, char** argv) {
  try {
    return body(argc, argv);
  } catch (const Error& e) {
    std::cerr << program << ": error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << program << ": unexpected error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace diffusion_facilitator
