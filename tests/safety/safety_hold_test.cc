// When the barrier filter holds a robot for good (safety/safety_hold.h), on
// the car-like truck that lags its command: a point ahead at an angle the
// truck cannot steer away from stops it with a forward nominal forever
// (the deadlock), and the hold is named after 3/γ with that point's bearing,
// once, and again while it lasts; a robot the filter only slows, one that
// passes, or a nominal too slow to matter is never named.
#include "omniform/safety/safety_hold.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "omniform/controllers/car_like_model.h"
#include "safety/safety_test_util.h"
#include "omniform/safety/safety_filter.h"

namespace omniform::safety {
namespace {

using controllers::CarLikeTruck;
using testing::BodyPoint;
using controllers::Pose;
using controllers::VelocityCommand;

constexpr double kDt = 0.05;  // ΔT of the paper

SafetyFilterParams Params() {
  SafetyFilterParams params;
  params.min_distance = 0.6;
  params.obstacle_min_distance = 0.3;
  params.gamma = 1.0;
  params.offset = 0.1;
  return params;  // default TruckLimits: κ_max = tan 30° / 0.33 = 1.75 /m, τ 0.15 s
}

struct Named {
  double time = 0;
  double bearing = 0;
  double speed = 0;  // the truck's, when named
  Eigen::Vector2d seen;  // the point in the body frame then
};

struct HoldRun {
  std::vector<Named> named;
  Pose final_pose;
};

// The truck under the filter, a nominal command held, one obstacle point
// (the nearest boundary point of a post of radius 0.1 at `post`).
HoldRun DriveHeld(const VelocityCommand& nominal, const Eigen::Vector2d& post, const Pose& start, double seconds) {
  const SafetyFilter filter(Params());
  SafetyHold hold(SafetyHoldParamsFor(Params().gamma));
  CarLikeTruck truck(Params().limits, start);
  HoldRun run;
  for (int k = 0; k * kDt < seconds; ++k) {
    const double t = k * kDt;
    const Eigen::Vector2d centre = BodyPoint(truck.pose(), post);
    const Eigen::Vector2d nearest = centre - 0.1 * centre.normalized();
    const SafetyReport report =
        filter.Filter(nominal, {{nearest, Eigen::Vector2d::Zero(), PerceivedKind::kObstacle, 0}});
    const double bearing = hold.Update(t, report);
    if (std::isfinite(bearing)) run.named.push_back({t, bearing, truck.speed(), nearest});
    truck.Step(report.command, kDt);
  }
  run.final_pose = truck.pose();
  return run;
}

// The pose of the wedge's follower held in front of a post: heading −0.73
// rad, the post 0.47 m away at 0.76 rad to its left; its law asks for
// forwards and to the left, into the post.
const Pose kHeldPose{15.53, 3.49, -0.73};
const Eigen::Vector2d kPost{16.0, 3.5};

TEST(SafetyHold, ACarHeldAtAnAngleItCannotSteerAwayFromStandsAndIsNamed) {
  const HoldRun run = DriveHeld({0.3, 0.3}, kPost, kHeldPose, 12.0);
  // Standing: the forward cone's only safe command is a stop.
  EXPECT_LT(std::hypot(run.final_pose.x - kHeldPose.x, run.final_pose.y - kHeldPose.y), 0.05);
  ASSERT_GE(run.named.size(), 3u);
  // First after 3/γ = 3 s (the truck is stopped by then: the barrier's e^{−γt}
  // and the lag τ = 0.15 s), then every 3 s while the hold lasts.
  EXPECT_NEAR(run.named[0].time, 3.0, 0.3);
  EXPECT_NEAR(run.named[1].time - run.named[0].time, 3.0, kDt + 1e-9);
  EXPECT_NEAR(run.named[2].time - run.named[1].time, 3.0, kDt + 1e-9);
  for (const Named& named : run.named) {
    EXPECT_LT(std::abs(named.speed), 0.02);
    // The bearing of the post's nearest point, from the centre.
    EXPECT_NEAR(named.bearing, std::atan2(named.seen.y(), named.seen.x()), 1e-12);
    EXPECT_GT(named.bearing, 0.5);  // to the left, where it is
  }
}

TEST(SafetyHold, ARobotTheFilterOnlySlowsOrLetsPassIsNotNamed) {
  // Head-on towards a post 3 m ahead: it slows down to a stop over the run's
  // first ~7 s, and is named only once it stands, 3/γ after the hold starts.
  const HoldRun head_on = DriveHeld({0.3, 0.0}, {3.0, 0.0}, {0, 0, 0}, 20.0);
  ASSERT_FALSE(head_on.named.empty());
  EXPECT_LT(std::abs(head_on.named[0].speed), 0.02);
  EXPECT_NEAR(head_on.named[0].bearing, 0.0, 1e-9);
  // Beside a post 0.5 m to the left: passed, never held.
  EXPECT_TRUE(DriveHeld({0.3, 0.0}, {3.0, 0.5}, {0, 0, 0}, 20.0).named.empty());
  // A nominal slower than min_speed is not held back, whatever the filter does.
  EXPECT_TRUE(DriveHeld({0.04, 0.04}, kPost, kHeldPose, 12.0).named.empty());
}

TEST(SafetyHold, AFrameThatIsNotHeldStartsTheCountAgain) {
  SafetyHold hold(SafetyHoldParamsFor(1.0));
  SafetyReport held;
  held.outcome = SafetyOutcome::kFiltered;
  held.nominal = {0.3, 0.0};
  held.command = {0.01, 0.0};
  held.binding_bearing = 0.4;
  SafetyReport free = held;
  free.command = {0.2, 0.0};  // two thirds of the nominal: slowed, not held
  double t = 0;
  for (; t < 2.0; t += kDt) EXPECT_TRUE(std::isnan(hold.Update(t, held)));
  EXPECT_TRUE(hold.holding());
  EXPECT_TRUE(std::isnan(hold.Update(t, free)));
  EXPECT_FALSE(hold.holding());
  t += kDt;
  const double restart = t;
  for (; t < restart + 3.0 - 1e-9; t += kDt) EXPECT_TRUE(std::isnan(hold.Update(t, held)));
  EXPECT_DOUBLE_EQ(0.4, hold.Update(restart + 3.0, held));
  // A passed frame, a non-finite time, a held frame without a binding bearing: no name.
  SafetyReport passed = held;
  passed.outcome = SafetyOutcome::kPassed;
  EXPECT_TRUE(std::isnan(hold.Update(restart + 3.05, passed)));
  EXPECT_TRUE(std::isnan(hold.Update(std::numeric_limits<double>::quiet_NaN(), held)));
  SafetyReport unnamed = held;
  unnamed.binding_bearing = std::numeric_limits<double>::quiet_NaN();
  for (t = 20.0; t < 30.0; t += kDt) EXPECT_TRUE(std::isnan(hold.Update(t, unnamed)));
}

TEST(SafetyHold, TheFilterNamesTheNearestBindingPoint) {
  const SafetyFilter filter(Params());
  // Two teammates ahead, the nearer to the right; both bind a nominal straight on.
  const std::vector<PerceivedPoint> points = {
      {{0.9, 0.25}, Eigen::Vector2d::Zero(), PerceivedKind::kTeammate, 2},
      {{0.75, -0.2}, Eigen::Vector2d::Zero(), PerceivedKind::kTeammate, 3}};
  const SafetyReport report = filter.Filter({0.5, 0.0}, points);
  ASSERT_NE(report.outcome, SafetyOutcome::kPassed);
  EXPECT_NEAR(report.binding_bearing, std::atan2(-0.2, 0.75), 1e-12);
  // Passed: no binding point.
  EXPECT_TRUE(std::isnan(filter.Filter({0.0, 0.0}, {{{5.0, 0.0}, Eigen::Vector2d::Zero(), PerceivedKind::kTeammate, 2}}).binding_bearing));
}

TEST(SafetyHold, RejectsBadParamsByName) {
  SafetyHoldParams params;
  params.hold_after = 0;
  EXPECT_THROW(SafetyHold{params}, std::invalid_argument);
  params = {};
  params.speed_fraction = 1.0;
  EXPECT_THROW(SafetyHold{params}, std::invalid_argument);
  params = {};
  params.min_speed = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SafetyHold{params}, std::invalid_argument);
  EXPECT_THROW(SafetyHoldParamsFor(0.0), std::invalid_argument);
  EXPECT_DOUBLE_EQ(1.5, SafetyHoldParamsFor(2.0).hold_after);
}

}  // namespace
}  // namespace omniform::safety
