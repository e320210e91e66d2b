#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

struct Argv {
  explicit Argv(std::vector<std::string> a) : args(std::move(a)) {
    for (auto& s : args) ptrs.push_back(s.data());
  }
  int argc() { return static_cast<int>(ptrs.size()); }
  char** argv() { return ptrs.data(); }
  std::vector<std::string> args;
  std::vector<char*> ptrs;
};

CommandLine makeCli() {
  return CommandLine("tool", "does things", {{"input", "in", ""}, {"epochs", "n", "3"}, {"dry-run", "f", "", true}});
}

TEST(CommandLine, ParsesValuesFlagsDefaultsAndOverrides) {
  CommandLine cli = makeCli();
  Argv a({"tool", "--input", "/data", "--dry-run", "--set", "train.epochs=7", "--set=train.lr=0.5", "--epochs=9"});
  ASSERT_TRUE(cli.parse(a.argc(), a.argv()));
  EXPECT_EQ(cli.get("input"), "/data");
  EXPECT_TRUE(cli.flag("dry-run"));
  EXPECT_EQ(cli.getInt("epochs"), 9);
  const ConfigNode c = cli.config();
  EXPECT_EQ(c.child("train").getInt("epochs", 0), 7);
  EXPECT_DOUBLE_EQ(c.child("train").getDouble("lr", 0), 0.5);
}

TEST(CommandLine, DefaultsAndErrors) {
  CommandLine cli = makeCli();
  Argv a({"tool"});
  ASSERT_TRUE(cli.parse(a.argc(), a.argv()));
  EXPECT_EQ(cli.getInt("epochs"), 3);
  EXPECT_FALSE(cli.flag("dry-run"));
  EXPECT_THROW(cli.require("input"), ConfigError);
  CommandLine bad = makeCli();
  Argv b({"tool", "--nope"});
  EXPECT_THROW(bad.parse(b.argc(), b.argv()), ConfigError);
  CommandLine missing = makeCli();
  Argv m({"tool", "--input"});
  EXPECT_THROW(missing.parse(m.argc(), m.argv()), ConfigError);
  CommandLine nan = makeCli();
  Argv n({"tool", "--epochs", "many"});
  ASSERT_TRUE(nan.parse(n.argc(), n.argv()));
  EXPECT_THROW(nan.getInt("epochs"), ConfigError);
}

TEST(CommandLine, HelpStopsTheTool) {
  CommandLine cli = makeCli();
  Argv a({"tool", "--help"});
  testing::internal::CaptureStdout();
  EXPECT_FALSE(cli.parse(a.argc(), a.argv()));
  EXPECT_NE(testing::internal::GetCapturedStdout().find("--epochs VALUE"), std::string::npos);
}

TEST(CommandLine, ShortHelpAndHelpListsDefaults) {
  CommandLine cli = makeCli();
  Argv a({"tool", "-h"});
  testing::internal::CaptureStdout();
  EXPECT_FALSE(cli.parse(a.argc(), a.argv()));
  const std::string help = testing::internal::GetCapturedStdout();
  EXPECT_NE(help.find("usage: tool [options]\ndoes things\n"), std::string::npos);
  EXPECT_NE(help.find("--epochs VALUE\n      n (default: 3)"), std::string::npos);
  EXPECT_NE(help.find("--dry-run\n      f\n"), std::string::npos);
  EXPECT_NE(help.find("--set VALUE"), std::string::npos);
}

TEST(CommandLine, MistakesAreUsageErrors) {
  const std::vector<std::vector<std::string>> mistakes = {
      {"tool", "--nope"},           {"tool", "-x"},          {"tool", "--input"},      {"tool", "stray"},
      {"tool", "--set", "novalue"}, {"tool", "--set", "=1"}, {"tool", "--dry-run=yes"}};
  for (const auto& m : mistakes) {
    CommandLine cli = makeCli();
    Argv a(m);
    EXPECT_THROW(cli.parse(a.argc(), a.argv()), UsageError) << m.back();
  }
  CommandLine cli = makeCli();
  Argv a({"tool", "--epochs", "2.5"});
  ASSERT_TRUE(cli.parse(a.argc(), a.argv()));
  EXPECT_THROW(cli.getInt("epochs"), UsageError);
  EXPECT_DOUBLE_EQ(cli.getDouble("epochs"), 2.5);
  for (const char* not_finite : {"nan", "inf", "-inf", "1e999"}) {
    CommandLine c = makeCli();
    Argv n({"tool", "--epochs", not_finite});
    ASSERT_TRUE(c.parse(n.argc(), n.argv()));
    EXPECT_THROW(c.getDouble("epochs"), UsageError) << not_finite;
  }
  EXPECT_THROW(cli.require("input"), UsageError);
  try {
    cli.require("input");
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "option --input is required");  // runTool adds the program's name
  }
}

TEST(CommandLine, PositionalArgumentsInOrderBetweenOptions) {
  CommandLine cli = makeCli();
  cli.acceptPositional("SESSION", "session folders", 1);
  Argv a({"tool", "/a", "--epochs", "4", "/b", "--dry-run", "/c"});
  ASSERT_TRUE(cli.parse(a.argc(), a.argv()));
  EXPECT_EQ(cli.positional(), (std::vector<std::string>{"/a", "/b", "/c"}));
  EXPECT_EQ(cli.getInt("epochs"), 4);
  EXPECT_TRUE(cli.flag("dry-run"));
  EXPECT_NE(cli.usage().find("usage: tool [options] SESSION...\n"), std::string::npos);

  CommandLine none = makeCli();
  none.acceptPositional("SESSION", "session folders", 1);
  Argv n({"tool", "--epochs", "4"});
  EXPECT_THROW(none.parse(n.argc(), n.argv()), UsageError);
}

