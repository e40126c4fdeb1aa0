#include "omniform/formation/follower_mode_selector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::SwitchingParams Params() {
  config::SwitchingParams p;
  p.r1 = 1.5;
  p.r2 = 3.0;
  p.delta_safe = 0.8;
  p.delta_o = 0.5;
  p.hysteresis = 0.05;
  return p;
}

// R3 sees R1 at (l13, bearing b1) and R2 at (l23, bearing b2).
FollowerObservation SeesBoth(double l13, double l23, double b1 = 2.6, double b2 = -2.6) {
  FollowerObservation o;
  o.leaders = {{1, true, l13, b1}, {2, true, l23, b2}};
  return o;
}

const ControllerChoice kSsc{FollowerMode::kSeparationSeparation, 1, 2, 3};
const ControllerChoice kSb12{FollowerMode::kSeparationBearing, 1, 0, 2};

std::string Decide(double l13, double l23) {
  FollowerModeSelector selector(3, Params());
  return ToString(selector.Decide(SeesBoth(l13, l23), kSsc).choice);
}

TEST(FollowerModeSelector, ThirdRobotFollowsFig6) {
  // (l13 < l23) & (l23 > r1) & (l13 < r2) -> SB13C
  EXPECT_EQ("SB13C", Decide(1.0, 2.0));
  EXPECT_EQ("SB13C", Decide(2.0, 2.5));
  // (l13 > l23) & (l13 > r1) & (l23 < r2) -> SB23C
  EXPECT_EQ("SB23C", Decide(2.0, 1.0));
  EXPECT_EQ("SB23C", Decide(3.5, 2.9));
  // (l13 < r1) & (l23 < r1) -> S13S23C
  EXPECT_EQ("S13S23C", Decide(1.0, 1.2));
  // (l13 > r2) & (l23 > r2) -> AutonNavig
  EXPECT_EQ("AutonNavig", Decide(3.5, 4.0));
}

TEST(FollowerModeSelector, CollinearLeadersFallBackToSbc) {
  FollowerModeSelector selector(3, Params());
  // Both within r1 but seen 3° apart: SSC is not defined (Remark 2).
  const ModeDecision d = selector.Decide(SeesBoth(1.0, 1.4, 3.0, 3.0 - 3.0 * kPi / 180), kSsc);
  EXPECT_EQ("SB13C", ToString(d.choice));
  EXPECT_NE(std::string::npos, d.guard.find("collinear"));
  // Opening to 30° brings SSC back.
  EXPECT_EQ("S13S23C", ToString(selector.Decide(SeesBoth(1.0, 1.4, 2.8, 2.8 - 30 * kPi / 180), kSsc).choice));
}

TEST(FollowerModeSelector, TwoLeaderControllerWaitsWhileAFormationChangeMovesThePlaces) {
  FollowerModeSelector selector(3, Params());
  FollowerObservation moving = SeesBoth(1.2, 1.0);
  moving.places_moving = true;
  const ModeDecision d = selector.Decide(moving, kSsc);
  EXPECT_EQ("SB23C", ToString(d.choice));  // the nearer of H's leaders
  EXPECT_NE(std::string::npos, d.guard.find("places moving"));
  EXPECT_EQ("S13S23C", ToString(selector.Decide(SeesBoth(1.2, 1.0), kSsc).choice));  // once they are in place
}

TEST(FollowerModeSelector, SecondRobotFollowsFig7) {
  FollowerModeSelector selector(2, Params());
  FollowerObservation o;
  o.leaders = {{1, true, 1.0, kPi / 2}};  // R1 on R2's left
  // (δ > δ_safe) & (l12 < r2) -> SB12C
  o.obstacle = {true, 1.2, 0.0, false};
  EXPECT_EQ("SB12C", ToString(selector.Decide(o, kSb12).choice));
  // (δ < δ_safe) & (β1o < π) & (l12 < r2) -> SD12oC. l12 points from R1 to R2
  // (towards -y of R2), δ straight ahead (+x): β1o = π/2.
  o.obstacle = {true, 0.6, 0.0, false};
  EXPECT_NEAR(kPi / 2, ObstacleLeaderAngle(kPi / 2, 0.0), 1e-12);
  const ModeDecision sdoc = selector.Decide(o, kSb12);
  EXPECT_EQ("SD12oC", ToString(sdoc.choice));
  EXPECT_NE(std::string::npos, sdoc.guard.find("delta < delta_safe"));
  // Still inside δ_safe + hysteresis: stays.
  o.obstacle.distance = 0.83;
  EXPECT_EQ("SD12oC", ToString(selector.Decide(o, kSb12).choice));
  // Negotiated: back to SB12C.
  o.obstacle.distance = 0.9;
  EXPECT_EQ("SB12C", ToString(selector.Decide(o, kSb12).choice));
  // (l12 > r2) & (δ > δ_safe) -> AutonNavig
  o.leaders[0].separation = 3.5;
  EXPECT_EQ("AutonNavig", ToString(selector.Decide(o, kSb12).choice));
}

