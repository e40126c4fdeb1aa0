// The change of formation of a chain of followers, in closed loop: the
// staggered two-lane lattice of scale_convoy100 (R_k 1 m behind R_(k−1),
// lanes ±0.45 m; R2 SB12C, every other R_k S_(k−2)k S_(k−1)k C, eqs. 20–21)
// switches to the in-line convoy (each R_k SB_(k−1)kC, eqs. 2–3, at the same
// step along the line), with the convoy's gains (k1 = k2 = 0.3, v_i fed
// forward, not ω_i). The trucks lag their command (car_like_model.h, τ =
// 0.15 s); each follower sees its leaders with the estimators' noise and
// takes their velocity from their commands of the tick before (the leader
// observer with use_leader_commands and compensate_truck_lag: for identical
// trucks, the leader's command). On the polar ramp (formations.transition_s
// 0) every link is asked to fall back round its leader at the same time, and
// fed forward, each link's braking adds to those ahead of it: the chain
// brakes together and followers stall beside their leaders. With the smooth
// place transition (formation_transition.h) every place moves sideways in
// its leader's frame: nobody brakes, every follower reaches its place.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/formation/follower_control.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeed = 0.3;   // [m/s] R1, as in scale_convoy100
constexpr int kRobots = 10;      // R1 and nine followers
constexpr double kSwitchAt = 10.0;  // [s] to the in-line convoy
constexpr double kBackAt = 35.0;    // [s] back to the lattice
constexpr double kRunFor = 60.0;    // [s]
constexpr double kTransition = 7.0; // [s] formations.transition_s, about scale_convoy100's

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

double Lane(int k) { return k == 1 ? 0.0 : (k % 2 == 0 ? 0.45 : -0.45); }

config::ScenarioConfig ConvoyScenario(double transition_s) {
  std::ostringstream yaml;
  yaml << "%YAML:1.0\nrobots:\n";
  for (int k = 1; k <= kRobots; ++k) {
    yaml << "  - {id: " << k << ", color: red, start: {x_m: " << -(k - 1) << ", y_m: " << Lane(k) << "}}\n";
  }
  yaml << "sensing: {mode: geometric}\n"
       << "formations:\n  initial: lattice\n  on_obstacle: in_line\n  transition_s: " << transition_s
       << "\n  shapes:\n    - name: lattice\n      shape:\n";
  for (int k = 1; k <= kRobots; ++k) yaml << "        - {robot: " << k << ", x_m: " << -(k - 1) << ", y_m: " << Lane(k) << "}\n";
  yaml << "      edges:\n        - {from: 1, to: 2, controller: SBC}\n";
  for (int k = 3; k <= kRobots; ++k) {
    yaml << "        - {from: " << k - 2 << ", to: " << k << ", controller: SSC}\n"
         << "        - {from: " << k - 1 << ", to: " << k << ", controller: SSC}\n";
  }
  yaml << "    - name: in_line\n      shape:\n";
  for (int k = 1; k <= kRobots; ++k) yaml << "        - {robot: " << k << ", x_m: " << -(k - 1) << ", y_m: 0}\n";
  yaml << "      edges:\n";
  for (int k = 2; k <= kRobots; ++k) yaml << "        - {from: " << k - 1 << ", to: " << k << ", controller: SBC}\n";
  yaml << "switching: {r1_m: 2.3, r2_m: 3.0}\n"
       << "gains: {k1: 0.3, k2: 0.3, feed_forward_turn_rate: false}\n"
       << "leader:\n  segments:\n    - {type: line, length_m: 100, speed_mps: 0.3}\n";
  return config::LoadScenarioConfigFromString(yaml.str(), "convoy_switch.yaml");
}

struct PhaseOutcome {
  double slowest = 1e9;         // [m/s] the lowest truck speed of any follower in the phase
  int slowest_robot = 0;
  int reversed = 0;             // followers that drove backwards (v < −0.02 m/s) in it
  double worst_separation = 0;  // [m] |l − l^d| at its end, over the edges of the formation in force
  double worst_bearing = 0;     // [rad] |ψ − ψ^d| at its end, over its SBC edges
  double worst_lateral = 0;     // [m] a follower's centre off its lane (the shape's y) at its end
};

