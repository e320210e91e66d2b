// The command line of the offline tools: `--name value` (or `--name=value`) options, `--flag` switches,
// `--config FILE` and repeated `--set key=value` overrides, `--help` (or `-h`) and, for tools that take
// them, positional arguments. One parser, so every tool reports mistakes alike.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

struct CommandLineOption {
  std::string name;  // without the leading dashes
  std::string help;
  std::string default_value;  // "" = no default
  bool is_flag = false;       // takes no value
  // Non-empty: the option is shorthand for `--set <config_key>=VALUE`, applied in command-line order among
  // the --set overrides (so whichever of the two comes later wins), e.g. --epochs N = training.epochs.
  std::string config_key = "";
};

// A mistake on the command line itself: an unknown option, a missing value or positional argument, a
// missing required option, a value that is not a number or not one of the allowed ones, a malformed --set.
// A ConfigError, so callers that catch those see it too; runTool gives it its own exit status.
class UsageError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

class CommandLine {
 public:
  // `options` may replace the built-in `config`, `set` or `help` entries (same name) to give them a
  // tool-specific help text or default; otherwise those three are appended.
  CommandLine(std::string program, std::string summary, std::vector<CommandLineOption> options);

  // For a tool that reads no configuration: drops the built-in --config and --set, so that they are
  // unknown options rather than accepted and ignored.
  void withoutConfig();

  // Lets the tool take arguments that are not options (e.g. session folders), in order. `metavar` names
  // them in usage(); `min_count` to `max_count` of them must be given (a UsageError otherwise). Without
  // this call a positional argument is an error.
  void acceptPositional(std::string metavar, std::string help, std::size_t min_count = 0,
                        std::size_t max_count = static_cast<std::size_t>(-1));

  // Returns false if the program should exit 0 (help was printed on stdout). Throws UsageError for an
  // unknown option, a missing value, a malformed --set or too few positional arguments.
  bool parse(int argc, char** argv);

  std::string get(const std::string& name) const;  // value or default ("" if neither)
  bool has(const std::string& name) const;         // given on the command line, or has a default
  bool flag(const std::string& name) const;
  // Numeric values; throw UsageError naming the option for text that is not a number.
  long getInt(const std::string& name) const;
  double getDouble(const std::string& name) const;
  // Throws UsageError naming the option if it was not given and has no default.
  std::string require(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // --config FILE (or `default_config` if not given; "" = none) with the --set overrides applied.
  ConfigNode config(const std::string& default_config = "") const;
  std::string usage() const;
  const std::string& program() const { return program_; }

 private:
  const CommandLineOption* find(const std::string& name) const;

  std::string program_;
  std::string summary_;
  std::vector<CommandLineOption> options_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> overrides_;
  std::string positional_metavar_;  // "" = positional arguments not accepted
  std::string positional_help_;
  std::size_t positional_min_ = 0;
  std::size_t positional_max_ = static_cast<std::size_t>(-1);
  std::vector<std::string> positional_;
};

// Runs a tool's body and turns its exceptions into one line on stderr and the exit status. The rule, the
// same for every tool:
//   0  success, or --help printed;
//   2  UsageError: the command line is wrong   -> "PROGRAM: what was wrong (see PROGRAM --help)";
//   1  any other core Error (a bad value in the configuration or a --set, a missing or corrupt input file,
//      a run that failed)                     -> "PROGRAM: what was wrong";
//   1  any other std::exception               -> "PROGRAM: unexpected error: what".
// Tools that use libtorch turn c10::Error into an Error before it gets here (df_core does not see torch).
int runTool(const std::string& program, int (*body)(int, char**), int argc, char** argv);

}  // namespace diffusion_facilitator
