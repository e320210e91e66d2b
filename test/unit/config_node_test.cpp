#include <filesystem>
#include <functional>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kYaml = R"(
pose:
  backend: posenet
  views: 6
  fov_deg: 100.5
  enabled: true
  pitches: [-10, 0]
policy:
  conditioning: plotted
)";

TEST(ConfigNode, TypedReadsWithDefaults) {
  const ConfigNode c = ConfigNode::fromString(kYaml, "test.yaml");
  const ConfigNode pose = c.child("pose");
  EXPECT_EQ(pose.getString("backend", "x"), "posenet");
  EXPECT_EQ(pose.getInt("views", 1, 1, 16), 6);
  EXPECT_DOUBLE_EQ(pose.getDouble("fov_deg", 90), 100.5);
  EXPECT_TRUE(pose.getBool("enabled", false));
  EXPECT_EQ(pose.getDoubleList("pitches", {}), (std::vector<double>{-10, 0}));
  EXPECT_EQ(pose.getInt("absent", 42), 42);
  EXPECT_EQ(c.child("nothing").getString("a", "dflt"), "dflt");
  EXPECT_EQ(c.child("policy").getChoice("conditioning", {"raw", "plotted"}, "raw"), "plotted");
  EXPECT_EQ(pose.path(), "pose");
}

TEST(ConfigNode, ErrorsNameKeyAllowedAndGiven) {
  const ConfigNode c = ConfigNode::fromString(kYaml, "test.yaml");
  std::string e = errorOf([&] { c.child("pose").getChoice("backend", {"openpose", "recorded"}, "recorded"); });
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("pose.backend"), std::string::npos) << e;
  EXPECT_NE(e.find("openpose, recorded"), std::string::npos) << e;
  EXPECT_NE(e.find("'posenet'"), std::string::npos) << e;
  e = errorOf([&] { c.child("pose").getInt("views", 1, 1, 4); });
  EXPECT_NE(e.find("pose.views"), std::string::npos) << e;
  EXPECT_NE(e.find("[1, 4]"), std::string::npos) << e;
  EXPECT_NE(e.find("'6'"), std::string::npos) << e;
  e = errorOf([&] { c.child("pose").getInt("backend", 1); });
  EXPECT_NE(e.find("an integer"), std::string::npos) << e;
  e = errorOf([&] { c.child("pose").getBool("views", false); });
  EXPECT_NE(e.find("true, false"), std::string::npos) << e;
  e = errorOf([&] { c.child("pose").child("backend"); });
  EXPECT_NE(e.find("a mapping"), std::string::npos) << e;
  e = errorOf([&] { c.child("pose").requireString("model"); });
  EXPECT_NE(e.find("pose.model"), std::string::npos) << e;
  e = errorOf([&] { c.child("pose").rejectUnknownKeys({"backend", "views", "fov_deg", "enabled"}); });
  EXPECT_NE(e.find("unknown key 'pose.pitches'"), std::string::npos) << e;
}

TEST(ConfigNode, OverridesCreateAndReplaceValues) {
  ConfigNode c = ConfigNode::fromString(kYaml);
  c.applyOverrides({"pose.views=8", "train.epochs=3", "train.optimizer.lr=0.001"});
  EXPECT_EQ(c.child("pose").getInt("views", 0), 8);
  EXPECT_EQ(c.child("train").getInt("epochs", 0), 3);
  EXPECT_DOUBLE_EQ(c.child("train").child("optimizer").getDouble("lr", 0), 0.001);
  EXPECT_EQ(c.child("pose").getString("backend", ""), "posenet");
  EXPECT_THROW(c.applyOverrides({"no_equals_sign"}), ConfigError);
  // "key=" would read as absent (the default) without a word: it is an error naming the override.
  const std::string e = errorOf([&] { c.applyOverrides({"train.epochs="}); });
  EXPECT_NE(e.find("'train.epochs=' has no value"), std::string::npos) << e;
  EXPECT_THROW(c.applyOverrides({"train.epochs=  "}), ConfigError);
  EXPECT_EQ(c.child("train").getInt("epochs", 0), 3);  // unchanged by the refused overrides
  c.applyOverrides({"train.note=''"});                 // an explicit empty string is a value
  EXPECT_EQ(c.child("train").getString("note", "x"), "");
}

TEST(ConfigNode, KeysGivenTwiceAreErrors) {
  // yaml-cpp keeps the first of two equal keys: an edit further down the file would be ignored silently.
  std::string e = errorOf([] { ConfigNode::fromString("a: 1\nb: 2\na: 5\n", "twice.yaml"); });
  EXPECT_NE(e.find("twice.yaml: key 'a' is given twice"), std::string::npos) << e;
  e = errorOf([] { ConfigNode::fromString("train:\n  epochs: 1\n  opt: {lr: 1, lr: 2}\n", "deep.yaml"); });
  EXPECT_NE(e.find("key 'train.opt.lr' is given twice"), std::string::npos) << e;
  e = errorOf([] { ConfigNode::fromString("seats:\n  - {id: 1, id: 2}\n", "list.yaml"); });
  EXPECT_NE(e.find("'seats.id' is given twice"), std::string::npos) << e;
  EXPECT_NO_THROW(ConfigNode::fromString("a: {x: 1}\nb: {x: 2}\n"));  // the same key in two mappings is fine
}

TEST(ConfigNode, FileErrors) {
  EXPECT_NE(errorOf([] { ConfigNode::loadFile("/nonexistent/x.yaml"); }).find("not found"), std::string::npos);
  EXPECT_NE(errorOf([] { ConfigNode::fromString("a: [1, 2", "bad.yaml"); }).find("bad.yaml"), std::string::npos);
  EXPECT_NE(errorOf([] { ConfigNode::fromString("- 1\n- 2\n", "list.yaml"); }).find("mapping"), std::string::npos);
}

TEST(ConfigNode, EveryShippedConfigParses) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(DF_SOURCE_DIR) + "/config")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(ConfigNode::loadFile(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GT(count, 0);
}

}  // namespace
}  // namespace diffusion_facilitator
