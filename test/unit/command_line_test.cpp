#include <gtest/gtest.h>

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

}  // namespace
}  // namespace diffusion_facilitator
