// The barrier filter (safety/safety_filter.h) on the car-like truck
// (controllers/car_like_model.h, which lags): head-on it stops short of the
// minimum distance; passing beside, far away or driving away from a point
// behind it does not brake; noisy perceived ranges keep it near the boundary;
// bad input has its defined fallback; and on random problems the answer is
// the brute-force minimizer over the truck's (v, ω) set.
#include "omniform/safety/safety_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "omniform/controllers/car_like_model.h"
#include "safety/safety_test_util.h"

namespace omniform::safety {
namespace {

using controllers::CarLikeTruck;
using testing::BodyPoint;
using controllers::Pose;
using controllers::VelocityCommand;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.05;  // ΔT of the paper

SafetyFilterParams Params() {
  SafetyFilterParams params;
  params.min_distance = 0.6;
  params.obstacle_min_distance = 0.4;
  params.gamma = 1.0;
  params.offset = 0.1;
  return params;  // default TruckLimits: v_max 1 m/s, τ 0.15 s, κ_max = tan 30° / 0.33
}

Eigen::Vector2d OffsetPoint(const Pose& pose, double d) {
  return {pose.x + d * std::cos(pose.theta), pose.y + d * std::sin(pose.theta)};
}

PerceivedPoint Teammate(const Eigen::Vector2d& body) { return {body, Eigen::Vector2d::Zero(), PerceivedKind::kTeammate, 2}; }

struct DriveLog {
  double min_distance = std::numeric_limits<double>::infinity();  // ||p − q|| over the run, truth
  int interventions = 0;
  int infeasible = 0;
  Pose final_pose;
  double final_distance = 0;
};

// Drives the truck with a constant nominal command for `seconds`, the filter
// between, perceiving the static world point `teammate` (with range noise).
DriveLog Drive(const SafetyFilter& filter, const VelocityCommand& nominal, const Eigen::Vector2d& teammate,
               double seconds, double range_sigma = 0.0, uint64_t seed = 1) {
  CarLikeTruck truck(filter.params().limits, {0, 0, 0});
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  DriveLog log;
  for (int k = 0; k < static_cast<int>(seconds / kDt); ++k) {
    Eigen::Vector2d seen = BodyPoint(truck.pose(), teammate);
    if (range_sigma > 0) {
      const double range = std::max(0.0, seen.norm() + range_sigma * noise(rng));
      const double bearing = std::atan2(seen.y(), seen.x()) + 0.01 * noise(rng);
      seen = range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    }
    const SafetyReport report = filter.Filter(nominal, {Teammate(seen)});
    EXPECT_LE(std::abs(report.command.v), filter.params().limits.max_speed + 1e-12);
    EXPECT_LE(std::abs(report.command.omega),
              std::abs(report.command.v) * filter.params().limits.MaxCurvature() + 1e-12);
    log.interventions += report.intervened ? 1 : 0;
    log.infeasible += report.infeasible ? 1 : 0;
    // The truck integrates the held command finely (exact within a step);
    // sample the distance a few times a period.
    for (int sub = 0; sub < 5; ++sub) {
      truck.Step(report.command, kDt / 5);
      log.min_distance =
          std::min(log.min_distance, (OffsetPoint(truck.pose(), filter.params().offset) - teammate).norm());
    }
  }
  log.final_pose = truck.pose();
  log.final_distance = (OffsetPoint(truck.pose(), filter.params().offset) - teammate).norm();
  return log;
}

TEST(SafetyFilter, HeadOnStopsShortOfTheMinimumDistance) {
  const SafetyFilter filter(Params());
  // A teammate standing 3 m ahead; the law asks for 0.5 m/s straight on.
  const DriveLog log = Drive(filter, {0.5, 0.0}, {3.0, 0.0}, 20.0);
  EXPECT_GE(log.min_distance, 0.6 - 1e-3);   // the lagging truck does not cross D_s (γ τ < 1/4)
  EXPECT_LE(log.final_distance, 0.6 + 0.02);  // and it did close in: stopped short, not far off
  EXPECT_NEAR(log.final_pose.y, 0.0, 1e-9);
  EXPECT_GT(log.interventions, 50);
  EXPECT_EQ(log.infeasible, 0);
  RecordProperty("min_distance_m", std::to_string(log.min_distance));
  RecordProperty("final_distance_m", std::to_string(log.final_distance));
}

TEST(SafetyFilter, HeadOnAtTopSpeedWithAStifferGammaStillHolds) {
  SafetyFilterParams params = Params();
  params.gamma = 1.6;  // just under 1 / (4 τ) = 1.67
  const SafetyFilter filter(params);
  const DriveLog log = Drive(filter, {1.0, 0.0}, {4.0, 0.0}, 15.0);
  EXPECT_GE(log.min_distance, 0.6 - 5e-3);
  EXPECT_LE(log.final_distance, 0.65);
  RecordProperty("min_distance_m", std::to_string(log.min_distance));
}

TEST(SafetyFilter, PassingBesideIsNotBraked) {
  const SafetyFilter filter(Params());
  // A teammate 0.9 m to the side of a straight path: P passes at 0.9 > D_s.
  const DriveLog log = Drive(filter, {0.5, 0.0}, {3.0, 0.9}, 12.0);
  EXPECT_EQ(log.interventions, 0);
  EXPECT_NEAR(log.final_pose.x, 12.0 * 0.5, 0.2);  // the truck's start-up lag only
  EXPECT_NEAR(log.min_distance, 0.9, 1e-3);
}

TEST(SafetyFilter, FarPointsDoNotIntervene) {
  const SafetyFilter filter(Params());
  for (const Eigen::Vector2d& far : {Eigen::Vector2d(5, 0), Eigen::Vector2d(-5, 0), Eigen::Vector2d(3, 3)}) {
    for (const VelocityCommand nominal : {VelocityCommand{1.0, 0.0}, VelocityCommand{-1.0, 0.0},
                                          VelocityCommand{0.5, 0.8}}) {
      const SafetyReport report = filter.Filter(nominal, {Teammate(far)});
      EXPECT_FALSE(report.intervened);
      EXPECT_EQ(report.outcome, SafetyOutcome::kPassed);
      EXPECT_EQ(report.constraints, 0) << "a row that cannot bind at top speed is pruned";
      EXPECT_EQ(report.command.v, nominal.v);
      EXPECT_EQ(report.command.omega, nominal.omega);
    }
  }
}

TEST(SafetyFilter, PointsBehindDoNotBlockDrivingAway) {
  const SafetyFilter filter(Params());
  // Behind, outside D_s, on it, and already inside it: driving forwards
  // increases ||p − q|| fast enough for each.
  for (double x : {-1.0, -0.5, -0.45, -0.3}) {
    const SafetyReport report = filter.Filter({0.5, 0.0}, {Teammate({x, 0.0})});
    EXPECT_FALSE(report.intervened) << "x = " << x;
    EXPECT_EQ(report.command.v, 0.5);
  }
  // A nominal reversing towards it is braked, not turned into a forward run.
  const SafetyReport reversing = filter.Filter({-0.5, 0.0}, {Teammate({-0.6, 0.0})});
  EXPECT_TRUE(reversing.intervened);
  EXPECT_LE(reversing.command.v, 0.0);
  EXPECT_GT(reversing.command.v, -0.5);
}

TEST(SafetyFilter, NoisyPerceivedRangesKeepNearTheBoundary) {
  const SafetyFilter filter(Params());
  double worst = std::numeric_limits<double>::infinity();
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    // 3 cm of range noise (one σ), 0.01 rad of bearing noise: the trucks'
    // collar ranges at 1–3 m.
    const DriveLog log = Drive(filter, {0.5, 0.0}, {3.0, 0.0}, 20.0, 0.03, seed);
    EXPECT_GE(log.min_distance, 0.6 - 0.1) << "seed " << seed;  // about 3 σ
    EXPECT_LE(log.final_distance, 0.6 + 0.1) << "seed " << seed;
    worst = std::min(worst, log.min_distance);
  }
  RecordProperty("worst_min_distance_m", std::to_string(worst));
}

TEST(SafetyFilter, SteersRoundAPointAheadAsTheCarCan) {
  // Ahead and a little left; the law turns right slightly. The answer turns
  // (keeps speed where it can) within the curvature limit.
  const SafetyFilter filter(Params());
  const SafetyReport report = filter.Filter({0.5, 0.0}, {Teammate({0.9, 0.3})});
  EXPECT_TRUE(report.intervened);
  EXPECT_EQ(report.outcome, SafetyOutcome::kFiltered);
  EXPECT_GT(report.command.v, 0.0);
  EXPECT_LE(std::abs(report.command.omega), report.command.v * filter.params().limits.MaxCurvature() + 1e-12);
  EXPECT_GE(report.active_constraints, 1);
}

TEST(SafetyFilter, InsideTwoPointsRecoversOrStops) {
  const SafetyFilter filter(Params());
  // P inside D_s of a teammate ahead and one behind: moving away from one
  // approaches the other, so the barrier rows cannot all hold; the points
  // inside are relaxed to "do not approach", which leaves a stop.
  const SafetyReport report = filter.Filter({0.5, 0.0}, {Teammate({0.5, 0.0}), Teammate({-0.3, 0.0})});
  EXPECT_TRUE(report.infeasible);
  EXPECT_EQ(report.outcome, SafetyOutcome::kRecovering);
  EXPECT_NEAR(report.command.v, 0.0, 1e-12);
  EXPECT_NEAR(report.command.omega, 0.0, 1e-12);
  // A point inside coming at the robot: even "do not approach" needs a
  // reverse the other point forbids: stop.
  PerceivedPoint coming = Teammate({0.5, 0.0});
  coming.velocity = {-0.3, 0.0};
  const SafetyReport stopped = filter.Filter({0.5, 0.0}, {coming, Teammate({-0.3, 0.0})});
  EXPECT_EQ(stopped.outcome, SafetyOutcome::kStopped);
  EXPECT_EQ(stopped.command.v, 0.0);
  EXPECT_EQ(stopped.command.omega, 0.0);
}

TEST(SafetyFilter, ReversesFromATeammateComingHeadOn) {
  const SafetyFilter filter(Params());
  PerceivedPoint coming = Teammate({0.9, 0.0});
  coming.velocity = {-0.4, 0.0};  // its estimated motion, towards us
  const SafetyReport report = filter.Filter({0.0, 0.0}, {coming});
  EXPECT_TRUE(report.intervened);
  EXPECT_LT(report.command.v, 0.0);
}

// In reverse the leading end is the rear: the point P' = (−d, 0) keeps D_s,
// so two 0.5 m trucks stop 0.7 m apart, centre to centre — P alone would let
// the centres come to D_s − d = 0.5 m: the rear touching the front behind.
TEST(SafetyFilter, ReversingStopsShortOfATeammateBehind) {
  const SafetyFilter filter(Params());
  CarLikeTruck truck(filter.params().limits, {0, 0, 0});
  const Eigen::Vector2d behind{-3.0, 0.0};
  double closest = std::numeric_limits<double>::infinity();  // centre to centre
  SafetyReport report;
  for (int k = 0; k * kDt < 20.0; ++k) {
    report = filter.Filter({-0.5, 0.0}, {Teammate(BodyPoint(truck.pose(), behind))});
    for (int sub = 0; sub < 5; ++sub) {
      truck.Step(report.command, kDt / 5);
      closest = std::min(closest, (Eigen::Vector2d(truck.pose().x, truck.pose().y) - behind).norm());
    }
  }
  EXPECT_GE(closest, 0.6 + 0.1 - 1e-3);  // D_s + d between the centres
  EXPECT_LE(closest, 0.6 + 0.1 + 0.02);  // and it did back up to there
  EXPECT_NEAR(report.binding_bearing, kPi, 1e-9);  // what holds it: behind
}

TEST(SafetyFilter, BadInputHasItsFallback) {
  const SafetyFilter filter(Params());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Non-finite points are ignored and counted.
  const SafetyReport ignored = filter.Filter({0.5, 0.1}, {Teammate({nan, 0.0}), Teammate({1.0, nan})});
  EXPECT_EQ(ignored.ignored_points, 2);
  EXPECT_FALSE(ignored.intervened);
  EXPECT_EQ(ignored.command.v, 0.5);
  // No perception: the nominal passes.
  const SafetyReport empty = filter.Filter({0.5, 0.1}, std::vector<PerceivedPoint>{});
  EXPECT_EQ(empty.outcome, SafetyOutcome::kPassed);
  EXPECT_TRUE(std::isinf(empty.min_clearance_m));
  // A non-finite nominal: stop.
  const SafetyReport stop = filter.Filter({nan, 0.0}, {Teammate({1.0, 0.0})});
  EXPECT_EQ(stop.outcome, SafetyOutcome::kStopped);
  EXPECT_EQ(stop.command.v, 0.0);
  EXPECT_EQ(stop.command.omega, 0.0);
  // A point exactly on P: no direction is known to lead out: stop.
  const SafetyReport on_p = filter.Filter({0.5, 0.0}, {Teammate({0.1, 0.0})});
  EXPECT_EQ(on_p.outcome, SafetyOutcome::kStopped);
  EXPECT_TRUE(on_p.infeasible);
  EXPECT_EQ(on_p.command.v, 0.0);
}

TEST(SafetyFilter, ObstaclesUseTheirOwnDistance) {
  const SafetyFilter filter(Params());
  // 0.5 m from P: inside a teammate's 0.6, outside an obstacle's 0.4.
  PerceivedPoint obstacle{{0.6, 0.0}, Eigen::Vector2d::Zero(), PerceivedKind::kObstacle, 0};
  EXPECT_NEAR(filter.Filter({0.0, 0.0}, {obstacle}).min_clearance_m, 0.1, 1e-12);
  EXPECT_NEAR(filter.Filter({0.0, 0.0}, {Teammate({0.6, 0.0})}).min_clearance_m, -0.1, 1e-12);
}

TEST(SafetyFilter, KeepsTheNearestWhenThereAreTooManyPoints) {
  const SafetyFilter filter(Params());
  std::vector<PerceivedPoint> points;
  for (int k = 0; k < 40; ++k) points.push_back(Teammate({0.9 + 0.02 * k, 0.01 * k}));
  const SafetyReport report = filter.Filter({0.5, 0.0}, points);
  EXPECT_EQ(report.constraints, SafetyFilter::kMaxPoints);
  EXPECT_EQ(report.dropped_points, 40 - SafetyFilter::kMaxPoints);
  // The nearest point's barrier holds at the answer.
  const Eigen::Vector2d u(report.command.v, 0.1 * report.command.omega);
  const Eigen::Vector2d difference = Eigen::Vector2d(0.1, 0) - points[0].position;
  EXPECT_GE(2 * difference.dot(u), -1.0 * (difference.squaredNorm() - 0.36) - 1e-9);
}

// Random problems against brute force over the truck's (v, ω) set: a grid of
// u = (v, d ω) with |v| ≤ v_max, |ω| ≤ κ |v|, keeping every barrier row (of
// the rear point too in reverse). No
// grid point is cheaper than the filter's answer, whose rows all hold.
TEST(SafetyFilter, MatchesBruteForceOverTheCarsCommandSet) {
  const SafetyFilterParams params = Params();
  const SafetyFilter filter(params);
  const double d = params.offset, kappa = params.limits.MaxCurvature(), v_max = params.limits.max_speed;
  std::mt19937_64 rng(19005);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int filtered = 0;
  double worst_gap = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const double v0 = v_max * unit(rng);
    const VelocityCommand nominal{v0, std::abs(v0) * kappa * unit(rng)};
    std::vector<PerceivedPoint> points;
    const int n = 1 + trial % 6;
    for (int k = 0; k < n; ++k) {
      const double bearing = kPi * unit(rng);
      const double range = 0.75 + 0.75 * (1.0 + unit(rng));  // outside D_s of P
      points.push_back(Teammate(range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing))));
    }
    const SafetyReport report = filter.Filter(nominal, points);
    if (report.outcome != SafetyOutcome::kFiltered && report.outcome != SafetyOutcome::kPassed) {
      ADD_FAILURE() << "outside every D_s the QP is feasible (u = 0), trial " << trial;
      continue;
    }
    const Eigen::Vector2d u0(nominal.v, d * nominal.omega);
    // The leading point's rows: P = (d, 0) moving at (u1, u2), and in
    // reverse also P' = (−d, 0) moving at (u1, −u2).
    const auto keeps = [&](const Eigen::Vector2d& u, double slack) {
      for (const PerceivedPoint& q : points) {
        for (const double s : {1.0, -1.0}) {
          if (s < 0 && u.x() >= 0) continue;
          const Eigen::Vector2d difference = Eigen::Vector2d(s * d, 0) - q.position;
          const double h = difference.squaredNorm() - params.min_distance * params.min_distance;
          if (2 * difference.dot(Eigen::Vector2d(u.x(), s * u.y())) < -params.gamma * h - slack) return false;
        }
      }
      return true;
    };
    const Eigen::Vector2d u(report.command.v, d * report.command.omega);
    EXPECT_TRUE(keeps(u, 1e-9)) << "trial " << trial;
    const double cost = (u - u0).squaredNorm();
    double grid_best = std::numeric_limits<double>::infinity();
    constexpr int kSteps = 300;
    for (int i = -kSteps; i <= kSteps; ++i) {
      const double v = v_max * i / kSteps;
      for (int j = -kSteps; j <= kSteps; ++j) {
        const Eigen::Vector2d g(v, d * kappa * std::abs(v) * j / kSteps);
        if (!keeps(g, 0.0)) continue;
        grid_best = std::min(grid_best, (g - u0).squaredNorm());
      }
    }
    EXPECT_GE(grid_best, cost - 1e-12) << "trial " << trial;
    if (report.outcome == SafetyOutcome::kFiltered) ++filtered;
    worst_gap = std::max(worst_gap, std::sqrt(grid_best) - std::sqrt(cost));
  }
  EXPECT_GT(filtered, 40);
  // The grid (3.3 mm in v) comes within a few steps of the exact answer.
  EXPECT_LT(worst_gap, 0.02);
  RecordProperty("worst_distance_gap", std::to_string(worst_gap));
}

