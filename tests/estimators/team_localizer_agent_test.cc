// TeamLocalizerAgent (§V-B agent) over memq://: every robot's synthetic
// detections from exact planar geometry in, team_pose_t out. Wiring: poses
// in R1's frame, tick/utime carried, one solve per tick whatever the arrival
// order; a missing robot is waited for, then its old input is used until it
// is stale, then it is not visible; geometry and occlusion switch the
// published mode; malformed, foreign and degenerate input does not stop it.
#include "omniform/estimators/team_localizer_agent.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "estimators/agent_test_util.h"

namespace omniform::estimators {
namespace {

using omniform_msgs::detection_t;
using omniform_msgs::detections_t;
using omniform_msgs::team_pose_t;
using testing::Collector;
using testing::Detection;
using testing::Frame;
using testing::Pose;
using testing::PublishClock;
using testing::RangeBearingOf;

// Copies of the generated constants (lcm-gen's static members have no
// out-of-class definition, so gtest may not bind references to them).
constexpr int8_t kTriangulation = team_pose_t::MODE_TRIANGULATION;
constexpr int8_t kPairwise = team_pose_t::MODE_PAIRWISE;

constexpr int64_t kPeriodUs = 50000;
using Team = std::vector<Pose>;

struct LocalizerRun {
  agents::Bus bus{"memq://"};
  agents::SimulatedClock clock;
  std::unique_ptr<Collector<team_pose_t>> poses;
  std::unique_ptr<TeamLocalizerAgent> agent;

