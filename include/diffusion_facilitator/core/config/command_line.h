// The command line of the offline tools: `--name value` options, `--flag` switches, `--config FILE` and
// repeated `--set key=value` overrides, and `--help`. One parser, so every tool reports mistakes alike.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"

namespace diffusion_facilitator {

struct CommandLineOption {
  std::string name;           // without the leading dashes
  std::string help;
  std::string default_value;  // "" = no default
  bool is_flag = false;       // takes no value
};

class CommandLine {
 public:
  CommandLine(std::string program, std::string summary, std::vector<CommandLineOption> options);

  // Returns false if the program should exit 0 (help was printed). Throws ConfigError for an unknown
  // option, a missing value or a malformed --set.
  bool parse(int argc, char** argv);

  std::string get(const std::string& name) const;  // value or default ("" if neither)
  bool has(const std::string& name) const;         // given on the command line, or has a default
  bool flag(const std::string& name) const;
  // Numeric values; throw ConfigError naming the option for text that is not a number.
  long getInt(const std::string& name) const;
  double getDouble(const std::string& name) const;
  // Throws ConfigError naming the option if it was not given and has no default.
  std::string require(const std::string& name) const;
  // --config FILE (or `default_config` if not given; "" = none) with the --set overrides applied.
  ConfigNode config(const std::string& default_config = "") const;
  std::string usage() const;

 private:
  const CommandLineOption* find(const std::string& name) const;

  std::string program_;
  std::string summary_;
  std::vector<CommandLineOption> options_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> overrides_;
};

// Runs a tool's body and turns the core's errors into a message and exit code 2 (1 for anything else).
int runTool(const std::string& program, int (*body)(int, char**), int argc, char** argv);

}  // namespace diffusion_facilitator