TEST(CommandLine, AFixedNumberOfPositionalArguments) {
  auto make = [] {
    CommandLine cli = makeCli();
    cli.acceptPositional("IN OUT", "input and output", 2, 2);
    return cli;
  };
  CommandLine two = make();
  Argv a({"tool", "in", "out"});
  ASSERT_TRUE(two.parse(a.argc(), a.argv()));
  EXPECT_EQ(two.positional(), (std::vector<std::string>{"in", "out"}));
  EXPECT_NE(two.usage().find("usage: tool [options] IN OUT\n"), std::string::npos) << two.usage();
  for (const std::vector<std::string>& words :
       {std::vector<std::string>{"tool", "in"}, std::vector<std::string>{"tool", "in", "out", "extra"}}) {
    CommandLine cli = make();
    Argv w(words);
    try {
      cli.parse(w.argc(), w.argv());
      ADD_FAILURE() << words.size() - 1 << " positional arguments were accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("expects 2 IN OUT argument(s), got " + std::to_string(words.size() - 1)),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(makeCli().acceptPositional("X", "", 3, 1), ConfigError);
}

TEST(CommandLine, ShorthandOptionsAreOverridesInCommandLineOrder) {
  auto make = [] { return CommandLine("tool", "", {{"epochs", "epochs", "", false, "training.epochs"}}); };
  CommandLine later_shorthand = make();
  Argv a({"tool", "--set", "training.epochs=5", "--epochs", "3"});
  ASSERT_TRUE(later_shorthand.parse(a.argc(), a.argv()));
  EXPECT_EQ(later_shorthand.config().child("training").getInt("epochs", 0), 3);
  EXPECT_EQ(later_shorthand.get("epochs"), "3");
  CommandLine later_set = make();
  Argv b({"tool", "--epochs", "3", "--set", "training.epochs=5"});
  ASSERT_TRUE(later_set.parse(b.argc(), b.argv()));
  EXPECT_EQ(later_set.config().child("training").getInt("epochs", 0), 5);
  CommandLine absent = make();
  Argv c({"tool"});
  ASSERT_TRUE(absent.parse(c.argc(), c.argv()));
  EXPECT_FALSE(absent.config().child("training").has("epochs"));
}

TEST(CommandLine, ToolMayReplaceTheConfigOption) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "df_command_line_test.yaml";
  std::ofstream(file) << "style: musician\nseed: 2\n";
  CommandLine cli("tool", "", {{"config", "simulator settings", file.string()}});
  Argv a({"tool", "--set", "seed=7"});
  ASSERT_TRUE(cli.parse(a.argc(), a.argv()));
  const ConfigNode c = cli.config();
  EXPECT_EQ(c.getString("style", ""), "musician");
  EXPECT_EQ(c.getInt("seed", 0), 7);
  const std::string help = cli.usage();
  EXPECT_NE(help.find("simulator settings (default: " + file.string() + ")"), std::string::npos);
  EXPECT_EQ(help.find("YAML configuration file"), std::string::npos);  // the built-in entry is not added
  std::filesystem::remove(file);
}

TEST(CommandLine, WithoutConfigRejectsConfigAndSet) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"tool", "--config", "x.yaml"}, std::vector<std::string>{"tool", "--set", "a=1"}}) {
    CommandLine cli = makeCli();
    cli.withoutConfig();
    Argv a(args);
    EXPECT_THROW(cli.parse(a.argc(), a.argv()), UsageError) << args[1];
    EXPECT_EQ(cli.usage().find("--config"), std::string::npos);
    EXPECT_EQ(cli.usage().find("--set"), std::string::npos);
  }
}

TEST(RunTool, ExitStatusAndOneLineMessage) {
  Argv a({"tool"});
  auto run = [&](int (*body)(int, char**), std::string* err) {
    testing::internal::CaptureStderr();
    const int rc = runTool("tool", body, a.argc(), a.argv());
    *err = testing::internal::GetCapturedStderr();
    return rc;
  };
  std::string err;
  EXPECT_EQ(run(
                +[](int, char**) { return 0; }, &err),
            0);
  EXPECT_EQ(err, "");
  EXPECT_EQ(run(
                +[](int, char**) -> int { throw UsageError("option --input is required"); }, &err),
            2);
  EXPECT_EQ(err, "tool: option --input is required (see tool --help)\n");
  EXPECT_EQ(run(
                +[](int, char**) -> int { throw ConfigError("key 'style': bad"); }, &err),
            1);
  EXPECT_EQ(err, "tool: key 'style': bad\n");
  EXPECT_EQ(run(
                +[](int, char**) -> int { throw FormatError("/x: missing"); }, &err),
            1);
  EXPECT_EQ(err, "tool: /x: missing\n");
  EXPECT_EQ(run(
                +[](int, char**) -> int { throw std::runtime_error("boom"); }, &err),
            1);
  EXPECT_EQ(err, "tool: unexpected error: boom\n");
  // A real parse inside the body: an unknown option is a usage error, --help a success.
  auto parse = +[](int argc, char** argv) {
    CommandLine cli = makeCli();
    cli.parse(argc, argv);
    return 0;
  };
  Argv unknown({"tool", "--nope"});
  testing::internal::CaptureStderr();
  EXPECT_EQ(runTool("tool", parse, unknown.argc(), unknown.argv()), 2);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "tool: unknown option --nope (see tool --help)\n");
  Argv help({"tool", "--help"});
  testing::internal::CaptureStdout();
  EXPECT_EQ(runTool("tool", parse, help.argc(), help.argv()), 0);
  EXPECT_NE(testing::internal::GetCapturedStdout().find("usage: tool"), std::string::npos);
}

}  // namespace
}  // namespace diffusion_facilitator
