// The settings tables (field_table.h): one declaration per field gives reading with bounds (also bounds
// that depend on an earlier field), unknown keys rejected, the resolved dump in declaration order, and the
// record's own initialisers as defaults; plus ConfigNode's typed enum and list reads.
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {
namespace {

enum class Colour { kRed, kGreen };

struct Inner {
  double gain = 0.5;
};

struct Settings {
  Colour colour = Colour::kGreen;
  double low_m = 0.1;
  double high_m = 0.3;
  int count = 2;
  std::uint64_t seed = 7;
  bool enabled = true;
  std::string name = "default";
  double angle = 0.0;  // radians; written in degrees
  Inner nested;
  Inner section;
};

const EnumNames<Colour>& colourNames() {
  static const EnumNames<Colour> names = {{"red", Colour::kRed}, {"green", Colour::kGreen}};
  return names;
}

const FieldTable<Inner>& innerFields() {
  static const auto table = FieldTable<Inner>().number("gain", &Inner::gain, 0.0, 1.0);
  return table;
}

const FieldTable<Settings>& settingsFields() {
  using S = Settings;
  static const auto table =
      FieldTable<S>()
          .choice("colour", &S::colour, colourNames())
          .number("low_m", &S::low_m, 0.0, 1.0)
          .number("high_m", &S::high_m, &S::low_m, 1.0)  // at least low_m, as read
          .integer<int>("count", &S::count, 1, [](const S& s) { return static_cast<std::int64_t>(s.high_m * 100); })
          .integer<std::uint64_t>("seed", &S::seed, 0, INT64_MAX)
          .flag("enabled", &S::enabled)
          .text("name", &S::name)
          .angleDegrees("angle_deg", &S::angle, -180.0, 180.0)
          .number(
              "nested_gain", [](S& s) -> double& { return s.nested.gain; }, 0.0, 1.0)
          .section("section", &S::section, innerFields())
          .known("read_elsewhere");
  return table;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FieldTable, DefaultsAreTheRecordsOwn) {
  const Settings s = settingsFields().read(ConfigNode());
  const Settings d;
  EXPECT_EQ(s.colour, d.colour);
  EXPECT_DOUBLE_EQ(s.low_m, d.low_m);
  EXPECT_EQ(s.count, d.count);
  EXPECT_EQ(s.seed, d.seed);
  EXPECT_EQ(s.name, d.name);
  EXPECT_DOUBLE_EQ(s.section.gain, d.section.gain);
}

TEST(FieldTable, ReadsEveryKindOfField) {
  const Settings s = settingsFields().read(ConfigNode::fromString(
      "{colour: red, low_m: 0.2, high_m: 0.5, count: 40, seed: 12345678901, enabled: false, name: x, angle_deg: 90,"
      " nested_gain: 0.25, section: {gain: 0.75}}"));
  EXPECT_EQ(s.colour, Colour::kRed);
  EXPECT_DOUBLE_EQ(s.low_m, 0.2);
  EXPECT_DOUBLE_EQ(s.high_m, 0.5);
  EXPECT_EQ(s.count, 40);
  EXPECT_EQ(s.seed, 12345678901ULL);
  EXPECT_FALSE(s.enabled);
  EXPECT_EQ(s.name, "x");
  EXPECT_NEAR(s.angle, M_PI / 2, 1e-12);
  EXPECT_DOUBLE_EQ(s.nested.gain, 0.25);
  EXPECT_DOUBLE_EQ(s.section.gain, 0.75);
}

TEST(FieldTable, BoundsMayDependOnEarlierFields) {
  EXPECT_NE(errorOf([] { settingsFields().read(ConfigNode::fromString("{low_m: 0.4, high_m: 0.3}")); }).find("high_m"),
            std::string::npos);
  EXPECT_NO_THROW(settingsFields().read(ConfigNode::fromString("{low_m: 0.3, high_m: 0.3}")));
  // count <= high_m * 100: 30 by default, 50 after high_m: 0.5.
  EXPECT_THROW(settingsFields().read(ConfigNode::fromString("{count: 40}")), ConfigError);
  EXPECT_NO_THROW(settingsFields().read(ConfigNode::fromString("{high_m: 0.5, count: 40}")));
}

TEST(FieldTable, UnknownKeysAndBadValuesNameTheKey) {
  const std::string typo = errorOf([] { settingsFields().read(ConfigNode::fromString("{colur: red}")); });
  EXPECT_NE(typo.find("colur"), std::string::npos) << typo;
  const std::string nested = errorOf([] { settingsFields().read(ConfigNode::fromString("{section: {gian: 1}}")); });
  EXPECT_NE(nested.find("gian"), std::string::npos) << nested;
  const std::string colour = errorOf([] { settingsFields().read(ConfigNode::fromString("{colour: blue}")); });
  EXPECT_NE(colour.find("red"), std::string::npos) << colour;  // the allowed names
  EXPECT_NE(colour.find("blue"), std::string::npos) << colour;
  EXPECT_THROW(settingsFields().read(ConfigNode::fromString("{angle_deg: 200}")), ConfigError);
  EXPECT_NO_THROW(settingsFields().read(ConfigNode::fromString("{read_elsewhere: 3}")));  // known, not read
}

TEST(FieldTable, DumpIsInDeclarationOrderAndReadsBack) {
  Settings s;
  s.colour = Colour::kRed;
  s.angle = M_PI / 4;
  s.section.gain = 0.125;
  const YAML::Node dump = settingsFields().dump(s);
  std::vector<std::string> keys;
  for (const auto& entry : dump) keys.push_back(entry.first.as<std::string>());
  const std::vector<std::string> expected = {"colour",  "low_m", "high_m",    "count",       "seed",
                                             "enabled", "name",  "angle_deg", "nested_gain", "section"};
  EXPECT_EQ(keys, expected);  // read_elsewhere is known, not dumped
  EXPECT_EQ(dump["colour"].as<std::string>(), "red");
  EXPECT_NEAR(dump["angle_deg"].as<double>(), 45.0, 1e-12);
  YAML::Emitter out;
  out << dump;
  const Settings back = settingsFields().read(ConfigNode::fromString(out.c_str()));
  EXPECT_EQ(back.colour, Colour::kRed);
  EXPECT_NEAR(back.angle, M_PI / 4, 1e-12);
  EXPECT_DOUBLE_EQ(back.section.gain, 0.125);
}

TEST(FieldTable, AFieldDeclaredTwiceIsAProgrammingError) {
  EXPECT_THROW(
      FieldTable<Settings>().number("low_m", &Settings::low_m, 0.0, 1.0).number("low_m", &Settings::high_m, 0.0, 1.0),
      std::logic_error);
}

TEST(ConfigNodeTypedReads, EnumsAndLists) {
  const ConfigNode c =
      ConfigNode::fromString("{colour: red, names: [a, b], ids: [1, 2, 3], bad_ids: [1, x], scalar: 3}");
  EXPECT_EQ(c.getEnum("colour", colourNames(), Colour::kGreen), Colour::kRed);
  EXPECT_EQ(c.getEnum("absent", colourNames(), Colour::kGreen), Colour::kGreen);
  EXPECT_EQ(c.getStringList("names", {}), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(c.getStringList("absent", {"z"}), (std::vector<std::string>{"z"}));
  EXPECT_EQ(c.getIntList("ids", {}, 0, 10), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_THROW(c.getIntList("ids", {}, 0, 2), ConfigError);
  EXPECT_THROW(c.getIntList("bad_ids", {}), ConfigError);
  EXPECT_THROW(c.getStringList("scalar", {}), ConfigError);
}

// The simulator's settings through its tables: the resolved dump reads back to the same configuration,
// and its sections keep their order (session.yaml records it).
TEST(SimulatorSettingsTable, ResolvedDumpReadsBackToTheSameSettings) {
  SimulatorConfig c = loadSimulatorConfig(
      ConfigNode::fromString("{style: musician, seed: 9, scene: {camera_height: 1.1}, discussion: {turn_sigma: 0.4},"
                             " estimator: {jitter_px: 1.5}, styles: {musician: {sway_m: 0.03}}}"));
  std::vector<std::string> keys;
  for (const auto& entry : c.resolved) keys.push_back(entry.first.as<std::string>());
  const std::vector<std::string> expected = {"style",      "duration_s", "fps",         "image_width",  "image_height",
                                             "seed",       "render",     "facilitator", "jpeg_quality", "scene",
                                             "discussion", "estimator",  "style_params"};
  EXPECT_EQ(keys, expected);
  YAML::Node again = YAML::Clone(c.resolved);
  again["styles"]["musician"] = again["style_params"];
  again.remove("style_params");
  YAML::Emitter out;
  out << again;
  const SimulatorConfig back = loadSimulatorConfig(ConfigNode::fromString(out.c_str()));
  EXPECT_EQ(YAML::Dump(back.resolved), YAML::Dump(c.resolved));
  EXPECT_DOUBLE_EQ(back.scene.camera_height, 1.1);
  EXPECT_DOUBLE_EQ(back.style_params.sway_m, 0.03);
  EXPECT_EQ(back.scene.seats.size(), defaultSeats().size());
}

}  // namespace
}  // namespace diffusion_facilitator
