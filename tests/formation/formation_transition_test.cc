// The desired values during a change of formation (formation_transition.h):
// the smooth place transition starts where the follower was measured, ends
// at the new shape's place, moves the place along the straight segment in
// the leader's frame, and its rates are the derivatives of its values; the
// polar ramp (transition_s 0) is the reference FollowerControl always had.
#include "omniform/formation/formation_transition.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniform/controllers/controller_types.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

// scale_convoy100's switch for R_k (d = 0.1): P_k at (−0.9, 0.45 + 0.45) in
// R_(k−1)'s frame in the lattice, (−0.9, 0) in the in-line convoy.
const SeparationBearing kLattice{std::hypot(0.9, 0.9), 3 * kPi / 4};
const SeparationBearing kInLine{0.9, kPi};

Eigen::Vector2d Place(const SeparationBearing& z) {
  return z.separation * Eigen::Vector2d(std::cos(z.bearing), std::sin(z.bearing));
}

TEST(FormationTransition, QuinticStepIsSmoothAtBothEnds) {
  double rate = -1.0;
  EXPECT_EQ(0.0, QuinticStep(0.0, &rate));
  EXPECT_EQ(0.0, rate);
  EXPECT_EQ(1.0, QuinticStep(1.0, &rate));
  EXPECT_EQ(0.0, rate);
  EXPECT_DOUBLE_EQ(0.5, QuinticStep(0.5, &rate));
  EXPECT_DOUBLE_EQ(1.875, rate);  // the peak, 15/8
  EXPECT_EQ(1.0, QuinticStep(2.0, nullptr));
  EXPECT_EQ(0.0, QuinticStep(-1.0, nullptr));
  for (double tau = 0.05; tau < 1.0; tau += 0.1) {
    const double h = 1e-6;
    EXPECT_NEAR((QuinticStep(tau + h, nullptr) - QuinticStep(tau - h, nullptr)) / (2 * h),
                (QuinticStep(tau, &rate), rate), 1e-8);
  }
}

TEST(FormationTransition, StartsAtTheMeasuredPlaceAndEndsAtTheShapes) {
  const double duration = 5.0;
  const TransitionReference start = SmoothPlaceTransition(kLattice, kInLine, 0.0, duration);
  EXPECT_FALSE(start.done);
  EXPECT_NEAR(kLattice.separation, start.desired.separation, 1e-12);
  EXPECT_NEAR(0.0, controllers::WrapAngle(kLattice.bearing - start.desired.bearing), 1e-12);
  EXPECT_NEAR(0.0, start.separation_rate, 1e-12);  // no step in the law's feed-forward either
  EXPECT_NEAR(0.0, start.bearing_rate, 1e-12);
  for (double after : {duration, duration + 0.05, 100.0}) {
    const TransitionReference end = SmoothPlaceTransition(kLattice, kInLine, after, duration);
    EXPECT_TRUE(end.done);
    EXPECT_EQ(kInLine.separation, end.desired.separation);
    EXPECT_EQ(kInLine.bearing, end.desired.bearing);
    EXPECT_EQ(0.0, end.separation_rate);
    EXPECT_EQ(0.0, end.bearing_rate);
  }
}

TEST(FormationTransition, TheConvoysPlaceMovesSidewaysOnly) {
  // The same step along the line in both shapes: x stays −0.9 m, y falls
  // monotonically from 0.9 to 0 (the polar path goes 0.1 m farther back).
  double previous_y = 1e9, polar_x = 0.0;
  for (double t = 0.0; t <= 5.0; t += 0.05) {
    const Eigen::Vector2d p = Place(SmoothPlaceTransition(kLattice, kInLine, t, 5.0).desired);
    EXPECT_NEAR(-0.9, p.x(), 1e-12) << t;
    EXPECT_LE(p.y(), previous_y + 1e-12) << t;
    previous_y = p.y();
    polar_x = std::min(polar_x, Place(PolarRamp(kLattice, kInLine, t, kPolarRampSpeed).desired).x());
  }
  EXPECT_LT(polar_x, -0.99);
}

TEST(FormationTransition, RatesAreTheDerivativesOfTheValues) {
  const SeparationBearing cases[][2] = {{kLattice, kInLine},
                                        {kInLine, kLattice},
                                        {{1.3, -2.0}, {0.6, 2.5}},    // across ψ = ±π
                                        {{1.0, kPi / 2}, {1.0, -kPi / 2}}};  // through the leader: polar
  for (const auto& [from, to] : cases) {
    for (double t = 0.1; t < 4.0; t += 0.3) {
      const double h = 1e-5, duration = 4.0;
      const TransitionReference now = SmoothPlaceTransition(from, to, t, duration);
      const TransitionReference plus = SmoothPlaceTransition(from, to, t + h, duration);
      const TransitionReference minus = SmoothPlaceTransition(from, to, t - h, duration);
      EXPECT_NEAR((plus.desired.separation - minus.desired.separation) / (2 * h), now.separation_rate, 1e-7);
      EXPECT_NEAR(controllers::WrapAngle(plus.desired.bearing - minus.desired.bearing) / (2 * h), now.bearing_rate,
                  1e-7);
    }
  }
}

TEST(FormationTransition, ASegmentThroughTheLeaderGoesRoundIt) {
  // From the leader's left to its right: the straight segment passes its centre.
  const SeparationBearing left{1.0, kPi / 2}, right{1.0, -kPi / 2};
  for (double t = 0.0; t <= 4.0; t += 0.1) {
    const TransitionReference z = SmoothPlaceTransition(left, right, t, 4.0);
    EXPECT_NEAR(1.0, z.desired.separation, 1e-12) << t;
  }
}

TEST(FormationTransition, ZeroDurationIsAStep) {
  const TransitionReference z = SmoothPlaceTransition(kLattice, kInLine, 0.0, 0.0);
  EXPECT_TRUE(z.done);
  EXPECT_EQ(kInLine.separation, z.desired.separation);
  EXPECT_EQ(kInLine.bearing, z.desired.bearing);
}

TEST(FormationTransition, ThePolarRampAdvancesAtItsSpeedWithoutRates) {
  const double dl = kInLine.separation - kLattice.separation;
  const double dpsi = controllers::WrapAngle(kInLine.bearing - kLattice.bearing);
  const double length = std::hypot(dl, 0.5 * (kLattice.separation + kInLine.separation) * dpsi);
  const TransitionReference half = PolarRamp(kLattice, kInLine, 0.5 * length / kPolarRampSpeed, kPolarRampSpeed);
  EXPECT_FALSE(half.done);
  EXPECT_NEAR(kLattice.separation + 0.5 * dl, half.desired.separation, 1e-12);
  EXPECT_NEAR(kLattice.bearing + 0.5 * dpsi, half.desired.bearing, 1e-12);
  EXPECT_EQ(0.0, half.separation_rate);
  EXPECT_EQ(0.0, half.bearing_rate);
  EXPECT_TRUE(PolarRamp(kLattice, kInLine, length / kPolarRampSpeed, kPolarRampSpeed).done);
}

}  // namespace
}  // namespace omniform::formation