TEST(FollowerModeSelector, ObstacleOnTheOtherSideOfTheLeaderLineIsNotSdoc) {
  FollowerModeSelector selector(2, Params());
  FollowerObservation o;
  o.leaders = {{1, true, 1.0, kPi / 2}};
  o.obstacle = {true, 0.6, kPi, false};  // behind: β1o = 3π/2 > π
  EXPECT_EQ("SB12C", ToString(selector.Decide(o, kSb12).choice));
}

TEST(FollowerModeSelector, APersistingCollisionFlagProposesRecoveryOnceAndANewContactAgain) {
  FollowerModeSelector selector(2, Params());
  FollowerObservation o;
  o.leaders = {{1, true, 1.0, kPi / 2}};
  o.obstacle = {true, 0.9, 0.0, true};  // beyond δ_safe: SB12C once not recovering
  EXPECT_EQ("CollisionRecovery", ToString(selector.Decide(o, kSb12).choice));
  // The flag stays set (a stuck contact, or a detector that keeps seeing
  // one): no new proposal, the robot goes back to its leader.
  for (int k = 0; k < 100; ++k) EXPECT_EQ("SB12C", ToString(selector.Decide(o, kSb12).choice)) << k;
  // The flag clears, then rises: a new contact.
  o.obstacle.collision = false;
  selector.Decide(o, kSb12);
  o.obstacle.collision = true;
  EXPECT_EQ("CollisionRecovery", ToString(selector.Decide(o, kSb12).choice));
}

// The passage of configs/paper_passage.yaml (§VI-B.3, Figs. 18-19): walls
// 0.9 m apart (faces at ±0.45 m), R3 in the in-line convoy 1 m behind R2
// (SB23C, ψ23^d = π), the trucks 0.3 m wide. R3 "negotiates the obstacles
// while following the leader": no SD23oC for a wall beside its way to R2.
FollowerObservation ConvoyBehindR2(double leader_bearing, double obstacle_x, double obstacle_y) {
  FollowerObservation o;
  o.leaders = {{2, true, 1.0, leader_bearing, 1.0, kPi}};
  o.obstacle = {true, std::hypot(obstacle_x, obstacle_y), std::atan2(obstacle_y, obstacle_x), false};
  return o;
}

const ControllerChoice kSb23{FollowerMode::kSeparationBearing, 2, 0, 3};

TEST(FollowerModeSelector, ConvoyFollowerInAPassageKeepsFollowingItsLeader) {
  constexpr double kHalfWidth = 0.15;
  // Mouth: the right wall's corner 0.6 m ahead, 0.45 m to the right
  // (δ = 0.75 < δ_safe, β23o < π). Inside: the wall abreast. Exit: R3,
  // turning right after R2 (straight ahead), has the wall's end 0.55 m away
  // 80° to its right, beside its way to R2 by 0.54 m.
  const FollowerObservation mouth = ConvoyBehindR2(0.0, 0.6, -0.45);
  const FollowerObservation inside = ConvoyBehindR2(0.0, 0.0, -0.45);
  const FollowerObservation exit =
      ConvoyBehindR2(0.0, 0.55 * std::cos(-80.0 * kPi / 180), 0.55 * std::sin(-80.0 * kPi / 180));
  // Fig. 7 alone (no body width: the wake rule off) puts R3 into SD23oC at
  // each, and out and back in at the exit: the chattering of the passage.
  for (const FollowerObservation* o : {&mouth, &inside, &exit}) {
    FollowerModeSelector plain(3, Params());
    EXPECT_EQ("SD23oC", ToString(plain.Decide(*o, kSb23).choice));
  }
  FollowerModeSelector selector(3, Params(), kHalfWidth);
  for (int k = 0; k < 20; ++k) {
    for (const FollowerObservation* o : {&mouth, &inside, &exit}) {
      const ModeDecision d = selector.Decide(*o, kSb23);
      EXPECT_EQ("SB23C", ToString(d.choice)) << k;
      EXPECT_NE(std::string::npos, d.guard.find("beside the wake of R2")) << d.guard;
    }
  }
  EXPECT_TRUE(WakeClearsObstacle(1.0, kPi, 0.0, 0.45, -kPi / 2, kHalfWidth));
}

