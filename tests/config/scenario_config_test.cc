#include "omniform/config/scenario_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "config/config_test_util.h"

#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace omniform::config {
namespace {

using ::testing::HasSubstr;

using testing::ErrorOf;
using testing::kPi;

// A small valid two-robot scenario; a test replaces whole sections by key and
// may append more.
std::string Scenario(const std::map<std::string, std::string>& replace = {},
                     const std::string& extra = "") {
  std::map<std::string, std::string> sections = {
      {"robots",
       "robots:\n"
       "  - {id: 1, color: red}\n"
       "  - {id: 2, color: green, start: {x_m: -1.0, theta_deg: 90}}\n"},
      {"formations",
       "formations:\n"
       "  shapes:\n"
       "    - name: pair\n"
       "      shape:\n"
       "        - {robot: 1, x_m: 0, y_m: 0}\n"
       "        - {robot: 2, x_m: -1, y_m: 0}\n"
       "      edges:\n"
       "        - {from: 1, to: 2, controller: SBC}\n"},
      {"leader",
       "leader:\n"
       "  segments:\n"
       "    - {type: line, length_m: 2, speed_mps: 0.3}\n"},
  };
  for (const auto& [key, text] : replace) sections[key] = text;
  std::string yaml = "%YAML:1.0\n";
  for (const auto& entry : sections) yaml += entry.second;
  return yaml + extra;
}

// Three robots with the SSC triangle of §IV; `edges` replaces the edge list.
std::string Triangle(const std::string& edges) {
  return Scenario({{"robots",
                    "robots:\n  - {id: 1, color: red}\n  - {id: 2, color: green}\n"
                    "  - {id: 3, color: blue}\n"},
                   {"formations",
                    "formations:\n  shapes:\n    - name: tri\n      shape:\n"
                    "        - {robot: 1, x_m: 0, y_m: 0}\n        - {robot: 2, x_m: -1, y_m: 0.5}\n"
                    "        - {robot: 3, x_m: -1, y_m: -0.5}\n      edges:\n" +
                        edges}});
}

ScenarioConfig Load(const std::string& text) { return LoadScenarioConfigFromString(text, "s.yaml"); }

TEST(ScenarioConfig, LoadsThePaperSwitchingScenario) {
  const ScenarioConfig c = LoadScenarioConfig(OMNIFORM_SOURCE_DIR "/configs/paper_switching.yaml");
  EXPECT_EQ(c.name, "paper_switching");
  ASSERT_EQ(c.robots.size(), 3u);
  EXPECT_EQ(c.robots[2].id, 3);
  EXPECT_DOUBLE_EQ(c.run.control_period, 0.05);
  EXPECT_LT(c.switching.r1, c.switching.r2);
  EXPECT_GE(c.formations.shapes.size(), 2u);
  EXPECT_EQ(c.formations.initial, "triangle");
  EXPECT_EQ(c.formations.on_obstacle, "");  // Figs. 11-12: the triangle is kept
  ASSERT_NE(c.Formation("triangle"), nullptr);
  ASSERT_NE(c.Formation("in_line"), nullptr);
  EXPECT_EQ(c.Formation("triangle")->edges.size(), 3u);
  EXPECT_FALSE(c.obstacles.empty());
  EXPECT_EQ(c.leader.segments.at(1).type, SegmentType::kSinusoid);
}

TEST(ScenarioConfig, LoadsThePaperLeaderFollowingScenario) {
  const ScenarioConfig c =
      LoadScenarioConfig(OMNIFORM_SOURCE_DIR "/configs/paper_leader_following.yaml");
  ASSERT_EQ(c.robots.size(), 2u);
  ASSERT_EQ(c.leader.segments.size(), 1u);
  const SegmentConfig& circle = c.leader.segments[0];
  EXPECT_EQ(circle.type, SegmentType::kCircle);
  EXPECT_DOUBLE_EQ(circle.speed, 0.4);
  EXPECT_DOUBLE_EQ(circle.radius, 1.05);
  const EdgeConfig& edge = c.formations.shapes.at(0).edges.at(0);
  EXPECT_EQ(edge.controller, EdgeController::kSeparationBearing);
  ASSERT_TRUE(edge.separation && edge.bearing);
  EXPECT_DOUBLE_EQ(*edge.separation, 0.6);
  EXPECT_NEAR(*edge.bearing, kPi, 1e-12);
  ASSERT_EQ(c.faults.size(), 1u);
  EXPECT_EQ(c.faults[0].type, FaultType::kRestrain);
  EXPECT_DOUBLE_EQ(c.faults[0].end - c.faults[0].start, 5.0);
}

TEST(ScenarioConfig, AppliesDefaults) {
  const ScenarioConfig c = Load(Scenario());
  EXPECT_EQ(c.name, "s");  // the file's stem
  EXPECT_DOUBLE_EQ(c.run.duration, 60.0);
  EXPECT_DOUBLE_EQ(c.run.control_period, 0.05);
  EXPECT_EQ(c.run.time_mode, TimeMode::kLockstep);
  EXPECT_DOUBLE_EQ(c.gains.k1, 1.0);
  EXPECT_DOUBLE_EQ(c.switching.r2, 3.0);
  EXPECT_DOUBLE_EQ(c.sensing.corruption_fraction, 0.175);
  EXPECT_DOUBLE_EQ(c.report.settle, 5.0);
  EXPECT_DOUBLE_EQ(c.robots[1].camera.xi, 1.0);
  EXPECT_EQ(c.colors.size(), static_cast<std::size_t>(kMaxColors));  // default palette
  EXPECT_EQ(c.formations.initial, "pair");
  EXPECT_NEAR(c.robots[1].start.theta, kPi / 2, 1e-12);
  EXPECT_NEAR(c.robots[0].truck.MinTurningRadius(), 0.33 / std::tan(kPi / 6), 1e-6);
}

TEST(ScenarioConfig, PerRobotSectionsOverrideTheTopLevelOnes) {
  const ScenarioConfig c = Load(Scenario(
      {{"robots",
        "robots:\n  - {id: 2, color: green, camera: {xi: 0.8}}\n  - {id: 1, color: red}\n"}},
      "camera: {xi: 0.9, fx_px: 200}\ntruck: {max_speed_mps: 0.8}\n"));
  ASSERT_EQ(c.robots.size(), 2u);
  EXPECT_EQ(c.robots[0].id, 1);  // sorted by id
  EXPECT_DOUBLE_EQ(c.Robot(1).camera.xi, 0.9);
  EXPECT_DOUBLE_EQ(c.Robot(2).camera.xi, 0.8);
  EXPECT_DOUBLE_EQ(c.Robot(2).camera.fx, 200.0);
  EXPECT_DOUBLE_EQ(c.Robot(2).truck.max_speed, 0.8);
}

TEST(ScenarioConfig, RejectsATypoedKey) {
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "gains: {k1: 1, kk2: 2}\n")); }),
              HasSubstr("s.yaml: gains.kk2: unknown key (did you mean k2?)"));
}