struct SwitchOutcome {
  PhaseOutcome in_line;  // from the switch to the in-line convoy to the switch back
  PhaseOutcome lattice;  // from the switch back to the end
};

// R1 drives along y = 0 facing +x: the shape's y are the world's.
void MeasureShape(const std::vector<controllers::CarLikeTruck>& trucks, const FormationShape& shape, double d,
                  PhaseOutcome* outcome) {
  for (const EdgeTarget& edge : shape.targets()) {
    const auto state = controllers::SeparationBearingFromPoses(trucks[static_cast<size_t>(edge.from - 1)].pose(),
                                                               trucks[static_cast<size_t>(edge.to - 1)].pose(), d);
    outcome->worst_separation = std::max(outcome->worst_separation, std::abs(state.separation - edge.desired.separation));
    if (edge.controller == config::EdgeController::kSeparationBearing) {
      outcome->worst_bearing = std::max(outcome->worst_bearing, std::abs(Wrap(state.bearing - edge.desired.bearing)));
    }
  }
  for (int j = 2; j <= kRobots; ++j) {
    outcome->worst_lateral = std::max(outcome->worst_lateral,
                                      std::abs(trucks[static_cast<size_t>(j - 1)].pose().y - shape.ShapeVector(j).y()));
  }
}

SwitchOutcome RunSwitches(double transition_s, uint64_t seed) {
  const config::ScenarioConfig scenario = ConvoyScenario(transition_s);
  const double d = scenario.gains.d, dt = scenario.run.control_period;
  const FormationShape lattice = FormationShape::FromConfig(*scenario.Formation("lattice"), d);
  const FormationShape in_line = FormationShape::FromConfig(*scenario.Formation("in_line"), d);
  std::vector<controllers::CarLikeTruck> trucks;
  std::vector<FollowerControl> followers;
  for (int k = 1; k <= kRobots; ++k) {
    trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(k).truck),
                        controllers::Pose{-(k - 1.0), Lane(k), 0.0}, kSpeed);
    if (k >= 2) followers.emplace_back(k, scenario, lattice);
  }
  std::vector<controllers::VelocityCommand> last(kRobots, {kSpeed, 0.0});  // each robot's command, last tick
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  // R_j's estimate of R_i: the truth with the geometric sensor's and the
  // EKF's noise (range 1 %, bearing 0.5°, relative heading 1.5°), the
  // leader's velocity from its last command (1 %).
  const auto view_of = [&](int i, int j) {
    const controllers::Pose& l = trucks[static_cast<size_t>(i - 1)].pose();
    const controllers::Pose& f = trucks[static_cast<size_t>(j - 1)].pose();
    LeaderView view;
    view.leader = i;
    view.usable = true;
    view.range = std::hypot(l.x - f.x, l.y - f.y) * (1.0 + 0.01 * normal(rng));
    view.bearing = Wrap(std::atan2(l.y - f.y, l.x - f.x) - f.theta + 0.5 * kPi / 180 * normal(rng));
    view.relative_heading = Wrap(l.theta - f.theta + 1.5 * kPi / 180 * normal(rng));
    view.v = last[static_cast<size_t>(i - 1)].v * (1.0 + 0.01 * normal(rng));
    view.omega = last[static_cast<size_t>(i - 1)].omega;
    view.velocity_valid = true;
    return view;
  };
  SwitchOutcome outcome;
  std::vector<bool> reversed(kRobots + 1, false);
  for (int tick = 0; tick * dt < kRunFor; ++tick) {
    const double t = tick * dt;
    if (tick == static_cast<int>(kSwitchAt / dt)) {
      for (FollowerControl& follower : followers) follower.SetFormation(in_line);
    }
    if (tick == static_cast<int>(kBackAt / dt)) {
      MeasureShape(trucks, in_line, d, &outcome.in_line);
      std::fill(reversed.begin(), reversed.end(), false);
      for (FollowerControl& follower : followers) follower.SetFormation(lattice);
    }
    std::vector<controllers::VelocityCommand> commands(kRobots, {kSpeed, 0.0});
    for (FollowerControl& follower : followers) {
      const int j = follower.robot();
      FollowerInputs inputs;
      inputs.time_s = t;
      inputs.leaders.push_back(view_of(j - 1, j));
      if (j >= 3) inputs.leaders.push_back(view_of(j - 2, j));
      commands[static_cast<size_t>(j - 1)] = follower.Step(inputs).command;
    }
    for (int k = 0; k < kRobots; ++k) {
      for (int sub = 0; sub < 5; ++sub) trucks[static_cast<size_t>(k)].Step(commands[static_cast<size_t>(k)], dt / 5);
    }
    last = commands;
    if (t < kSwitchAt) continue;
    PhaseOutcome& phase = t < kBackAt ? outcome.in_line : outcome.lattice;
    for (int j = 2; j <= kRobots; ++j) {
      const double v = trucks[static_cast<size_t>(j - 1)].speed();
      if (v < phase.slowest) phase.slowest = v, phase.slowest_robot = j;
      if (v < -0.02 && !reversed[static_cast<size_t>(j)]) reversed[static_cast<size_t>(j)] = true, ++phase.reversed;
    }
  }
  MeasureShape(trucks, lattice, d, &outcome.lattice);
  return outcome;
}