TEST(SafetyFilter, HeldPerceptionMovesWithTheRobot) {
  // 0.5 m/s for 1 s straight: a point 2 m ahead is 1.5 m ahead.
  const auto moved = MoveWithOwnMotion({Teammate({2.0, 0.0})}, {0.5, 0.0}, 1.0);
  EXPECT_NEAR(moved[0].position.x(), 1.5, 1e-12);
  EXPECT_NEAR(moved[0].position.y(), 0.0, 1e-12);
  // A quarter turn of radius 1 to the left: (1, 1) ahead-left ends straight ahead... at (0, 0)->(1, 1): the point is reached.
  const auto turned = MoveWithOwnMotion({Teammate({1.0, 1.0})}, {kPi / 2, kPi / 2}, 1.0);
  EXPECT_NEAR(turned[0].position.norm(), 0.0, 1e-12);
  // A point with its own motion moves by it.
  PerceivedPoint moving = Teammate({2.0, 0.0});
  moving.velocity = {0.0, 0.2};
  const auto both = MoveWithOwnMotion({moving}, {0.0, 0.0}, 1.0);
  EXPECT_NEAR(both[0].position.y(), 0.2, 1e-12);
}

TEST(SafetyFilter, RejectsBadParamsByName) {
  SafetyFilterParams params = Params();
  params.min_distance = 0.0;
  EXPECT_THROW(
      {
        try {
          SafetyFilter filter(params);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("min_distance"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  params = Params();
  params.gamma = -1.0;
  EXPECT_THROW(SafetyFilter{params}, std::invalid_argument);
  params = Params();
  params.offset = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(SafetyFilter{params}, std::invalid_argument);
}

}  // namespace
}  // namespace omniform::safety