TEST(ScenarioConfig, RejectsAWrongTypeDeepInARobot) {
  EXPECT_EQ(ErrorOf([] {
              Load(Scenario({{"robots",
                              "robots:\n  - {id: 1, color: red}\n"
                              "  - {id: 2, color: green, camera: {xi: abc}}\n"}}));
            }),
            "s.yaml: robots[1].camera.xi: expected a number >= 0, got the string \"abc\"");
}

TEST(ScenarioConfig, RejectsAnOutOfRangeGain) {
  EXPECT_EQ(ErrorOf([] { Load(Scenario({}, "gains: {k1: -1}\n")); }),
            "s.yaml: gains.k1: expected a number > 0, got -1");
}

TEST(ScenarioConfig, ReadsTheRejoinFractionOnByDefault) {
  EXPECT_EQ(Load(Scenario()).gains.rejoin_fraction, 0.4);
  EXPECT_EQ(Load(Scenario({}, "gains: {rejoin_fraction: 0}\n")).gains.rejoin_fraction, 0.0);  // the paper's k2
  EXPECT_EQ(Load(Scenario({}, "gains: {rejoin_fraction: 0.25}\n")).gains.rejoin_fraction, 0.25);
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "gains: {rejoin_fraction: -0.1}\n")); }),
              HasSubstr("s.yaml: gains.rejoin_fraction: expected a number"));
}

