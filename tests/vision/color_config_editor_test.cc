// The text edit that writes a learned colour into a scenario file: the entry
// replaced or appended, every other line kept, and the result loads.
#include "omniform/vision/color_config_editor.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "omniform/config/scenario_config.h"

namespace omniform::vision {
namespace {

std::string PaperSwitching() {
  std::ifstream in(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

config::ColorConfig Learned(const std::string& name) {
  config::ColorConfig c;
  c.name = name;
  c.y = {50, 200};
  c.u = {70, 88};
  c.v = {71, 87};
  c.yuv = {120, 79, 79};
  return c;
}

// Lines of `text` that are not in `edited` (and so were changed or lost).
int LinesLost(const std::string& text, const std::string& edited) {
  std::stringstream in(text);
  std::string line;
  int lost = 0;
  while (std::getline(in, line)) lost += edited.find(line + "\n") == std::string::npos;
  return lost;
}

const config::ColorConfig* Find(const std::vector<config::ColorConfig>& colors, const std::string& name) {
  for (const auto& c : colors) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

TEST(ColorConfigEditor, ReplacesAFlowEntryAndKeepsEveryOtherLine) {
  const std::string text = PaperSwitching();
  const config::ScenarioConfig before = config::LoadScenarioConfigFromString(text, "before");
  const ColorEdit edit = WriteColorEntry(text, ColorList::kColors, Learned("green"), before.colors, false);
  EXPECT_TRUE(edit.replaced);
  EXPECT_EQ(LinesLost(text, edit.text), 1) << "only green's line changes";
  EXPECT_NE(edit.text.find("  - {name: green, y: [50, 200], u: [70, 88], v: [71, 87], yuv: [120, 79, 79]}\n"),
            std::string::npos);
  EXPECT_NE(edit.text.find("# ΔT of the paper, 20 Hz"), std::string::npos);
  const config::ScenarioConfig after = config::LoadScenarioConfigFromString(edit.text, "after");
  ASSERT_EQ(after.colors.size(), 3u);
  EXPECT_EQ(after.colors[1].name, "green");
  EXPECT_EQ(after.colors[1].u, (std::array<int, 2>{70, 88}));
  EXPECT_EQ(after.colors[1].yuv, (std::array<int, 3>{120, 79, 79}));
  EXPECT_EQ(after.colors[0].v, before.colors[0].v);
  EXPECT_EQ(after.robots.size(), before.robots.size());
}

TEST(ColorConfigEditor, AppendsOnlyWithAdd) {
  const std::string text = PaperSwitching();
  const config::ScenarioConfig before = config::LoadScenarioConfigFromString(text, "before");
  try {
    WriteColorEntry(text, ColorList::kColors, Learned("violet"), before.colors, false);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no entry named 'violet'"), std::string::npos) << e.what();
  }
  const ColorEdit edit = WriteColorEntry(text, ColorList::kColors, Learned("violet"), before.colors, true);
  EXPECT_FALSE(edit.replaced);
  EXPECT_EQ(LinesLost(text, edit.text), 0);
  const config::ScenarioConfig after = config::LoadScenarioConfigFromString(edit.text, "after");
  ASSERT_EQ(after.colors.size(), 4u);
  EXPECT_EQ(after.colors[3].name, "violet");
}

TEST(ColorConfigEditor, ReplacesABlockMapEntryAndKeepsAOneLineEntrysComment) {
  const std::string text =
      "%YAML:1.0\n---\nrobots:\n  - {id: 1, color: red}\n  - {id: 2, color: green}\n"
      "formations:\n  shapes:\n    - name: pair\n      shape:\n        - {robot: 1, x_m: 0, y_m: 0}\n"
      "        - {robot: 2, x_m: -1, y_m: 0}\n      edges:\n        - {from: 1, to: 2, controller: SBC}\n"
      "leader:\n  segments:\n    - {type: line, length_m: 1, speed_mps: 0.3}\n"
      "colors:\n"
      "  - name: red   # the leader\n"
      "    y: [40, 220]\n"
      "    u: [108, 148]\n"
      "\n"
      "    v: [178, 218]\n"
      "  - {name: green, y: [40, 220], u: [59, 99], v: [59, 99]}  # the follower\n"
      "# the end\n";
  const config::ScenarioConfig before = config::LoadScenarioConfigFromString(text, "before");
  ColorEdit edit = WriteColorEntry(text, ColorList::kColors, Learned("red"), before.colors, false);
  EXPECT_TRUE(edit.replaced);
  EXPECT_EQ(edit.text.find("    u: [108, 148]"), std::string::npos) << "the block entry is gone";
  EXPECT_NE(edit.text.find("\n  - {name: red, y: [50, 200]"), std::string::npos);
  EXPECT_NE(edit.text.find("# the end\n"), std::string::npos);
  edit = WriteColorEntry(edit.text, ColorList::kColors, Learned("green"), before.colors, false);
  EXPECT_NE(edit.text.find("yuv: [120, 79, 79]}  # the follower\n"), std::string::npos) << edit.text;
  const config::ScenarioConfig after = config::LoadScenarioConfigFromString(edit.text, "after");
  EXPECT_EQ(after.colors.size(), 2u);
  EXPECT_EQ(Find(after.colors, "red")->u, (std::array<int, 2>{70, 88}));
}

TEST(ColorConfigEditor, WritesTheWholePaletteInForceWhenTheListIsAbsent) {
  const std::string text =
      "%YAML:1.0\nrobots:\n  - {id: 1, color: red}\nleader:\n  segments:\n"
      "    - {type: line, length_m: 1, speed_mps: 0.3}\n";
  const ColorEdit edit = WriteColorEntry(text, ColorList::kColors, Learned("green"), config::DefaultColors(), false);
  EXPECT_TRUE(edit.replaced);
  const config::ScenarioConfig after = config::LoadScenarioConfigFromString(edit.text, "after");
  ASSERT_EQ(after.colors.size(), config::DefaultColors().size()) << "the defaults stay in force";
  EXPECT_EQ(Find(after.colors, "green")->v, (std::array<int, 2>{71, 87}));
  EXPECT_EQ(Find(after.colors, "red")->v, config::DefaultColors()[0].v);
}

TEST(ColorConfigEditor, WritesTheFloorUnderVision) {
  const std::string text = PaperSwitching();
  config::ColorConfig floor = Learned("floor");
  floor.u = {118, 138};
  floor.v = {118, 138};
  // No `vision:` yet: added, with the floor alone (it replaces the default of that name).
  ColorEdit edit = WriteColorEntry(text, ColorList::kFloorColors, floor, config::DefaultFloorColors(), false);
  EXPECT_TRUE(edit.replaced);
  EXPECT_NE(edit.text.find("vision:\n  floor_colors:\n    - {name: floor, y: [50, 200], u: [118, 138], v: [118, 138]}\n"),
            std::string::npos);
  config::ScenarioConfig after = config::LoadScenarioConfigFromString(edit.text, "after");
  ASSERT_EQ(after.vision.floor_colors.size(), 1u);
  EXPECT_EQ(after.vision.floor_colors[0].u, (std::array<int, 2>{118, 138}));
  // A second floor colour appended to the list that is now there.
  config::ColorConfig carpet = floor;
  carpet.name = "carpet";
  carpet.u = {90, 100};
  edit = WriteColorEntry(edit.text, ColorList::kFloorColors, carpet, after.vision.floor_colors, true);
  EXPECT_FALSE(edit.replaced);
  after = config::LoadScenarioConfigFromString(edit.text, "after");
  ASSERT_EQ(after.vision.floor_colors.size(), 2u);
  EXPECT_EQ(after.vision.floor_colors[1].name, "carpet");
  // `vision:` present without floor_colors (a comment line only): the list goes under it.
  const std::string with_vision = text + "\nvision:\n  # tuned later\n";
  edit = WriteColorEntry(with_vision, ColorList::kFloorColors, floor, config::DefaultFloorColors(), false);
  EXPECT_NE(edit.text.find("vision:\n  floor_colors:\n    - {name: floor"), std::string::npos) << edit.text;
  EXPECT_EQ(config::LoadScenarioConfigFromString(edit.text, "after").vision.floor_colors[0].u,
            (std::array<int, 2>{118, 138}));
}

TEST(ColorConfigEditor, RefusesWhatItCannotEditByLine) {
  const std::string text = "%YAML:1.0\nrobots:\n  - {id: 1, color: red}\ncolors: [{name: red, u: [0, 9]}]\n";
  try {
    WriteColorEntry(text, ColorList::kColors, Learned("red"), config::DefaultColors(), false);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 4: `colors` is written inline"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteColorEntry(text, ColorList::kColors, Learned("dark red"), config::DefaultColors(), true),
               std::invalid_argument);
  EXPECT_THROW(WriteColorEntry("%YAML:1.0\ncolors:\n  shade: 3\n", ColorList::kColors, Learned("red"), {}, true),
               std::invalid_argument);
}

}  // namespace
}  // namespace omniform::vision
