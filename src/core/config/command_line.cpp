#include "diffusion_facilitator/core/config/command_line.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

namespace diffusion_facilitator {

CommandLine::CommandLine(std::string program, std::string summary, std::vector<CommandLineOption> options)
    : program_(std::move(program)), summary_(std::move(summary)), options_(std::move(options)) {
  const CommandLineOption built_in[] = {
      {"config", "YAML configuration file", "", false, ""},
      {"set", "override a configuration value, key=value (repeatable)", "", false, ""},
      {"help", "print this help", "", true, ""}};
  for (const auto& o : built_in)
    if (!find(o.name)) options_.push_back(o);
}

void CommandLine::withoutConfig() {
  options_.erase(std::remove_if(options_.begin(), options_.end(),
                                [](const CommandLineOption& o) { return o.name == "config" || o.name == "set"; }),
                 options_.end());
}

void CommandLine::acceptPositional(std::string metavar, std::string help, std::size_t min_count,
                                   std::size_t max_count) {
  if (max_count < min_count) throw ConfigError(program_ + ": positional arguments: max_count < min_count");
  positional_metavar_ = std::move(metavar);
  positional_help_ = std::move(help);
  positional_min_ = min_count;
  positional_max_ = max_count;
}

const CommandLineOption* CommandLine::find(const std::string& name) const {
  for (const auto& o : options_)
    if (o.name == name) return &o;
  return nullptr;
}

bool CommandLine::parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "-h") arg = "--help";
    if (arg.empty() || arg[0] != '-' || arg == "-") {
      if (positional_metavar_.empty()) throw UsageError("unexpected argument '" + arg + "'");
      positional_.push_back(arg);
      continue;
    }
    if (arg.rfind("--", 0) != 0) throw UsageError("unknown option " + arg);
    arg = arg.substr(2);
    std::string value;
    bool inline_value = false;
    if (const auto eq = arg.find('='); eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    const CommandLineOption* option = find(arg);
    if (!option) throw UsageError("unknown option --" + arg);
    if (option->name == "help") {
      std::cout << usage();
      return false;
    }
    if (option->is_flag) {
      if (inline_value) throw UsageError("option --" + arg + " takes no value");
      values_[arg] = "true";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= argc) throw UsageError("option --" + arg + " needs a value");
      value = argv[++i];
    }
    if (arg == "set") {
      const auto eq = value.find('=');
      if (eq == std::string::npos || eq == 0)
        throw UsageError("option --set needs key=value (e.g. --set training.epochs=5), got '" + value + "'");
      overrides_.push_back(value);
    } else {
      values_[arg] = value;
      if (!option->config_key.empty()) overrides_.push_back(option->config_key + "=" + value);
    }
  }
  const std::size_t n = positional_.size();
  if (n < positional_min_ || n > positional_max_) {
    const std::string want = positional_max_ == positional_min_ ? std::to_string(positional_min_)
                             : n < positional_min_              ? "at least " + std::to_string(positional_min_)
                                                                : "at most " + std::to_string(positional_max_);
    throw UsageError("expects " + want + " " + positional_metavar_ + " argument(s), got " + std::to_string(n));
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
  throw UsageError("option --" + name + " needs an integer, got '" + text + "'");
}

double CommandLine::getDouble(const std::string& name) const {
  const std::string text = get(name);
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    if (used == text.size() && std::isfinite(value)) return value;
  } catch (const std::exception&) {
  }
  // nan and inf parse as numbers, but no option means them.
  throw UsageError("option --" + name + " needs a finite number, got '" + text + "'");
}

std::string CommandLine::require(const std::string& name) const {
  const std::string value = get(name);
  if (value.empty()) throw UsageError("option --" + name + " is required");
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
  out << "usage: " << program_ << " [options]";
  // "..." only where more than min_count may follow.
  const std::string repeat = positional_max_ > positional_min_ ? "..." : "";
  if (!positional_metavar_.empty())
    out << " " << (positional_min_ > 0 ? positional_metavar_ + repeat : "[" + positional_metavar_ + repeat + "]");
  out << "\n" << summary_ << "\n";
  if (!positional_metavar_.empty())
    out << "\narguments:\n  " << positional_metavar_ << repeat << "\n      " << positional_help_ << "\n";
  out << "\noptions:\n";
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
  } catch (const UsageError& e) {
    std::cerr << program << ": " << e.what() << " (see " << program << " --help)\n";
    return 2;
  } catch (const Error& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << program << ": unexpected error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace diffusion_facilitator