// formations.transition_s: 0 (the polar ramp) by default; a change's smooth
// place transition takes T > 0; a negative or non-number is refused by name.
TEST(ScenarioConfig, ReadsTheFormationTransitionTime) {
  const auto with = [](const std::string& value) {
    return Scenario({{"formations",
                      "formations:\n  transition_s: " + value +
                          "\n  shapes:\n    - name: pair\n      shape:\n        - {robot: 1, x_m: 0, y_m: 0}\n"
                          "        - {robot: 2, x_m: -1, y_m: 0}\n      edges:\n"
                          "        - {from: 1, to: 2, controller: SBC}\n"}});
  };
  EXPECT_EQ(Load(Scenario()).formations.transition_time, 0.0);
  EXPECT_EQ(Load(with("5")).formations.transition_time, 5.0);
  EXPECT_EQ(Load(with("0")).formations.transition_time, 0.0);
  EXPECT_EQ(ErrorOf([&] { Load(with("-1")); }), "s.yaml: formations.transition_s: expected a number >= 0, got -1");
  EXPECT_EQ(ErrorOf([&] { Load(with("soon")); }),
            "s.yaml: formations.transition_s: expected a number >= 0, got the string \"soon\"");
}

TEST(ScenarioConfig, ReadsTheControllerInputAndFeedForward) {
  const ScenarioConfig defaults = Load(Scenario());
  EXPECT_EQ(defaults.estimators.controller_input, ControllerInput::kLeaderObserver);
  EXPECT_TRUE(defaults.gains.feed_forward);
  EXPECT_TRUE(defaults.gains.feed_forward_turn_rate);
  const ScenarioConfig c =
      Load(Scenario({}, "estimators: {controller_input: team_localizer}\ngains: {feed_forward: false}\n"));
  EXPECT_EQ(c.estimators.controller_input, ControllerInput::kTeamLocalizer);
  EXPECT_FALSE(c.gains.feed_forward);
  const ScenarioConfig v_only = Load(Scenario({}, "gains: {feed_forward_turn_rate: false}\n"));
  EXPECT_TRUE(v_only.gains.feed_forward);
  EXPECT_FALSE(v_only.gains.feed_forward_turn_rate);
}

TEST(ScenarioConfig, RejectsAnUnknownControllerInputAndANonBooleanFeedForward) {
  EXPECT_EQ(ErrorOf([] { Load(Scenario({}, "estimators: {controller_input: ekf}\n")); }),
            "s.yaml: estimators.controller_input: expected one of leader_observer|team_localizer, got \"ekf\"");
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "gains: {feed_forward: maybe}\n")); }),
              HasSubstr("s.yaml: gains.feed_forward: expected"));
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "gains: {feed_forward_turn_rate: 2}\n")); }),
              HasSubstr("s.yaml: gains.feed_forward_turn_rate: expected"));
}

TEST(ScenarioConfig, RejectsAMissingRequiredKey) {
  EXPECT_THAT(ErrorOf([] { Load(Scenario({{"leader", "leader: {mode: path}\n"}})); }),
              HasSubstr("s.yaml: leader.segments: required key is missing"));
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({{"leader", "leader:\n  segments:\n    - {type: arc, speed_mps: 0.3, radius_m: 1}\n"}}));
              }),
              HasSubstr("leader.segments[0].angle_deg: required key is missing (expected a number"));
}

TEST(ScenarioConfig, RejectsAMissingFile) {
  EXPECT_THAT(ErrorOf([] { LoadScenarioConfig("/nonexistent/x.yaml"); }),
              HasSubstr("/nonexistent/x.yaml: cannot read the configuration: no such file"));
}

