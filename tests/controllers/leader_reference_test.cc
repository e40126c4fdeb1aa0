// Leader references g(t): each segment's geometry, continuity at the joins,
// the velocity (v, ω) agreeing with the pose's derivative, and the config adapter.
#include "omniform/controllers/leader_reference.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "controllers/controller_test_util.h"
#include "omniform/config/leader_config.h"
#include "omniform/controllers/config_adapters.h"

namespace omniform::controllers {
namespace {

using testing::kPi;

SegmentSpec Line(double length, double speed = 0.3) {
  SegmentSpec s;
  s.kind = SegmentKind::kLine;
  s.length = length;
  s.speed = speed;
  return s;
}
SegmentSpec Arc(double radius, double angle, double speed = 0.3) {
  SegmentSpec s;
  s.kind = SegmentKind::kArc;
  s.radius = radius;
  s.angle = angle;
  s.speed = speed;
  return s;
}
SegmentSpec Circle(double radius, double duration, bool clockwise, double speed = 0.3) {
  SegmentSpec s;
  s.kind = SegmentKind::kCircle;
  s.radius = radius;
  s.duration = duration;
  s.clockwise = clockwise;
  s.speed = speed;
  return s;
}
SegmentSpec Sinusoid(double amplitude, double wavelength, double length, double speed = 0.3) {
  SegmentSpec s;
  s.kind = SegmentKind::kSinusoid;
  s.amplitude = amplitude;
  s.wavelength = wavelength;
  s.length = length;
  s.speed = speed;
  return s;
}

TEST(PathSegment, LineIsStraightWithZeroTurnRate) {
  const PathSegment line(Line(2.0, 0.4), {1.0, 2.0, 0.5});
  EXPECT_NEAR(line.duration(), 5.0, 1e-12);
  EXPECT_NEAR(line.end_pose().x, 1.0 + 2.0 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(line.end_pose().y, 2.0 + 2.0 * std::sin(0.5), 1e-12);
  EXPECT_EQ(line.end_pose().theta, 0.5);
  for (double t = 0; t <= 5.0; t += 0.5) EXPECT_EQ(line.Sample(t).velocity.omega, 0.0);
}

TEST(PathSegment, ArcTurnsByItsAngle) {
  for (double angle : {kPi / 3, -kPi / 2, 3.0 * kPi}) {
    const double radius = 1.2;
    const PathSegment arc(Arc(radius, angle), {0, 0, 0.2});
    EXPECT_NEAR(arc.end_pose().theta - 0.2, angle, 1e-12);
    EXPECT_NEAR(arc.duration(), std::abs(angle) * radius / 0.3, 1e-12);
    // The chord of an arc of turn α: 2 R |sin(α/2)|.
    EXPECT_NEAR(std::hypot(arc.end_pose().x, arc.end_pose().y), 2 * radius * std::abs(std::sin(angle / 2)), 1e-12);
    // Every point at distance R from the centre (left of the start for α > 0).
    const double side = angle > 0 ? 1.0 : -1.0;
    const double cx = -side * radius * std::sin(0.2), cy = side * radius * std::cos(0.2);
    for (double t = 0; t < arc.duration(); t += 0.37) {
      const Pose p = arc.Sample(t).pose;
      EXPECT_NEAR(std::hypot(p.x - cx, p.y - cy), radius, 1e-12);
    }
  }
}

TEST(PathSegment, CircleClosesAfterOneLap) {
  const double radius = 1.05, speed = 0.4;  // paper §VI-B.2
  const double lap = 2 * kPi * radius / speed;
  for (bool clockwise : {false, true}) {
    const PathSegment circle(Circle(radius, 2 * lap, clockwise, speed), {0.5, -0.5, 1.0});
    const Pose after_lap = circle.Sample(lap).pose;
    EXPECT_NEAR(after_lap.x, 0.5, 1e-12);
    EXPECT_NEAR(after_lap.y, -0.5, 1e-12);
    EXPECT_NEAR(WrapAngle(after_lap.theta - 1.0), 0.0, 1e-12);
    EXPECT_NEAR(after_lap.theta - 1.0, clockwise ? -2 * kPi : 2 * kPi, 1e-12);
    EXPECT_NEAR(circle.Sample(1.0).velocity.omega, (clockwise ? -1 : 1) * speed / radius, 1e-15);
    const Pose half = circle.Sample(lap / 2).pose;
    EXPECT_NEAR(std::hypot(half.x - 0.5, half.y + 0.5), 2 * radius, 1e-12);  // the diameter
  }
}

TEST(PathSegment, SinusoidFollowsItsAxisAtConstantPathSpeed) {
  const double a = 0.5, wavelength = 6.0, length = 12.0;  // configs/paper_switching.yaml
  const Pose start{1.0, 1.0, 0.4};
  const PathSegment sinusoid(Sinusoid(a, wavelength, length), start);
  const double axis = 0.4 - std::atan(a * 2 * kPi / wavelength);
  // Ends on the axis at `length` (two whole wavelengths), leaving with the entering heading.
  EXPECT_NEAR(sinusoid.end_pose().x, 1.0 + length * std::cos(axis), 1e-12);
  EXPECT_NEAR(sinusoid.end_pose().y, 1.0 + length * std::sin(axis), 1e-12);
  EXPECT_NEAR(sinusoid.end_pose().theta, 0.4, 1e-12);
  double max_lateral = 0;
  const double h = 1e-5;
  for (double t = h; t < sinusoid.duration() - h; t += 0.173) {
    const ReferenceSample s = sinusoid.Sample(t);
    const Pose before = sinusoid.Sample(t - h).pose, after = sinusoid.Sample(t + h).pose;
    const double dx = (after.x - before.x) / (2 * h), dy = (after.y - before.y) / (2 * h);
    // The pose's derivative is (v cos θ, v sin θ, ω) with v the segment's speed.
    EXPECT_NEAR(std::hypot(dx, dy), 0.3, 1e-7);
    EXPECT_NEAR(std::atan2(dy, dx), WrapAngle(s.pose.theta), 1e-7);
    EXPECT_NEAR((after.theta - before.theta) / (2 * h), s.velocity.omega, 1e-6);
    EXPECT_EQ(s.velocity.v, 0.3);
    max_lateral = std::max(max_lateral, std::abs(-(s.pose.x - 1.0) * std::sin(axis) + (s.pose.y - 1.0) * std::cos(axis)));
  }
  EXPECT_NEAR(max_lateral, a, 1e-3);  // sampled every 5 cm of path: within 1 mm of the crest
  EXPECT_LE(max_lateral, a + 1e-12);
}

// A list of every kind: pose and heading continuous at each join; (v, ω)
// consistent with the pose everywhere; held after the end.
TEST(LeaderReference, ContinuousAtEveryJoinAndHoldsTheLastPose) {
  const LeaderReference reference({Line(1.0), Arc(1.0, kPi / 2), Sinusoid(0.3, 2.0, 3.0), Circle(0.8, 5.0, true),
                                   Line(0.5, 0.5), Arc(0.7, -kPi / 4, 0.2)},
                                  {0, 0, 0});
  ASSERT_EQ(reference.join_times().size(), 7u);
  const double eps = 1e-9;
  for (size_t j = 1; j + 1 < reference.join_times().size(); ++j) {
    const double t = reference.join_times()[j];
    const Pose before = reference.At(t - eps).pose, after = reference.At(t + eps).pose;
    // Moving at ≤ 0.5 m/s for 2 ns: any jump larger than ~1e-9 is a discontinuity.
    EXPECT_NEAR(before.x, after.x, 1e-8) << "join " << j;
    EXPECT_NEAR(before.y, after.y, 1e-8) << "join " << j;
    EXPECT_NEAR(before.theta, after.theta, 1e-8) << "join " << j;
    EXPECT_EQ(reference.SegmentIndexAt(t + eps), j);
    EXPECT_EQ(reference.SegmentIndexAt(t - eps), j - 1);
  }
  const ReferenceSample end = reference.At(reference.Duration() + 10.0);
  EXPECT_EQ(end.velocity.v, 0.0);
  EXPECT_EQ(end.velocity.omega, 0.0);
  EXPECT_NEAR(end.pose.x, reference.segments().back().end_pose().x, 0.0);
  const ReferenceSample before_start = reference.At(-1.0);
  EXPECT_EQ(before_start.pose.x, 0.0);
  EXPECT_EQ(before_start.velocity.v, 0.0);
}

TEST(LeaderReference, BadSegmentsThrowNamingTheSegment) {
  EXPECT_THAT([] { LeaderReference({Line(1.0), Arc(0.0, 1.0)}, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  ::testing::HasSubstr("leader segment 1: arc: radius must be > 0, got 0")));
  EXPECT_THAT([] { LeaderReference({}, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("at least one segment")));
  EXPECT_THAT([] { LeaderReference({Sinusoid(0.2, -1.0, 2.0)}, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("sinusoid: wavelength")));
}

TEST(ConfigAdapters, LeaderReferenceFromTheLeaderConfig) {
  config::LeaderConfig leader;
  config::SegmentConfig sinusoid;
  sinusoid.type = config::SegmentType::kSinusoid;
  sinusoid.amplitude = 0.5;
  sinusoid.wavelength = 6.0;
  sinusoid.length = 12.0;
  config::SegmentConfig line;
  line.type = config::SegmentType::kLine;
  line.length = 2.0;
  leader.segments = {sinusoid, line};
  const LeaderReference reference = LeaderReferenceFromConfig(leader, {0, 0, 0});
  EXPECT_EQ(reference.segments().size(), 2u);
  EXPECT_EQ(reference.segments()[0].spec().kind, SegmentKind::kSinusoid);
  EXPECT_NEAR(reference.At(reference.Duration()).pose.theta, 0.0, 1e-12);
  leader.mode = config::LeaderMode::kExplorer;
  EXPECT_THAT([&] { LeaderReferenceFromConfig(leader, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("explorer")));
}

}  // namespace
}  // namespace omniform::controllers