  explicit LocalizerRun(const TeamLocalizerAgentParams& params = {}) {
    bus.DriveClock(&clock);
    poses = std::make_unique<Collector<team_pose_t>>(bus, messages::kTeamPoseChannel);
    agent = std::make_unique<TeamLocalizerAgent>(bus, clock, params);
    bus.Start();
    agent->Start();
  }
  ~LocalizerRun() {
    agent->Stop();
    bus.Stop();
  }
  void Publish(const detections_t& frame) {
    bus.Publish(messages::RobotChannel(frame.robot, messages::kDetections), frame);
  }
  // Waits for the TEAM.POSE of `tick` and returns it.
  team_pose_t PoseOf(int64_t tick) {
    const bool arrived = poses->WaitUntil([tick](const std::vector<team_pose_t>& all) {
      return !all.empty() && all.back().tick == tick;
    });
    EXPECT_TRUE(arrived) << "no TEAM.POSE for tick " << tick;
    return arrived ? poses->Messages().back() : team_pose_t{};
  }
};

// What robot `observer` (1-based) sees of the team, exact, except the
// teammates in `hidden`.
detections_t See(const Team& team, int observer, int64_t tick, int64_t utime, const std::set<int>& hidden = {}) {
  std::vector<detection_t> seen;
  for (int b = 1; b <= static_cast<int>(team.size()); ++b) {
    if (b == observer || hidden.count(b) != 0) continue;
    double range = 0, bearing = 0;
    RangeBearingOf(team[static_cast<size_t>(observer - 1)], team[static_cast<size_t>(b - 1)], &range, &bearing);
    seen.push_back(Detection(b, range, bearing, 0.02 * range, 0.01));
  }
  return Frame(observer, tick, utime, seen);
}

// Largest deviation of the published poses from the truth in R1's frame.
double PoseError(const team_pose_t& pose, const Team& team) {
  if (pose.poses.size() != team.size()) return std::numeric_limits<double>::infinity();
  double worst = 0;
  const Pose& one = team[0];
  const double c = std::cos(one.theta), s = std::sin(one.theta);
  for (size_t b = 0; b < team.size(); ++b) {
    const omniform_msgs::robot_pose_t& p = pose.poses[b];
    if (!p.valid) return std::numeric_limits<double>::infinity();
    const double dx = team[b].x - one.x, dy = team[b].y - one.y;
    worst = std::max(worst, std::abs(p.x - (c * dx + s * dy)));
    worst = std::max(worst, std::abs(p.y - (-s * dx + c * dy)));
    worst = std::max(worst, std::abs(WrapAngle(p.theta - (team[b].theta - one.theta))));
  }
  return worst;
}

double MinInteriorAngle(const Team& t) {
  double smallest = kPi;
  for (size_t v = 0; v < 3; ++v) {
    const Pose &a = t[v], &b = t[(v + 1) % 3], &c = t[(v + 2) % 3];
    const double bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
    smallest = std::min(smallest, std::abs(std::atan2(bx * cy - by * cx, bx * cx + by * cy)));
  }
  return smallest;
}

Team RandomTeam(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (;;) {
    Team team;
    for (int r = 0; r < 3; ++r) team.push_back({1.5 * uniform(rng), 1.5 * uniform(rng), kPi * uniform(rng)});
    // Well above the 13° at which triangulation is re-enabled; sides ≥ 0.3 m.
    if (MinInteriorAngle(team) > 25 * kPi / 180 && std::hypot(team[0].x - team[1].x, team[0].y - team[1].y) > 0.3 &&
        std::hypot(team[0].x - team[2].x, team[0].y - team[2].y) > 0.3 &&
        std::hypot(team[1].x - team[2].x, team[1].y - team[2].y) > 0.3) {
      return team;
    }
  }
}

const Team kStaticTeam = {{0.0, 0.0, 0.3}, {-1.0, 0.6, -0.2}, {-0.9, -0.7, 0.5}};

void ExpectAllVisibleBut(const team_pose_t& pose, const std::set<std::pair<int, int>>& hidden) {
  ASSERT_EQ(pose.visible.size(), static_cast<size_t>(pose.num_robots));
  for (int a = 0; a < pose.num_robots; ++a) {
    for (int b = 0; b < pose.num_robots; ++b) {
      const bool expected = a != b && hidden.count({a, b}) == 0;
      EXPECT_EQ(pose.visible[static_cast<size_t>(a)][static_cast<size_t>(b)] != 0, expected)
          << "visible[" << a << "][" << b << "]";
    }
  }
}

TEST(TeamLocalizerAgent, SolvesEachCompleteTickInRobotOnesFrame) {
  LocalizerRun run;
  std::mt19937 rng(17);
  const std::array<std::array<int, 3>, 3> orders = {{{1, 2, 3}, {3, 1, 2}, {2, 3, 1}}};
  double worst = 0;
  for (int64_t tick = 1; tick <= 100; ++tick) {
    const Team team = RandomTeam(rng);  // a new team every tick: a mix-up of ticks cannot pass
    const int64_t utime = tick * kPeriodUs;
    PublishClock(run.bus, utime, tick);
    for (int robot : orders[static_cast<size_t>(tick % 3)]) {
      // Each robot's frame a few µs apart, as if grabbed at slightly different times.
      run.Publish(See(team, robot, tick, utime + robot));
    }
    const team_pose_t pose = run.PoseOf(tick);
    ASSERT_EQ(pose.num_robots, 3);
    EXPECT_EQ(pose.utime, utime + 3) << "the latest utime among the tick's detections";
    EXPECT_EQ(pose.mode, kTriangulation);
    EXPECT_GT(pose.scale, 0);
    ExpectAllVisibleBut(pose, {});
    for (int b = 0; b < 3; ++b) EXPECT_EQ(pose.poses[static_cast<size_t>(b)].robot, b + 1);
    worst = std::max(worst, PoseError(pose, team));
  }
  std::printf("agent triangulation, noise-free: worst pose error %.2e\n", worst);
  EXPECT_LT(worst, 1e-9);  // the bound for noise-free directions
  // The stats are counted just before the last TEAM.POSE goes out.
  ASSERT_TRUE(testing::WaitFor([&] { return run.agent->stats().published == 100u; }));
  const TeamLocalizerAgent::Stats stats = run.agent->stats();
  EXPECT_EQ(stats.solved_complete, 100u);
  EXPECT_EQ(stats.solved_partial, 0u);
  EXPECT_EQ(stats.published, 100u);
  EXPECT_EQ(run.poses->Count(), 100u) << "exactly one TEAM.POSE per tick";
}

TEST(TeamLocalizerAgent, WaitsForAMissingRobotThenTreatsItsOldInputAsStale) {
  TeamLocalizerAgentParams params;
  LocalizerRun run(params);
  const Team& team = kStaticTeam;  // static: R3's old frames stay exact until stale
  int64_t tick = 1;
  for (; tick <= 3; ++tick) {
    PublishClock(run.bus, tick * kPeriodUs, tick);
    for (int robot = 1; robot <= 3; ++robot) run.Publish(See(team, robot, tick, tick * kPeriodUs));
    run.PoseOf(tick);
  }
  const int64_t last_r3_utime = (tick - 1) * kPeriodUs;
  const int64_t wait_us = static_cast<int64_t>(std::llround(params.wait * 1e6));
  const int64_t stale_us = static_cast<int64_t>(std::llround(params.stale_input_age * 1e6));
  bool saw_fresh = false, saw_stale = false;
  for (; tick <= 12; ++tick) {  // R3's vision has stopped
    const int64_t utime = tick * kPeriodUs;
    PublishClock(run.bus, utime, tick);
    const uint64_t frames = run.agent->stats().frames;
    run.Publish(See(team, 1, tick, utime));
    run.Publish(See(team, 2, tick, utime));
    // The wait counts from the first frame's arrival: let both arrive, then
    // let the wait pass in simulated time.
    ASSERT_TRUE(testing::WaitFor([&] { return run.agent->stats().frames == frames + 2; }));
    PublishClock(run.bus, utime + wait_us, tick);
    const team_pose_t pose = run.PoseOf(tick);
    EXPECT_EQ(pose.utime, utime);
    if (utime - last_r3_utime <= stale_us) {
      saw_fresh = true;
      ExpectAllVisibleBut(pose, {});
      EXPECT_EQ(pose.mode, kTriangulation);
      EXPECT_LT(PoseError(pose, team), 1e-9);
    } else {
      saw_stale = true;
      ExpectAllVisibleBut(pose, {{2, 0}, {2, 1}});  // R3's row: not visible
      EXPECT_EQ(pose.mode, kPairwise);
      EXPECT_TRUE(pose.poses[1].valid);
      EXPECT_FALSE(pose.poses[2].valid) << "pair-wise needs R3's bearings too";
      const Team pair = {team[0], team[1]};
      team_pose_t first_two = pose;
      first_two.poses.resize(2);
      EXPECT_LT(PoseError(first_two, pair), 1e-9);
    }
  }
  EXPECT_TRUE(saw_fresh);
  EXPECT_TRUE(saw_stale);
  const TeamLocalizerAgent::Stats stats = run.agent->stats();
  EXPECT_EQ(stats.solved_partial, 9u);  // ticks 4 … 12
  EXPECT_GT(stats.stale_rows, 0u);

  // A later tick's detection flushes an incomplete tick at once (no wait).
  PublishClock(run.bus, tick * kPeriodUs, tick);
  run.Publish(See(team, 1, tick, tick * kPeriodUs));
  run.Publish(See(team, 2, tick + 1, (tick + 1) * kPeriodUs));
  EXPECT_EQ(run.PoseOf(tick).tick, tick);
  // R3 comes back: the rest of the next tick arrives before its wait passes,
  // and the tick is solved complete.
  ++tick;
  run.Publish(See(team, 1, tick, tick * kPeriodUs));
  run.Publish(See(team, 3, tick, tick * kPeriodUs));
  const team_pose_t back = run.PoseOf(tick);
  EXPECT_EQ(back.utime, tick * kPeriodUs);
  ExpectAllVisibleBut(back, {});
  EXPECT_EQ(back.mode, kPairwise) << "a line of sight back for 1 frame: dwell not yet over";
}

TEST(TeamLocalizerAgent, NearCollinearAndOccludedTeamsArePublishedAsPairwise) {
  TeamLocalizerAgentParams params;
  LocalizerRun run(params);
  int64_t tick = 0;
  auto solve = [&](const Team& team, const std::set<std::pair<int, int>>& occluded) {
    ++tick;
    PublishClock(run.bus, tick * kPeriodUs, tick);
    for (int robot = 1; robot <= 3; ++robot) {
      std::set<int> hidden;
      for (const auto& [a, b] : occluded) {
        if (a == robot - 1) hidden.insert(b + 1);
      }
      run.Publish(See(team, robot, tick, tick * kPeriodUs, hidden));
    }
    const team_pose_t pose = run.PoseOf(tick);
    ExpectAllVisibleBut(pose, occluded);
    EXPECT_LT(PoseError(pose, team), 1e-9) << "tick " << tick << ": the switch must not show in the poses";
    return pose.mode;
  };
  EXPECT_EQ(solve(kStaticTeam, {}), kTriangulation);
  // R3 nearly on the line R1–R2 (smallest interior angle about 3°).
  Team squeezed = kStaticTeam;
  squeezed[2] = {-2.0, 1.05, 0.5};
  ASSERT_LT(MinInteriorAngle(squeezed), 10 * kPi / 180);
  EXPECT_EQ(solve(squeezed, {}), kPairwise);
  EXPECT_EQ(solve(kStaticTeam, {}), kTriangulation);
  // R1 and R3 lose sight of each other: pair-wise chain R1 → R2 → R3.
  const std::set<std::pair<int, int>> occluded = {{0, 2}, {2, 0}};
  EXPECT_EQ(solve(kStaticTeam, occluded), kPairwise);
  // Seen again: back to triangulation after visibility_dwell frames.
  for (int frame = 1; frame <= params.localizer.visibility_dwell; ++frame) {
    EXPECT_EQ(solve(kStaticTeam, {}), frame < params.localizer.visibility_dwell ? kPairwise
                                                                                : kTriangulation)
        << "frame " << frame << " after the occlusion";
  }
}

TEST(TeamLocalizerAgent, SurvivesMalformedForeignAndDegenerateInput) {
  LocalizerRun run;
  const Team& team = kStaticTeam;
  PublishClock(run.bus, kPeriodUs, 1);
  // Wire-level garbage, dropped by the Bus.
  std::vector<uint8_t> bytes = testing::Encode(See(team, 2, 1, kPeriodUs));
  run.bus.PublishRaw("R2.DETECTIONS", bytes.data(), bytes.size() - 5);
  run.bus.PublishRaw("R3.DETECTIONS", bytes.data(), 4);
  // R2's frame on R3's channel.
  run.bus.Publish("R3.DETECTIONS", See(team, 2, 1, kPeriodUs));
  ASSERT_TRUE(testing::WaitFor([&] {
    return run.bus.decode_counters().Get("R2.DETECTIONS").rejected() == 1 &&
           run.bus.decode_counters().Get("R3.DETECTIONS").rejected() == 1 &&
           run.agent->stats().foreign_messages == 1;
  }));
  // Decodable garbage: an unknown teammate, the observer itself, a NaN
  // bearing, a zero range, coincident robots (R3 on top of R2).
  const double nan = std::numeric_limits<double>::quiet_NaN();
  detections_t one = See(team, 1, 1, kPeriodUs);
  one.detections.push_back(Detection(9, 1.0, 0.0, 0.02, 0.01));
  one.detections.push_back(Detection(1, 1.0, 0.0, 0.02, 0.01));
  one.num_detections = static_cast<int16_t>(one.detections.size());
  detections_t two = See(team, 2, 1, kPeriodUs);
  two.detections[0].bearing = nan;
  detections_t three = See(team, 3, 1, kPeriodUs);
  three.detections[1].range = 0;
  run.Publish(one);
  run.Publish(two);
  run.Publish(three);
  const team_pose_t garbage = run.PoseOf(1);
  for (const auto& p : garbage.poses) {
    EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta) && std::isfinite(p.sigma_xy));
  }
  EXPECT_TRUE(std::isfinite(garbage.scale));
  EXPECT_FALSE(garbage.visible[1][0]) << "a NaN bearing is not a line of sight";
  EXPECT_EQ(run.agent->stats().ignored_detections, 2u);
  Team coincident = team;
  coincident[2] = {team[1].x, team[1].y, 1.0};
  PublishClock(run.bus, 2 * kPeriodUs, 2);
  for (int robot = 1; robot <= 3; ++robot) run.Publish(See(coincident, robot, 2, 2 * kPeriodUs));
  const team_pose_t degenerate = run.PoseOf(2);
  for (const auto& p : degenerate.poses) EXPECT_TRUE(std::isfinite(p.x) && std::isfinite(p.y));
  // The agent goes on: a clean tick is solved exactly.
  PublishClock(run.bus, 3 * kPeriodUs, 3);
  for (int robot = 1; robot <= 3; ++robot) run.Publish(See(team, robot, 3, 3 * kPeriodUs));
  const team_pose_t clean = run.PoseOf(3);
  EXPECT_LT(PoseError(clean, team), 1e-9);
  // A frame vision judged corrupt: nothing is taken from it, though it lists
  // detections (of a team elsewhere); it is no occlusion either: R2's last
  // accepted frame (tick 3) stands in, and the team is solved exactly.
  PublishClock(run.bus, 4 * kPeriodUs, 4);
  Team elsewhere = team;
  elsewhere[1] = {team[1].x + 0.4, team[1].y - 0.3, team[1].theta + 0.5};
  detections_t rejected = See(elsewhere, 2, 4, 4 * kPeriodUs);
  rejected.frame_rejected = true;
  run.Publish(See(team, 1, 4, 4 * kPeriodUs));
  run.Publish(rejected);
  run.Publish(See(team, 3, 4, 4 * kPeriodUs));
  const team_pose_t through_corruption = run.PoseOf(4);
  ExpectAllVisibleBut(through_corruption, {});
  EXPECT_LT(PoseError(through_corruption, team), 1e-9);
  // Once R2's last accepted frame is older than the stale age, a rejected
  // frame leaves its row empty.
  const int64_t late = 4 + 1 + static_cast<int64_t>(TeamLocalizerAgentParams{}.stale_input_age * 1e6 / kPeriodUs);
  PublishClock(run.bus, late * kPeriodUs, late);
  rejected = See(team, 2, late, late * kPeriodUs);
  rejected.frame_rejected = true;
  run.Publish(See(team, 1, late, late * kPeriodUs));
  run.Publish(rejected);
  run.Publish(See(team, 3, late, late * kPeriodUs));
  ExpectAllVisibleBut(run.PoseOf(late), {{1, 0}, {1, 2}});
  EXPECT_EQ(run.agent->handler_errors(), 0u);
}

TEST(TeamLocalizerAgentParams, BadParametersThrowNamingTheField) {
  TeamLocalizerAgentParams params;
  params.num_robots = 1;
  try {
    params.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TeamLocalizerAgentParams.num_robots"), std::string::npos) << e.what();
  }
  params = {};
  params.wait = 0;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params = {};
  params.localizer.min_interior_angle = 2.0;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::estimators