TEST(ScenarioConfig, RejectsR1NotBelowR2) {
  EXPECT_EQ(ErrorOf([] { Load(Scenario({}, "switching: {r1_m: 3.0, r2_m: 2.0}\n")); }),
            "s.yaml: switching.r1_m: expected r1_m < r2_m (2), got 3");
}

TEST(ScenarioConfig, RejectsATeammateTimeoutThatOneLateHeartbeatWouldTrip) {
  EXPECT_EQ(ErrorOf([] { Load(Scenario({}, "run: {heartbeat_period_s: 0.5, teammate_lost_after_s: 0.9}\n")); }),
            "s.yaml: run.teammate_lost_after_s: expected more than 2 x run.heartbeat_period_s (1), got 0.9");
  const ScenarioConfig ok = Load(Scenario({}, "run: {heartbeat_period_s: 0.2, teammate_lost_after_s: 0.5}\n"));
  EXPECT_EQ(0.2, ok.run.heartbeat_period);
  EXPECT_EQ(0.5, ok.run.teammate_lost_after);
}

TEST(ScenarioConfig, RejectsDeltaONotBelowDeltaSafe) {
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "switching: {delta_safe_m: 0.5, delta_o_m: 0.6}\n")); }),
              HasSubstr("s.yaml: switching.delta_o_m: expected delta_o_m < delta_safe_m (0.5), got 0.6"));
}

TEST(ScenarioConfig, PassClearanceIsOffByDefaultAndMustClearDeltaSafe) {
  EXPECT_EQ(0.0, Load(Scenario({}, "")).switching.pass_clearance);
  EXPECT_EQ(0.4, Load(Scenario({}, "switching: {delta_safe_m: 0.35, delta_o_m: 0.25, pass_clearance_m: 0.4}\n"))
                     .switching.pass_clearance);
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "switching: {delta_safe_m: 0.35, delta_o_m: 0.25, pass_clearance_m: 0.3}\n")); }),
              HasSubstr("s.yaml: switching.pass_clearance_m: expected 0 (off) or above delta_safe_m (0.35), got 0.3"));
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "switching: {pass_clearance_m: -0.1}\n")); }),
              HasSubstr("switching.pass_clearance_m"));
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "switching: {pass_clearance_m: wide}\n")); }),
              HasSubstr("switching.pass_clearance_m"));
}

TEST(ScenarioConfig, RejectsNonContiguousRobotIds) {
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({{"robots", "robots:\n  - {id: 1, color: red}\n  - {id: 3, color: green}\n"}}));
              }),
              HasSubstr("s.yaml: robots[1].id: expected an id in 1..2"));
}

TEST(ScenarioConfig, RejectsDuplicateRobotIds) {
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({{"robots", "robots:\n  - {id: 1, color: red}\n  - {id: 1, color: green}\n"}}));
              }),
              HasSubstr("s.yaml: robots[1].id: expected unique ids, got 1 again (also robots[0])"));
}

TEST(ScenarioConfig, RejectsAnEdgeFromAHigherToALowerId) {
  EXPECT_THAT(ErrorOf([] {
                Load(Triangle("        - {from: 1, to: 2, controller: SBC}\n"
                              "        - {from: 3, to: 2, controller: SBC}\n"));
              }),
              HasSubstr("s.yaml: formations.shapes[0].edges[1].to: expected from < to"));
}

TEST(ScenarioConfig, RejectsAnEdgeToAMissingRobot) {
  EXPECT_THAT(ErrorOf([] {
                Load(Triangle("        - {from: 1, to: 2, controller: SBC}\n"
                              "        - {from: 1, to: 4, controller: SBC}\n"));
              }),
              HasSubstr("formations.shapes[0].edges[1].to: expected an existing robot id in 1..3, got 4"));
}