TEST(ConvoySwitchLoop, OnThePolarRampTheChainBrakesTogether) {
  // The old reference: each link slows about 0.06 m/s below its leader, and
  // the falls add up down nine links (R10 at −0.16 to −0.18 m/s).
  for (uint64_t seed : {1u, 2u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const PhaseOutcome polar = RunSwitches(0.0, seed).in_line;
    EXPECT_LT(polar.slowest, 0.0) << "R" << polar.slowest_robot;
    EXPECT_GE(polar.reversed, 3);
  }
}

// Sideways only, both ways: every truck keeps 70 % of R1's speed. The
// estimates' noise alone, with no switch, takes R10 down to 0.27-0.28 m/s;
// with the switch it reached 0.25-0.26 (with the segment in R_(k−1)'s own
// turning frame instead of the halfway frame, T 5-10 s: 0.03-0.11, the falls
// adding up as on the ramp). Leaving the in-line convoy on S S C as soon as
// the triangles were no longer thin, the followers weaved and reversed
// (scale_convoy100, 502031: R22 between −0.36 and 0.95 m/s). 18 s after
// each switch every follower is within 5 % of l^d (0.9 m; 1.27 m and 1.9 m
// in the lattice), 5°, and 5 cm of its lane.
void ExpectSmooth(const PhaseOutcome& phase) {
  EXPECT_GT(phase.slowest, 0.7 * kSpeed) << "R" << phase.slowest_robot;
  EXPECT_EQ(0, phase.reversed);
  EXPECT_LT(phase.worst_separation, 0.045);
  EXPECT_LT(phase.worst_bearing, 5 * kPi / 180);
  EXPECT_LT(phase.worst_lateral, 0.05);
}

TEST(ConvoySwitchLoop, WithTheSmoothPlaceTransitionNoFollowerBrakesAndAllReachTheirPlaces) {
  for (uint64_t seed : {11u, 12u, 13u, 14u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const SwitchOutcome smooth = RunSwitches(kTransition, seed);
    {
      SCOPED_TRACE("lattice to in-line");
      ExpectSmooth(smooth.in_line);
    }
    {
      SCOPED_TRACE("in-line to lattice");
      ExpectSmooth(smooth.lattice);
    }
    RecordProperty("slowest_seed_" + std::to_string(seed),
                   std::to_string(std::min(smooth.in_line.slowest, smooth.lattice.slowest)));
  }
}

}  // namespace
}  // namespace omniform::formation