TEST(FollowerModeSelector, ConvoyFollowerStillAvoidsAnObstacleOnItsWayToTheLeader) {
  FollowerModeSelector selector(3, Params(), 0.15);
  // A box 0.6 m ahead, 0.1 m right of the line of sight to R2: in the wake.
  EXPECT_EQ("SD23oC", ToString(selector.Decide(ConvoyBehindR2(0.0, 0.6, -0.1), kSb23).choice));
  // Entered, it is left by δ_safe or by passing the obstacle, as before.
  EXPECT_EQ("SD23oC", ToString(selector.Decide(ConvoyBehindR2(0.0, 0.3, -0.45), kSb23).choice));
  EXPECT_EQ("SB23C", ToString(selector.Decide(ConvoyBehindR2(0.0, -0.6, -0.45), kSb23).choice));
}

TEST(FollowerModeSelector, WakeRuleLeavesAFollowerBesideItsLeaderToFig7) {
  // Triangle (Figs. 11-12): R3's desired place is 0.5 m off R1's axis, not in
  // its wake: a wall beside it is SD_oC's, as Fig. 7 has it.
  FollowerModeSelector selector(3, Params(), 0.15);
  FollowerObservation o;
  o.leaders = {{1, true, 1.0, 0.55, 1.0, -150.0 * kPi / 180}};  // R1 ahead-left
  o.obstacle = {true, 0.45, -kPi / 2, false};
  const ControllerChoice sb13{FollowerMode::kSeparationBearing, 1, 0, 3};
  EXPECT_EQ("SD13oC", ToString(selector.Decide(o, sb13).choice));
  EXPECT_FALSE(WakeClearsObstacle(1.0, -150.0 * kPi / 180, 0.55, 0.45, -kPi / 2, 0.15));
  EXPECT_FALSE(WakeClearsObstacle(std::nan(""), kPi, 0.0, 0.45, -kPi / 2, 0.15));
}

TEST(FollowerModeSelector, SdocEndsOnceTheObstacleIsBehind) {
  FollowerModeSelector selector(2, Params());
  FollowerObservation o;
  o.leaders = {{1, true, 1.0, kPi / 2}};  // R1 on the left
  o.obstacle = {true, 0.6, -0.3, false};  // ahead on the right, within δ_safe (0.8)
  EXPECT_EQ("SD12oC", ToString(selector.Decide(o, kSb12).choice));
  o.obstacle.direction = -1.9;  // abreast-behind (109°): still in the band, stays
  EXPECT_EQ("SD12oC", ToString(selector.Decide(o, kSb12).choice));
  o.obstacle.direction = -2.3;  // 132° off the heading: passed, though still within δ_safe
  EXPECT_EQ("SB12C", ToString(selector.Decide(o, kSb12).choice));
  // Not entered for an obstacle behind at all.
  FollowerModeSelector fresh(2, Params());
  o.obstacle.direction = -2.0;
  EXPECT_EQ("SB12C", ToString(fresh.Decide(o, kSb12).choice));
}

TEST(FollowerModeSelector, CollisionAndLostLeaders) {
  FollowerModeSelector selector(3, Params());
  FollowerObservation o = SeesBoth(1.0, 1.2);
  o.obstacle.collision = true;
  EXPECT_EQ("CollisionRecovery", ToString(selector.Decide(o, kSsc).choice));
  // R1 occluded: R3 follows R2 alone.
  FollowerObservation occluded = SeesBoth(1.0, 1.2);
  occluded.leaders[0].visible = false;
  EXPECT_EQ("SB23C", ToString(selector.Decide(occluded, kSsc).choice));
  // Nobody visible: autonomous navigation; a NaN range counts as not seen.
  FollowerObservation blind = SeesBoth(std::nan(""), 1.2);
  blind.leaders[1].visible = false;
  EXPECT_EQ("AutonNavig", ToString(selector.Decide(blind, kSsc).choice));
  // H's leader of an SBC robot lost, another leader in range: use it.
  FollowerModeSelector fourth(4, Params());
  FollowerObservation four;
  four.leaders = {{1, true, 2.0, 3.0}, {3, false, 1.0, 3.0}};
  EXPECT_EQ("SB14C", ToString(fourth.Decide(four, {FollowerMode::kSeparationBearing, 3, 0, 4}).choice));
}

