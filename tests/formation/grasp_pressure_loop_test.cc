// The grasp of distributed manipulation (§VI-B.4, Fig. 21) in the loop's
// real conditions: configs/paper_box.yaml's team and box in the Box2D world
// (car-like trucks with their 0.15 s speed lag, the box's floor friction and
// the trucks' contacts with it, Box2D's 1 cm skins), R1 on g(t), R2 on
// SB12C and R3 on the dilation bearings (eqs. 15–16) through FollowerControl,
// on the truth's (ρ, β, θi − θj) with the rendered vision's noise (DESIGN.md
// "Geometric sensing": σβ = 0.035° + 0.011°/m, σρ = 0.0041 ρ²) and 17.5 % of
// the frames lost (the last view held). A leader's velocity is its pace, its
// command through GraspPace, as the leader observer measures it from the
// leader's commands (use_leader_commands).
//
// With the shape alone the force on R1 is about zero (controllers/
// grasp_pressure.h): the box leaves R1's bumper and comes back. With the
// config's squeeze every truck stays in contact, and R1 keeps g(t)'s pace.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/grasp_pressure.h"
#include "omniform/formation/follower_control.h"
#include "omniform/sim/sim_world.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::ScenarioConfig PaperBox() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_box.yaml");
}

struct GraspRun {
  double line_contact_all = 0.0;  ///< fraction of the control periods of 5–15 s (g(t)'s first line,
                                  ///< after settling) with all three trucks on the box
  double line_contact_r1 = 0.0;   ///< the same for R1 alone
  double contact_all = 0.0;       ///< the fraction over 5 s to the end (the arc's start included)
  double leader_speed = 0.0;      ///< [m/s] R1's mean true speed on the line
  double path_speed = 0.0;        ///< [m/s] g(t)'s there
};