TEST(ScenarioConfig, RejectsMoreThanTwoIncomingEdges) {
  const std::string four =
      Scenario({{"robots",
                 "robots:\n  - {id: 1, color: red}\n  - {id: 2, color: green}\n"
                 "  - {id: 3, color: blue}\n  - {id: 4, color: yellow}\n"},
                {"formations",
                 "formations:\n  shapes:\n    - name: diamond\n      shape:\n"
                 "        - {robot: 1, x_m: 0, y_m: 0}\n        - {robot: 2, x_m: -1, y_m: 1}\n"
                 "        - {robot: 3, x_m: -1, y_m: -1}\n        - {robot: 4, x_m: -2, y_m: 0.1}\n"
                 "      edges:\n        - {from: 1, to: 2, controller: SBC}\n"
                 "        - {from: 1, to: 3, controller: SBC}\n"
                 "        - {from: 1, to: 4, controller: SSC}\n"
                 "        - {from: 2, to: 4, controller: SSC}\n"
                 "        - {from: 3, to: 4, controller: SSC}\n"}});
  EXPECT_THAT(ErrorOf([&] { Load(four); }),
              HasSubstr("formations.shapes[0].edges[4].to: expected at most two incoming edges per "
                        "robot, robot 4 has more"));
}

TEST(ScenarioConfig, AcceptsTheSscTriangleAndChecksItsEdgeCount) {
  EXPECT_NO_THROW(Load(Triangle("        - {from: 1, to: 2, controller: SBC, l_m: 1.2, psi_deg: 150}\n"
                                "        - {from: 1, to: 3, controller: SSC}\n"
                                "        - {from: 2, to: 3, controller: SSC}\n")));
  EXPECT_THAT(ErrorOf([] {
                Load(Triangle("        - {from: 1, to: 2, controller: SBC}\n"
                              "        - {from: 1, to: 3, controller: SSC}\n"));
              }),
              HasSubstr("SSC into robot 3 expects two incoming edges, got 1"));
  EXPECT_THAT(ErrorOf([] {
                Load(Triangle("        - {from: 1, to: 2, controller: SBC}\n"
                              "        - {from: 1, to: 3, controller: SSC}\n"
                              "        - {from: 2, to: 3, controller: SBC}\n"));
              }),
              HasSubstr("edges[2].controller: expected the same controller on all edges into robot 3"));
  EXPECT_THAT(ErrorOf([] { Load(Triangle("        - {from: 1, to: 2, controller: SBC}\n")); }),
              HasSubstr("formations.shapes[0].edges: expected an incoming edge for every follower, robot 3"));
}

TEST(ScenarioConfig, RejectsDuplicateCollarColours) {
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({{"robots", "robots:\n  - {id: 1, color: red}\n  - {id: 2, color: red}\n"}}));
              }),
              HasSubstr("s.yaml: robots[1].color: expected distinct collar colours"));
}

TEST(ScenarioConfig, RejectsAnUndefinedColour) {
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({}, "colors:\n  - {name: red, v: [150, 255]}\n  - {name: blue, u: [150, 255]}\n"));
              }),
              HasSubstr("s.yaml: robots[1].color: expected one of the colors (blue|red), got \"green\""));
}

// Two-band collars (DESIGN.md, "Vision"): `collar_bands: [upper, lower]`
// instead of `color`, so that a team can have more identities than colours.
std::string TwoBandRobots(const std::string& first, const std::string& second) {
  return "robots:\n  - {id: 1, " + first + "}\n  - {id: 2, " + second + ", start: {x_m: -1.0}}\n";
}