// Rule 4's leaders in place (header comment): R3 sees R1 and R2 (bearings
// ±150°, 1 m apart as the shape has them); then R2 swings away from R1, the
// two drawing apart as when R2 is held back and R1 drives on.
// R3 leaves S13S23C once their distance is off the formation's by more than
// kLeaderPlaceTolerance plus the hysteresis, for SB23C (R2 the nearer,
// Fig. 6), and takes S13S23C back only once R2 is within it again. Without the
// formation's distance (pure feedback) the rule is off.
TEST(FollowerModeSelector, TwoLeaderControllerOnlyWhileTheLeadersAreInPlace) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.005);  // 5 mm on each range
  // R1 at 1 m, bearing 150°; R2 at `l23` (nearer), bearing −150° + `swing`: the
  // distance between them grows with the swing.
  const auto sees = [&](double l23, double swing) {
    FollowerObservation o = SeesBoth(1.0 + noise(rng), l23 + noise(rng), 5 * kPi / 6, -5 * kPi / 6 + swing);
    o.leaders_distance_desired = 1.0;
    return o;
  };
  const auto distance = [](double l23, double swing) {
    const double b1 = 5 * kPi / 6, b2 = -5 * kPi / 6 + swing;
    return std::hypot(std::cos(b1) - l23 * std::cos(b2), std::sin(b1) - l23 * std::sin(b2));
  };
  FollowerModeSelector selector(3, Params());
  EXPECT_EQ("S13S23C", ToString(selector.Decide(sees(0.95, 0.0), kSsc).choice));
  // R2 swings away from R1 round R3: SSC while the leaders are
  // within the tolerance + 5 cm of their 1 m, SB23C beyond.
  const double tolerance = FollowerModeSelector::kLeaderPlaceTolerance;
  constexpr double kSwing = 1.5;  // rad: the leaders end 1.68 m apart
  bool left = false;
  for (int k = 0; k <= 100; ++k) {
    const double swing = kSwing * k / 100.0, l23 = 0.95 - 0.2 * k / 100.0;
    const ModeDecision d = selector.Decide(sees(l23, swing), kSsc);
    const double off = std::abs(distance(l23, swing) - 1.0);
    if (off < tolerance) {
      EXPECT_EQ("S13S23C", ToString(d.choice)) << "off by " << off;
    }
    if (off > tolerance + 0.06) {
      left = true;
      EXPECT_EQ("SB23C", ToString(d.choice)) << "off by " << off;
      EXPECT_NE(std::string::npos, d.guard.find("R1 and R2 out of place")) << d.guard;
    }
  }
  EXPECT_TRUE(left) << "the swing never took the leaders out of place";
  // Back: SB23C until the leaders are within the tolerance, then S13S23C.
  for (int k = 100; k >= 0; --k) {
    const double swing = kSwing * k / 100.0, l23 = 0.95 - 0.2 * k / 100.0;
    const ModeDecision d = selector.Decide(sees(l23, swing), kSsc);
    const double off = std::abs(distance(l23, swing) - 1.0);
    if (off > tolerance + 0.01) {
      EXPECT_EQ("SB23C", ToString(d.choice)) << "off by " << off;
    }
    if (off < tolerance - 0.01) {
      EXPECT_EQ("S13S23C", ToString(d.choice)) << "off by " << off;
    }
  }
  // The same leaders far apart without the formation's distance: Fig. 6 alone.
  FollowerModeSelector plain(3, Params());
  EXPECT_EQ("S13S23C", ToString(plain.Decide(SeesBoth(1.0, 0.75, 5 * kPi / 6, -5 * kPi / 6 + 0.6), kSsc).choice));
}

TEST(FollowerModeSelector, NoiseAtABoundaryDoesNotChatter) {
  // l13 ramps slowly through r1 once while l23 stays inside; with noise of
  // 1 cm a plain threshold switches many times, the selector once per way.
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  FollowerModeSelector selector(3, Params());
  int selector_switches = 0, threshold_switches = 0;
  bool plain_inside = true;
  ControllerChoice last = selector.Decide(SeesBoth(1.3, 1.2), kSsc).choice;
  for (int k = 0; k <= 2000; ++k) {
    const double l13 = 1.3 + 0.4 * std::sin(kPi * k / 2000.0) + noise(rng);  // up to 1.7 and back
    const ControllerChoice now = selector.Decide(SeesBoth(l13, 1.2), kSsc).choice;
    selector_switches += now != last;
    last = now;
    const bool inside = l13 < Params().r1;
    threshold_switches += inside != plain_inside;
    plain_inside = inside;
  }
  EXPECT_EQ(2, selector_switches);  // SSC -> SB23C -> SSC
  EXPECT_GT(threshold_switches, 10);
}

}  // namespace
}  // namespace omniform::formation