// `duration` s of the config's g(t) (its first line is 15 s, then the arc);
// `leader_holds_back` false: R1 drives g(t) as it is, the followers squeeze.
GraspRun RunGrasp(const config::ScenarioConfig& scenario, double duration, unsigned seed,
                  bool leader_holds_back = true) {
  sim::SimWorld world(scenario);
  const FormationShape grasp = FormationShape::FromConfig(*scenario.Formation("grasp"), scenario.gains.d);
  FollowerControl two(2, scenario, grasp), three(3, scenario, grasp);
  const controllers::LeaderReference g =
      controllers::LeaderReferenceFromConfig(scenario.leader, controllers::PoseFromConfig(scenario.Robot(1).start));
  double offset[4] = {0.0};
  for (int r = 1; r <= 3; ++r) offset[r] = controllers::GraspSpeedOffsetFromConfig(scenario, r);

  std::mt19937 random(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double kBearingSigma0 = 0.035 * kPi / 180, kBearingSigma1 = 0.011 * kPi / 180;
  const double kRangeSigma2 = 0.0041, kFrameLoss = 0.175;
  controllers::VelocityCommand command[4];
  const auto view = [&](int leader, int follower) {
    const sim::TruckState l = world.Truck(leader), f = world.Truck(follower);
    LeaderView v;
    v.leader = leader;
    v.usable = true;
    const double range = std::hypot(l.pose.x - f.pose.x, l.pose.y - f.pose.y);
    v.range = range + kRangeSigma2 * range * range * unit(random);
    v.bearing = std::remainder(std::atan2(l.pose.y - f.pose.y, l.pose.x - f.pose.x) - f.pose.theta +
                                   (kBearingSigma0 + kBearingSigma1 * range) * unit(random),
                               2 * kPi);
    v.relative_heading = std::remainder(l.pose.theta - f.pose.theta, 2 * kPi);
    const controllers::VelocityCommand pace =
        controllers::GraspPace(command[leader], leader == 1 && !leader_holds_back ? 0.0 : offset[leader]);
    v.v = pace.v;
    v.omega = pace.omega;
    v.velocity_valid = true;
    return v;
  };

  const double dt = scenario.run.control_period;
  FollowerInputs in2, in3;
  int after_settle = 0, all = 0, line = 0, line_all = 0, line_r1 = 0;
  double speed = 0.0, path = 0.0;
  for (int k = 0; k * dt < duration; ++k) {
    const double t = k * dt;
    if (k == 0 || uniform(random) >= kFrameLoss) in2 = {t, {view(1, 2)}, {}};
    if (k == 0 || uniform(random) >= kFrameLoss) in3 = {t, {view(1, 3), view(2, 3)}, {}};
    in2.time_s = in3.time_s = t;
    const controllers::VelocityCommand reference = g.At(t).velocity;
    command[1] = controllers::WithGraspPressure(reference, leader_holds_back ? offset[1] : 0.0);
    command[2] = two.Step(in2).command;
    command[3] = three.Step(in3).command;
    for (int r = 1; r <= 3; ++r) world.SetCommand(r, command[r]);
    world.Step(dt);
    if (t < 5.0) continue;
    const std::vector<int>& touching = world.Object(0).contact_robots;
    ++after_settle;
    all += touching.size() == 3 ? 1 : 0;
    if (t < 15.0) {
      ++line;
      line_all += touching.size() == 3 ? 1 : 0;
      line_r1 += !touching.empty() && touching.front() == 1 ? 1 : 0;
      speed += world.Truck(1).speed;
      path += reference.v;
    }
  }
  GraspRun run;
  run.line_contact_all = static_cast<double>(line_all) / line;
  run.line_contact_r1 = static_cast<double>(line_r1) / line;
  run.contact_all = static_cast<double>(all) / after_settle;
  run.leader_speed = speed / line;
  run.path_speed = path / line;
  return run;
}

TEST(GraspPressureLoop, TheConfigSqueezesTheBox) {
  const config::ScenarioConfig scenario = PaperBox();
  ASSERT_EQ(1u, scenario.objects.size());
  EXPECT_GT(scenario.objects[0].squeeze, 0.0);
  // R1 holds the box behind it, R2 and R3 push it.
  EXPECT_LT(controllers::GraspSpeedOffsetFromConfig(scenario, 1), 0.0);
  EXPECT_GT(controllers::GraspSpeedOffsetFromConfig(scenario, 2), 0.0);
  EXPECT_GT(controllers::GraspSpeedOffsetFromConfig(scenario, 3), 0.0);
}

TEST(GraspPressureLoop, WithTheSqueezeEveryTruckStaysOnTheBoxAndR1KeepsThePace) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const GraspRun run = RunGrasp(PaperBox(), 20.0, seed);
    // On g(t)'s line, where the shape alone leaves R1 about 0 N: the target
    // of docs/RESULTS.md, contact with all three ≥ 95 % of the time.
    EXPECT_GE(run.line_contact_all, 0.95) << "seed " << seed;
    // Into the arc too: the followers' places swing outwards as R1 turns
    // (a kink in their paths a car-like truck rounds off), which costs
    // about half a second of contact at the turn's start.
    EXPECT_GE(run.contact_all, 0.90) << "seed " << seed;
    // Held back by what the squeeze pushes it: g(t)'s pace within 3 %
    // (pushed faster, its open-loop arc, ω = κ v, would turn too far).
    EXPECT_NEAR(run.path_speed, run.leader_speed, 0.03 * run.path_speed) << "seed " << seed;
  }
}

TEST(GraspPressureLoop, SqueezedWithoutHoldingBackR1IsPushedOffThePace) {
  for (unsigned seed : {1u, 2u}) {
    const GraspRun run = RunGrasp(PaperBox(), 15.0, seed, /*leader_holds_back=*/false);
    // The followers still press by their offsets and feed forward its command:
    // R1 is pushed about 5 % faster than g(t) (held back: within 3 %, above).
    EXPECT_GT(run.leader_speed, 1.04 * run.path_speed) << "seed " << seed;
  }
}

TEST(GraspPressureLoop, WithoutTheSqueezeR1LosesTheBox) {
  // The shape alone: the laws' steady error carries the box's friction and
  // leaves R1 about 0 N (grasp_pressure.h), so its contact comes and goes.
  config::ScenarioConfig scenario = PaperBox();
  scenario.objects[0].squeeze = 0.0;
  for (unsigned seed : {1u, 2u, 3u}) EXPECT_LT(RunGrasp(scenario, 15.0, seed).line_contact_r1, 0.9) << "seed " << seed;
}

}  // namespace
}  // namespace omniform::formation