TEST(ScenarioConfig, ReadsTwoBandCollarsBesideSingleColourOnes) {
  const ScenarioConfig c = Load(Scenario(
      {{"robots", "robots:\n  - {id: 1, collar_bands: [red, green]}\n  - {id: 2, collar_bands: [green, red]}\n"
                  "  - {id: 3, color: blue}\n"},
       {"formations", "formations:\n  shapes:\n    - name: line\n      shape:\n"
                      "        - {robot: 1, x_m: 0, y_m: 0}\n        - {robot: 2, x_m: -1, y_m: 0}\n"
                      "        - {robot: 3, x_m: -2, y_m: 0}\n      edges:\n"
                      "        - {from: 1, to: 2, controller: SBC}\n        - {from: 2, to: 3, controller: SBC}\n"}}));
  ASSERT_EQ(c.robots.size(), 3u);
  EXPECT_TRUE(c.Robot(1).HasTwoBandCollar());
  EXPECT_EQ(c.Robot(1).collar_bands, (std::vector<std::string>{"red", "green"}));
  EXPECT_EQ(c.Robot(1).color, "");
  EXPECT_EQ(c.Robot(2).collar_bands, (std::vector<std::string>{"green", "red"}));  // the swapped pair: another identity
  EXPECT_EQ(c.Robot(2).CollarIdentity(), "[green, red]");
  EXPECT_FALSE(c.Robot(3).HasTwoBandCollar());
  EXPECT_EQ(c.Robot(3).color, "blue");
  EXPECT_EQ(c.Robot(3).CollarIdentity(), "blue");
}

TEST(ScenarioConfig, RejectsBadTwoBandCollars) {
  const auto error = [](const std::string& first, const std::string& second) {
    return ErrorOf([&] { Load(Scenario({{"robots", TwoBandRobots(first, second)}})); });
  };
  EXPECT_THAT(error("collar_bands: [red, pink]", "color: blue"),
              HasSubstr("s.yaml: robots[0].collar_bands[1]: expected one of the colors (azure|blue|green|orange|red|"
                        "teal|violet|yellow), got \"pink\""));
  EXPECT_THAT(error("collar_bands: [red, red]", "color: blue"),
              HasSubstr("s.yaml: robots[0].collar_bands: expected two different colours (upper, lower), got \"red\" "
                        "twice"));
  EXPECT_THAT(error("collar_bands: [red, green]", "collar_bands: [red, green]"),
              HasSubstr("s.yaml: robots[1].collar_bands: expected distinct collar identities (teammates are told "
                        "apart by their collars), got [red, green] again (also robots[0])"));
  EXPECT_THAT(error("color: red, collar_bands: [red, green]", "color: blue"),
              HasSubstr("s.yaml: robots[0].collar_bands: expected either color (a single-colour collar) or "
                        "collar_bands (a two-band collar), not both"));
  EXPECT_THAT(error("start: {x_m: 1}", "color: blue"),
              HasSubstr("s.yaml: robots[0].color: required key is missing (expected color: a colour name, or "
                        "collar_bands: [upper, lower], two colour names)"));
  EXPECT_THAT(error("collar_bands: [red]", "color: blue"),
              HasSubstr("s.yaml: robots[0].collar_bands: expected a sequence of 2 strings, got 1 elements"));
  EXPECT_THAT(error("collar_bands: [red, 3]", "color: blue"),
              HasSubstr("s.yaml: robots[0].collar_bands[1]: expected a string, got"));
  EXPECT_THAT(error("collar_bands: red", "color: blue"),
              HasSubstr("s.yaml: robots[0].collar_bands: expected a sequence of 2 strings, got"));
  // A colour worn alone and as a band: a band seen without its partner
  // would be taken for the single collar.
  EXPECT_THAT(error("collar_bands: [red, green]", "color: green"),
              HasSubstr("s.yaml: robots[1].color: expected a colour that is no other robot's collar band, got "
                        "\"green\" (robots[0] wears it as a band"));
  EXPECT_THAT(error("color: green", "collar_bands: [red, green]"),
              HasSubstr("s.yaml: robots[1].collar_bands: expected a colour that is no other robot's single collar, "
                        "got \"green\" (robots[0] wears it alone"));
}

// Rendered vision knows a teammate by its collar alone, so the identities
// bound a team (56 two-band collars of 8 colours); geometric sensing
// (DESIGN.md "Geometric sensing") reports teammates by robot id, and the
// collars may repeat — still well formed and in the palette.
TEST(ScenarioConfig, GeometricSensingLetsCollarsRepeat) {
  const std::string robots =
      "robots:\n  - {id: 1, color: red}\n  - {id: 2, color: red, start: {x_m: -1.0}}\n"
      "  - {id: 3, collar_bands: [red, green], start: {x_m: -2.0}}\n"
      "  - {id: 4, collar_bands: [red, green], start: {x_m: -3.0}}\n";
  const std::string line =
      "formations:\n  shapes:\n    - name: line\n      shape:\n"
      "        - {robot: 1, x_m: 0, y_m: 0}\n        - {robot: 2, x_m: -1, y_m: 0}\n"
      "        - {robot: 3, x_m: -2, y_m: 0}\n        - {robot: 4, x_m: -3, y_m: 0}\n      edges:\n"
      "        - {from: 1, to: 2, controller: SBC}\n        - {from: 2, to: 3, controller: SBC}\n"
      "        - {from: 3, to: 4, controller: SBC}\n";
  const ScenarioConfig c =
      Load(Scenario({{"robots", robots}, {"formations", line}}, "sensing: {mode: geometric}\n"));
  ASSERT_EQ(c.robots.size(), 4u);
  EXPECT_EQ(c.Robot(2).color, "red");
  EXPECT_EQ(c.Robot(4).CollarIdentity(), "[red, green]");
  // Rendered (the default): the first repeat is refused, saying how a larger team is configured.
  EXPECT_THAT(ErrorOf([&] { Load(Scenario({{"robots", robots}, {"formations", line}})); }),
              HasSubstr("s.yaml: robots[1].color: expected distinct collar colours (teammates are told apart by "
                        "colour), got \"red\" again (also robots[0]); rendered vision tells at most 56 robots apart "
                        "(two-band collars of the 8 colours); with sensing.mode: geometric teammates are known by "
                        "robot id and collars may repeat"));
  EXPECT_THAT(ErrorOf([&] {
                Load(Scenario({{"robots", TwoBandRobots("collar_bands: [red, green]", "collar_bands: [red, green]")}}));
              }),
              HasSubstr("got [red, green] again (also robots[0]); rendered vision tells at most 56 robots apart"));
  // Geometric: the palette and the bands' form still hold.
  const auto geometric_error = [](const std::string& second) {
    return ErrorOf([&] {
      Load(Scenario({{"robots", TwoBandRobots("color: red", second)}}, "sensing: {mode: geometric}\n"));
    });
  };
  EXPECT_THAT(geometric_error("color: pink"),
              HasSubstr("s.yaml: robots[1].color: expected one of the colors (azure|blue|green|orange|red|teal|"
                        "violet|yellow), got \"pink\""));
  EXPECT_THAT(geometric_error("collar_bands: [blue, blue]"),
              HasSubstr("s.yaml: robots[1].collar_bands: expected two different colours (upper, lower)"));
  EXPECT_THAT(geometric_error("theta_deg: 0"), HasSubstr("s.yaml: robots[1].color: required key is missing"));
}

// The configs/scale_*.yaml teams beyond the collars' identities load and validate.
TEST(ScenarioConfig, LoadsTheScaleScenarios) {
  for (const auto& [file, robots] : std::vector<std::pair<std::string, std::size_t>>{
           {"scale_wedge30.yaml", 30}, {"scale_convoy100.yaml", 100}, {"scale_1000.yaml", 1000}}) {
    const ScenarioConfig c = LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/" + file);
    EXPECT_EQ(c.robots.size(), robots) << file;
  }
}

TEST(ScenarioConfig, ValidatesTwoBandCollarsBuiltInCode) {
  ScenarioConfig c = Load(Scenario());
  c.source = "code";
  c.robots[1].color = "";
  c.robots[1].collar_bands = {"blue", "blue"};
  EXPECT_THAT(ErrorOf([&] { ValidateScenarioConfig(c); }),
              HasSubstr("code: robots[1].collar_bands: expected two different colours"));
  c.robots[1].collar_bands = {"blue", "yellow"};
  EXPECT_NO_THROW(ValidateScenarioConfig(c));
  c.robots[1].color = "teal";
  EXPECT_THAT(ErrorOf([&] { ValidateScenarioConfig(c); }), HasSubstr("code: robots[1].collar_bands: expected either"));
}

TEST(ScenarioConfig, RejectsDuplicateColourNames) {
  EXPECT_THAT(ErrorOf([] { Load(Scenario({}, "colors:\n  - {name: red}\n  - {name: red}\n")); }),
              HasSubstr("s.yaml: colors[1].name: expected distinct colour names"));
}

TEST(ScenarioConfig, RejectsMoreThanEightColours) {
  std::string colors = "colors:\n";
  for (int i = 0; i < 9; ++i) colors += "  - {name: c" + std::to_string(i) + "}\n";
  EXPECT_THAT(ErrorOf([&] { Load(Scenario({}, colors)); }),
              HasSubstr("s.yaml: colors: expected at most 8 colours"));
}

TEST(ScenarioConfig, RejectsAFaultThatEndsBeforeItStarts) {
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({}, "faults:\n  - {type: restrain, robot: 2, start_s: 65, end_s: 60}\n"));
              }),
              HasSubstr("s.yaml: faults[0].end_s: expected end_s > start_s (65), got 60"));
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({}, "faults:\n  - {type: unplug, robot: 2, start_s: 1, end_s: 2}\n"));
              }),
              HasSubstr("faults[0].type: expected one of restrain|drop|delay|kill_link"));
}

TEST(ScenarioConfig, ChecksPolygonsAndStoresThemCounterClockwise) {
  const ScenarioConfig c = Load(Scenario(
      {}, "obstacles:\n  - {type: polygon, vertices_m: [0, 0, 0, 1, 1, 1, 1, 0]}\n"));
  ASSERT_EQ(c.obstacles.at(0).vertices.size(), 4u);
  EXPECT_DOUBLE_EQ(c.obstacles[0].vertices[0][0], 1.0);  // reversed from clockwise
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({}, "obstacles:\n  - {type: polygon, vertices_m: [0, 0, 2, 0, 1, 0.2, 2, 2, 0, 2]}\n"));
              }),
              HasSubstr("s.yaml: obstacles[0].vertices_m: expected a convex polygon"));
}

TEST(ScenarioConfig, RejectsALeaderReferenceTheTruckCannotDrive) {
  EXPECT_THAT(ErrorOf([] {
                Load(Scenario({{"leader", "leader:\n  segments:\n    - {type: circle, radius_m: 0.2, speed_mps: 0.3, duration_s: 5}\n"}}));
              }),
              HasSubstr("leader.segments[0].radius_m: expected at least the leader's minimum turning radius"));
}

TEST(ScenarioConfig, ValidatesConfigsBuiltInCode) {
  ScenarioConfig c = Load(Scenario());
  c.source = "code";
  c.switching.r1 = c.switching.r2;
  EXPECT_THAT(ErrorOf([&] { ValidateScenarioConfig(c); }), HasSubstr("code: switching.r1_m:"));
}


// objects[k].squeeze_n (controllers/grasp_pressure.h): read in newtons,
// 0 by default, only on a carried object.
TEST(ScenarioConfig, ReadsTheGraspSqueezeOfACarriedObject) {
  const auto with_object = [](const std::string& object) {
    return Scenario({}, "objects:\n  - {x_m: 2, y_m: 0, " + object + "}\n");
  };
  EXPECT_DOUBLE_EQ(0.0, Load(with_object("carried: true")).objects.at(0).squeeze);
  EXPECT_DOUBLE_EQ(0.5, Load(with_object("carried: true, squeeze_n: 0.5")).objects.at(0).squeeze);
  EXPECT_THAT(ErrorOf([&] { Load(with_object("squeeze_n: 0.5")); }),
              HasSubstr("s.yaml: objects[0].squeeze_n: a squeeze needs a carried object (carried: true)"));
  EXPECT_THAT(ErrorOf([&] { Load(with_object("carried: true, squeeze_n: -1")); }),
              HasSubstr("s.yaml: objects[0].squeeze_n:"));
}

}  // namespace
}  // namespace omniform::config
