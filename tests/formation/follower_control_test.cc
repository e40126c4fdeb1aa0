// The follower's hybrid controller in closed loop on exact kinematics:
// Remark 6 (random initial poses reach the triangle) and the mode logic.
#include "omniform/formation/follower_control.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/leader_reference.h"
#include "omniform/controllers/lyapunov_functions.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

config::ScenarioConfig Paper() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
}

// What follower `me` would estimate of `leader`, exactly.
LeaderView ExactView(int id, const controllers::CarLikeTruck& leader, const controllers::CarLikeTruck& me) {
  const controllers::Pose& l = leader.pose();
  const controllers::Pose& f = me.pose();
  const double dx = l.x - f.x, dy = l.y - f.y;
  LeaderView view;
  view.leader = id;
  view.usable = true;
  view.range = std::hypot(dx, dy);
  view.bearing = Wrap(std::atan2(dy, dx) - f.theta);
  view.relative_heading = Wrap(l.theta - f.theta);
  view.v = leader.speed();
  view.omega = leader.angular_velocity();
  view.velocity_valid = true;
  return view;
}

struct Outcome {
  bool converged = false;
  std::string mode3;
};

Outcome RunTriangle(const config::ScenarioConfig& scenario, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(-0.5, 0.5), heading(-kPi / 3, kPi / 3);
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  std::vector<controllers::CarLikeTruck> trucks;
  for (int r = 1; r <= 3; ++r) {
    const Eigen::Vector2d slot = triangle.ShapeVector(r);
    controllers::Pose start{slot.x(), slot.y(), 0.0};
    if (r > 1) start = {slot.x() + offset(rng), slot.y() + offset(rng), heading(rng)};
    trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck), start);
  }
  FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
  const double dt = scenario.run.control_period;
  Outcome outcome;
  for (int k = 0; k * dt < 30.0; ++k) {
    const double t = k * dt;
    FollowerInputs in2{t, {ExactView(1, trucks[0], trucks[1])}, {}};
    FollowerInputs in3{t, {ExactView(1, trucks[0], trucks[2]), ExactView(2, trucks[1], trucks[2])}, {}};
    const FollowerStep s2 = two.Step(in2);
    const FollowerStep s3 = three.Step(in3);
    outcome.mode3 = s3.mode;
    trucks[0].Step({0.3, 0.0}, dt);  // R1 on a line at 0.3 m/s (Theorem 1's V_min > 0)
    trucks[1].Step(s2.command, dt);
    trucks[2].Step(s3.command, dt);
  }
  const double d = scenario.gains.d;
  bool ok = true;
  for (const auto& [i, j] : {std::pair{1, 2}, {1, 3}, {2, 3}}) {
    const auto state = controllers::SeparationBearingFromPoses(trucks[static_cast<size_t>(i - 1)].pose(),
                                                               trucks[static_cast<size_t>(j - 1)].pose(), d);
    const SeparationBearing want = triangle.Desired(i, j);
    ok = ok && std::abs(state.separation - want.separation) < 0.05 &&
         std::abs(Wrap(state.bearing - want.bearing)) < 5 * kPi / 180;
  }
  outcome.converged = ok;
  return outcome;
}

// What follower `me` estimates of `leader` in the loop: the truth with the
// noise the rendered detector and the EKF leave (range 3 %, bearing 0.5°,
// relative heading 1.5°, leader v and ω 5 %; leader_ekf_loop_test.cc).
LeaderView NoisyView(int id, const controllers::CarLikeTruck& leader, const controllers::CarLikeTruck& me,
                     std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  LeaderView view = ExactView(id, leader, me);
  view.range *= 1.0 + 0.03 * normal(rng);
  view.bearing = Wrap(view.bearing + 0.5 * kPi / 180 * normal(rng));
  view.relative_heading = Wrap(view.relative_heading + 1.5 * kPi / 180 * normal(rng));
  view.v *= 1.0 + 0.05 * normal(rng);
  view.omega *= 1.0 + 0.05 * normal(rng);
  return view;
}

TEST(FollowerControl, TriangleOnACurvedLeaderPathFromNoisyEstimatesNeitherChattersNorDrifts) {
  // The paper's triangle behind a leader on an arc (radius 3 m at 0.3 m/s,
  // then straight, then the other way): car-like trucks with lag, every
  // controller fed noisy estimates. R2 keeps SB12C and R3 S13S23C the whole
  // way (the switching strategy's hysteresis holds against the noise), and
  // the shape is held.
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  for (uint64_t seed : {11u, 12u, 13u}) {
    std::mt19937_64 rng(seed);
    std::vector<controllers::CarLikeTruck> trucks;
    for (int r = 1; r <= 3; ++r) {
      const Eigen::Vector2d slot = triangle.ShapeVector(r);
      trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck),
                          controllers::Pose{slot.x(), slot.y(), 0.0});
    }
    FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
    const double dt = scenario.run.control_period;
    int changes2 = 0, changes3 = 0, samples = 0;
    std::string mode2, mode3;
    double error12 = 0, error13 = 0, error23 = 0;
    for (int k = 0; k * dt < 45.0; ++k) {
      const double t = k * dt;
      const FollowerStep s2 = two.Step({t, {NoisyView(1, trucks[0], trucks[1], rng)}, {}});
      const FollowerStep s3 = three.Step(
          {t, {NoisyView(1, trucks[0], trucks[2], rng), NoisyView(2, trucks[1], trucks[2], rng)}, {}});
      if (t > 1.0) {
        changes2 += s2.mode != mode2;
        changes3 += s3.mode != mode3;
      }
      mode2 = s2.mode;
      mode3 = s3.mode;
      const double turn = t < 15 ? 0.1 : (t < 25 ? 0.0 : -0.1);  // ω = v / R, R = 3 m
      trucks[0].Step({0.3, turn}, dt);
      trucks[1].Step(s2.command, dt);
      trucks[2].Step(s3.command, dt);
      if (t >= 10.0) {
        const auto relative = [&](int i, int j) {
          const auto state = controllers::SeparationBearingFromPoses(
              trucks[static_cast<size_t>(i - 1)].pose(), trucks[static_cast<size_t>(j - 1)].pose(), scenario.gains.d);
          return std::abs(state.separation - triangle.Desired(i, j).separation) / triangle.Desired(i, j).separation;
        };
        error12 += relative(1, 2);
        error13 += relative(1, 3);
        error23 += relative(2, 3);
        ++samples;
      }
    }
    EXPECT_EQ(mode2, "SB12C") << "seed " << seed;
    EXPECT_EQ(mode3, "S13S23C") << "seed " << seed;
    EXPECT_EQ(changes2, 0) << "seed " << seed;
    EXPECT_EQ(changes3, 0) << "seed " << seed;
    EXPECT_LT(error12 / samples, 0.03) << "seed " << seed;
    EXPECT_LT(error13 / samples, 0.05) << "seed " << seed;
    EXPECT_LT(error23 / samples, 0.05) << "seed " << seed;
  }
}

// [m] the gap between two truck footprints (length × width rectangles
// centred on the poses), 0 when they overlap: the least distance from a
// corner of one to an edge of the other, unless a corner lies inside or two
// edges cross.
double FootprintGap(const controllers::Pose& a, const controllers::Pose& b, double length, double width) {
  using Point = Eigen::Vector2d;
  const auto corners = [&](const controllers::Pose& p) {
    const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(p.theta).toRotationMatrix();
    std::vector<Point> out;
    for (const auto& [sx, sy] : {std::pair{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}) {
      out.push_back(Point(p.x, p.y) + rotation * Point(0.5 * length * sx, 0.5 * width * sy));
    }
    return out;
  };
  const auto cross = [](const Point& u, const Point& v) { return u.x() * v.y() - u.y() * v.x(); };
  const auto inside = [&](const Point& q, const std::vector<Point>& box) {
    for (size_t k = 0; k < 4; ++k) {
      if (cross(box[(k + 1) % 4] - box[k], q - box[k]) < 0.0) return false;  // corners counter-clockwise
    }
    return true;
  };
  const auto to_segment = [](const Point& q, const Point& s, const Point& e) {
    const double t = std::clamp((q - s).dot(e - s) / (e - s).squaredNorm(), 0.0, 1.0);
    return (q - (s + t * (e - s))).norm();
  };
  const std::vector<Point> ca = corners(a), cb = corners(b);
  double gap = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < 4; ++i) {
    if (inside(ca[i], cb) || inside(cb[i], ca)) return 0.0;
    for (size_t k = 0; k < 4; ++k) {
      const Point& s = cb[k];
      const Point& e = cb[(k + 1) % 4];
      const Point& p = ca[i];
      const Point& q = ca[(i + 1) % 4];
      const bool crossing =
          cross(e - s, p - s) * cross(e - s, q - s) < 0.0 && cross(q - p, s - p) * cross(q - p, e - p) < 0.0;
      if (crossing) return 0.0;
      gap = std::min({gap, to_segment(ca[i], cb[k], cb[(k + 1) % 4]), to_segment(cb[i], ca[k], ca[(k + 1) % 4])});
    }
  }
  return gap;
}

// Fig. 17's restraint in the switching experiment (§VI-A, the fault of
// configs/paper_switching.yaml with `restrain` on R_2 at 15-20 s): R_1 on
// the experiment's own path (its line and sinusoid at 0.3 m/s), R_2 held
// for 5 s while it keeps commanding SB12C, then released; car-like trucks
// with their speed lag, every controller on noisy estimates. R_3, whose
// S13S23C follows R_1 and R_2, must not be dragged by the held R_2 onto the
// line from R_2 to R_1 — where the released R_2, at full speed to rejoin,
// drives into it: no two footprints come within contact (report's 2.5 cm,
// Box2D's skins), and the triangle is back afterwards.
TEST(FollowerControl, ARestrainedSecondLeaderDoesNotDragTheThirdRobotIntoItsWay) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  const controllers::LeaderReference reference = controllers::LeaderReferenceFromConfig(
      scenario.leader, controllers::PoseFromConfig(scenario.robots.front().start));
  const double dt = scenario.run.control_period;
  const double length = scenario.Robot(2).truck.length, width = scenario.Robot(2).truck.width;
  constexpr double kContactGap = 0.025;  // report/collision_counter.h
  constexpr double kHeldFrom = 15.0, kHeldUntil = 20.0;
  for (uint64_t seed : {21u, 22u, 23u}) {
    std::mt19937_64 rng(seed);
    std::vector<controllers::CarLikeTruck> trucks;
    for (int r = 1; r <= 3; ++r) {
      trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck),
                          controllers::PoseFromConfig(scenario.Robot(r).start));
    }
    FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
    double least_gap = std::numeric_limits<double>::infinity(), least_gap_at = 0.0;
    double worst_l13_error_held = 0.0;
    std::string mode3;
    for (int k = 0; k * dt < 35.0; ++k) {
      const double t = k * dt;
      const FollowerStep s2 = two.Step({t, {NoisyView(1, trucks[0], trucks[1], rng)}, {}});
      const FollowerStep s3 = three.Step(
          {t, {NoisyView(1, trucks[0], trucks[2], rng), NoisyView(2, trucks[1], trucks[2], rng)}, {}});
      mode3 = s3.mode;
      trucks[0].Step(reference.At(t).velocity, dt);
      if (t >= kHeldFrom && t < kHeldUntil) {
        // Held: the truck stands (the simulator makes it kinematic at rest),
        // and is released from rest.
        trucks[1] = controllers::CarLikeTruck(trucks[1].limits(), trucks[1].pose(), 0.0);
      } else {
        trucks[1].Step(s2.command, dt);
      }
      trucks[2].Step(s3.command, dt);
      for (const auto& [i, j] : {std::pair{0, 1}, {0, 2}, {1, 2}}) {
        const double gap = FootprintGap(trucks[static_cast<size_t>(i)].pose(), trucks[static_cast<size_t>(j)].pose(),
                                        length, width);
        if (gap < least_gap) {
          least_gap = gap;
          least_gap_at = t;
        }
      }
      if (t >= kHeldFrom && t < kHeldUntil + 3.0) {
        const auto state =
            controllers::SeparationBearingFromPoses(trucks[0].pose(), trucks[2].pose(), scenario.gains.d);
        const double l13_desired = triangle.Desired(1, 3).separation;
        worst_l13_error_held =
            std::max(worst_l13_error_held, std::abs(state.separation - l13_desired) / l13_desired);
      }
    }
    const auto relative_error = [&](int i, int j) {
      const auto state = controllers::SeparationBearingFromPoses(
          trucks[static_cast<size_t>(i - 1)].pose(), trucks[static_cast<size_t>(j - 1)].pose(), scenario.gains.d);
      return std::abs(state.separation - triangle.Desired(i, j).separation) / triangle.Desired(i, j).separation;
    };
    std::printf("seed %llu: least footprint gap %.3f m at t = %.2f s, R3's l13 off by up to %.1f %% while R2 is held "
                "and rejoins, at 35 s %s, l12 %.1f %% l13 %.1f %% l23 %.1f %%\n",
                static_cast<unsigned long long>(seed), least_gap, least_gap_at, 100 * worst_l13_error_held,
                mode3.c_str(), 100 * relative_error(1, 2), 100 * relative_error(1, 3), 100 * relative_error(2, 3));
    EXPECT_GT(least_gap, kContactGap) << "seed " << seed << " at t = " << least_gap_at;
    EXPECT_EQ(mode3, "S13S23C") << "seed " << seed;
    EXPECT_LT(relative_error(1, 2), 0.05) << "seed " << seed;
    EXPECT_LT(relative_error(1, 3), 0.05) << "seed " << seed;
    EXPECT_LT(relative_error(2, 3), 0.05) << "seed " << seed;
  }
}

TEST(FollowerControl, Remark6RandomInitialPosesReachTheTriangle) {
  const config::ScenarioConfig scenario = Paper();
  int reached = 0;
  int in_ssc = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Outcome outcome = RunTriangle(scenario, seed);
    reached += outcome.converged;
    in_ssc += outcome.mode3 == "S13S23C";
  }
  EXPECT_GE(reached, 95) << "of 100 seeds";
  EXPECT_GE(in_ssc, 95);
}

// Eq. 23 and Theorem 3 across switches (§IV-A): R_1 on a line at
// v ≥ V_min, R_2 in its slot (SB12C, common to every mode: V12 = 0), R_3
// displaced and made to switch q3 → q1 → q2 → q3 → q1 by hiding one leader
// at a time from it (what an occlusion does). V3 = ½(e1² + e4² + e3²) is
// one function of the state for all three modes; the paper's claim that it
// is a Lyapunov function of q1 and q2 too (eq. 24's ψ13^d makes e4 → 0 under
// SB13C) means it must not grow from one switch to the next.
TEST(FollowerControl, V3DoesNotIncreaseAcrossSwitches) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  const double d = scenario.gains.d, dt = scenario.run.control_period;
  const SeparationBearing l12 = triangle.Desired(1, 2), l13 = triangle.Desired(1, 3), l23 = triangle.Desired(2, 3);
  const controllers::SeparationSeparationTarget shape{l12.separation, l12.bearing, l13.separation, l23.separation};
  std::vector<controllers::CarLikeTruck> trucks;
  for (int r = 1; r <= 3; ++r) {
    const Eigen::Vector2d slot = triangle.ShapeVector(r);
    trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck), controllers::Pose{slot.x(), slot.y(), 0.0});
  }
  FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
  const auto step_team = [&](double t, bool see1, bool see2) {
    LeaderView view1 = ExactView(1, trucks[0], trucks[2]), view2 = ExactView(2, trucks[1], trucks[2]);
    view1.usable = see1;
    view2.usable = see2;
    const FollowerStep s2 = two.Step({t, {ExactView(1, trucks[0], trucks[1])}, {}});
    const FollowerStep s3 = three.Step({t, {view1, view2}, {}});
    trucks[0].Step({0.3, 0.0}, dt);  // R_1 on a line, v_1 = 0.3 m/s ≥ V_min
    trucks[1].Step(s2.command, dt);
    trucks[2].Step(s3.command, dt);
    return s3;
  };
  // 3 s in formation to reach speed (the acceleration limit saturates any
  // start from rest, outside Theorem 3), then R_3 is displaced.
  double t = 0;
  for (; t < 3.0 - 1e-9; t += dt) step_team(t, true, true);
  const controllers::Pose p3 = trucks[2].pose();
  trucks[2] = controllers::CarLikeTruck(controllers::TruckLimitsFromConfig(scenario.Robot(3).truck),
                                        {p3.x - 0.08, p3.y + 0.06, p3.theta + 0.1}, trucks[2].speed());
  // Which leaders R_3 sees, by time since the displacement: both (q3), R_1
  // only (q1), R_2 only (q2).
  const auto sees = [](double since) -> std::pair<bool, bool> {
    if (since < 3) return {true, true};
    if (since < 7) return {true, false};
    if (since < 11) return {false, true};
    if (since < 15) return {true, true};
    return {true, false};
  };
  std::vector<std::string> modes;
  std::vector<double> v3_at_switch;
  double v3 = 0, v3_start = 0, worst_step_increase = 0;
  int saturated = 0;
  for (int k = 0; k * dt < 20.0; ++k, t += dt) {
    const auto tri = controllers::TriangleStateFromPoses(trucks[0].pose(), trucks[1].pose(), trucks[2].pose(), d);
    const double v3_now = controllers::FormationLyapunov(tri, shape).v3;
    if (k == 0) v3_start = v3_now;
    if (k > 0) worst_step_increase = std::max(worst_step_increase, v3_now - v3);
    v3 = v3_now;
    const auto [see1, see2] = sees(k * dt);
    const FollowerStep s3 = step_team(t, see1, see2);
    ASSERT_EQ(controllers::ControlStatus::kOk, s3.status) << "t = " << t;
    saturated += s3.saturation.Any();
    if (modes.empty() || s3.mode != modes.back()) {
      modes.push_back(s3.mode);
      v3_at_switch.push_back(v3_now);
    }
  }
  EXPECT_EQ((std::vector<std::string>{"S13S23C", "SB13C", "SB23C", "S13S23C", "SB13C"}), modes);
  // At the switching instants (the multiple-Lyapunov condition) V3 falls,
  // and by more than a factor 10 over each mode's 4 s: under SB13C (q1) and
  // SB23C (q2) the separation the mode does not control converges too, which
  // is eq. 24's claim (a wrong ψ13^d would leave e4 and V3 on a plateau).
  for (size_t i = 1; i < v3_at_switch.size(); ++i) {
    EXPECT_LT(v3_at_switch[i], 0.1 * v3_at_switch[i - 1]) << "switch " << i << " to " << modes[i];
  }
  EXPECT_LT(v3, 1e-9 * v3_start);
  // Between samples V3 is not monotone: right after the displacement the
  // heading error e3 — internal dynamics that SSC's outputs do not include,
  // bounded in Theorem 3 by assumption (δθ < ε2) — grows while the
  // separations converge. Printed, not asserted.
  std::printf("V3: start %.3g, at switches", v3_start);
  for (double v : v3_at_switch) std::printf(" %.3g", v);
  std::printf(", end %.3g; largest rise between two samples %.3g (heading transient); R3 saturated on %d steps\n", v3,
              worst_step_increase, saturated);
}

// Remark 2 / §IV-A: SSC is singular when the three robots are collinear. The
// law returns the status (never an inverse), the truck is stopped, and the
// switching logic leaves S13S23C for a leader-following mode that is defined.
TEST(FollowerControl, SingularSscIsReportedAndLeft) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl three(3, scenario, triangle);
  const auto view = [](int leader, double range, double bearing) {
    return LeaderView{leader, true, range, bearing, 0.0, 0.3, 0.0, true};
  };
  // The triangle: R1 and R2 behind on either side, 1 m apart as the shape
  // has them (the leaders in place: follower_mode_selector.h, rule 4).
  FollowerStep step = three.Step({0.0, {view(1, 1.0, 5 * kPi / 6), view(2, 1.0, -5 * kPi / 6)}, {}});
  ASSERT_EQ("S13S23C", step.mode);
  // Collinear: R2 straight behind R3 and R1 straight ahead, still 1 m apart
  // — P_3, R_1 and R_2 on one line, so eq. 21's matrix is singular.
  bool reported = false, left = false;
  std::string left_for;
  for (int k = 1; k <= 40 && !left; ++k) {
    step = three.Step({0.05 * k, {view(1, 0.5, 0.0), view(2, 0.5, kPi)}, {}});
    if (step.mode == "S13S23C") {
      if (step.status == controllers::ControlStatus::kSingular) {
        reported = true;
        EXPECT_EQ(0.0, step.command.v);
        EXPECT_EQ(0.0, step.command.omega);
      }
      EXPECT_TRUE(std::isfinite(step.command.v) && std::isfinite(step.command.omega));
    } else {
      left = true;
      left_for = step.mode;
      EXPECT_EQ(controllers::ControlStatus::kOk, step.status);
    }
  }
  EXPECT_TRUE(left) << "still in S13S23C after 2 s of collinear leaders";
  EXPECT_TRUE(left_for == "SB13C" || left_for == "SB23C") << left_for;
  std::printf("collinear: singular status reported in SSC: %s, left for %s\n", reported ? "yes" : "no (left at once)",
              left_for.c_str());
}

TEST(FollowerControl, SwitchesToAutonNavigAndBackAndRecordsTheGuard) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  LeaderView near{1, true, 1.0, kPi - 0.5, 0.0, 0.3, 0.0, true};
  FollowerStep step = two.Step({0.0, {near}, {}});
  EXPECT_EQ("SB12C", step.mode);
  ASSERT_FALSE(step.transitions.empty());
  EXPECT_EQ("to_SBC", step.transitions.back().guard);
  // The leader vanishes: autonomous navigation at once (no dwell on the
  // composite's safety transition); the truck heads, slowly, for where the
  // leader should be (it was at its standoff: 1 m, behind-left).
  LeaderView gone = near;
  gone.usable = false;
  step = two.Step({0.05, {gone}, {}});
  EXPECT_EQ("AutonNavig", step.mode);
  EXPECT_EQ("to_AutonNavig", step.transitions.back().guard);
  EXPECT_GE(step.command.v, 0.0);
  EXPECT_LT(step.command.v, 0.05);
  step = two.Step({0.10, {near}, {}});
  EXPECT_EQ("SB12C", step.mode);
}

// §VI-B.3, Fig. 19: the triangle → in-line switch is a smooth merge. R3
// starts beside R2 (ψ23 ≈ −84°) and must end behind it (ψ23^d = π): a step
// of the desired bearing asks SB23C (eqs. 2-3) for k2·l·π/2 ≈ 1.6 m/s of
// tangential velocity, which the car-like truck meets in full reverse at
// full lock, one loop; on the transition's ramp it falls back and in.
TEST(FollowerControl, TriangleToInLineMergesWithoutALoop) {
  const config::ScenarioConfig scenario =
      config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_passage.yaml");
  const double d = scenario.gains.d;
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), d);
  const FormationShape in_line = FormationShape::FromConfig(*scenario.Formation("in_line"), d);
  std::vector<controllers::CarLikeTruck> trucks;
  for (int r = 1; r <= 3; ++r) {
    const Eigen::Vector2d slot = triangle.ShapeVector(r);
    trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck),
                        controllers::Pose{slot.x(), slot.y(), 0.0}, 0.3);
  }
  FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
  const double dt = scenario.run.control_period;
  double worst_heading = 0.0;  // R3's largest heading off R1's (straight on) after the switch
  double reversed = 0.0;       // [m] R3 driven backwards after the switch
  for (int k = 0; k * dt < 35.0; ++k) {
    const double t = k * dt;
    if (k == static_cast<int>(5.0 / dt)) {
      two.SetFormation(in_line);
      three.SetFormation(in_line);
    }
    FollowerInputs in2{t, {ExactView(1, trucks[0], trucks[1])}, {}};
    FollowerInputs in3{t, {ExactView(1, trucks[0], trucks[2]), ExactView(2, trucks[1], trucks[2])}, {}};
    const FollowerStep s2 = two.Step(in2);
    const FollowerStep s3 = three.Step(in3);
    trucks[0].Step({0.3, 0.0}, dt);
    trucks[1].Step(s2.command, dt);
    trucks[2].Step(s3.command, dt);
    if (t >= 5.0) {
      worst_heading = std::max(worst_heading, std::abs(Wrap(trucks[2].pose().theta - trucks[0].pose().theta)));
      if (trucks[2].speed() < 0.0) reversed += -trucks[2].speed() * dt;
    }
  }
  // (With the desired values stepped: 129° and 1.6 m of reverse.) R3 still
  // backs off a little as R2, merging itself, turns towards it.
  EXPECT_LT(worst_heading, kPi / 2) << "R3 turned round: a loop";
  EXPECT_LT(reversed, 0.5);
  for (const auto& [i, j] : {std::pair{1, 2}, {2, 3}}) {
    const auto state = controllers::SeparationBearingFromPoses(trucks[static_cast<size_t>(i - 1)].pose(),
                                                               trucks[static_cast<size_t>(j - 1)].pose(), d);
    const SeparationBearing want = *in_line.Target(i, j);
    EXPECT_NEAR(want.separation, state.separation, 0.05) << i << j;
    EXPECT_NEAR(0.0, Wrap(state.bearing - want.bearing), 5 * kPi / 180) << i << j;
  }
}

TEST(FollowerControl, ObstacleWithinDeltaSafeSwitchesToSdoc) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  const LeaderView leader{1, true, 1.0, kPi / 2, 0.0, 0.3, 0.0, true};  // R1 on R2's left
  EXPECT_EQ("SB12C", two.Step({0.0, {leader}, {}}).mode);
  const ObstacleObservation obstacle{true, 0.5, 0.0, false};  // ahead, β1o = π/2 < π
  const FollowerStep step = two.Step({0.05, {leader}, obstacle});
  EXPECT_EQ("SD12oC", step.mode);
  EXPECT_EQ(controllers::ControlStatus::kOk, step.status);
  const ObstacleObservation hit{true, 0.1, 0.0, true};
  EXPECT_EQ("CollisionRecovery", two.Step({0.10, {leader}, hit}).mode);
  // The manoeuvre runs to its end even when the collision flag clears.
  EXPECT_EQ("CollisionRecovery", two.Step({0.5, {leader}, {}}).mode);
  EXPECT_LT(two.Step({0.55, {leader}, {}}).command.v, 0.0);  // backing off
  EXPECT_EQ("SB12C", two.Step({4.0, {leader}, {}}).mode);
}

TEST(FollowerControl, RecoveryEndsWhileItsTriggerPersistsAndTheFollowerReacquires) {
  // The collision flag stays set for the whole run (a detector that keeps
  // seeing a contact): the recovery is a bounded manoeuvre, then the robot
  // keeps its leader again, moving, and does not re-enter recovery.
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  const LeaderView leader{1, true, 1.6, 0.6, 0.0, 0.3, 0.0, true};
  const ObstacleObservation stuck{true, 0.1, 0.0, true};
  EXPECT_EQ("CollisionRecovery", two.Step({0.0, {leader}, stuck}).mode);
  double recovery_end = -1;
  bool moving_after = false;
  for (int k = 1; k <= 200; ++k) {
    const FollowerStep step = two.Step({0.05 * k, {leader}, stuck});
    if (step.mode != "CollisionRecovery" && recovery_end < 0) recovery_end = 0.05 * k;
    if (recovery_end >= 0) {
      EXPECT_NE("CollisionRecovery", step.mode) << "re-entered at t = " << 0.05 * k;
      moving_after = moving_after || std::abs(step.command.v) > 0.05;
    }
  }
  ASSERT_GT(recovery_end, 0) << "still in CollisionRecovery after 10 s";
  EXPECT_LE(recovery_end, 3.0);  // back_time + turn_time (2.5 s) and one step
  EXPECT_TRUE(moving_after);
}

TEST(FollowerControl, AutonomousNavigationHeadsForALeaderBeyondR2AndRejoins) {
  // R1 tracked 3.5 m ahead (beyond r2 = 3 m): not a formation leader, but the
  // robot drives towards it — on a car-like truck with the truck's lag —
  // and is back in SB12C once within r2 (it used to stop for good).
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  controllers::CarLikeTruck follower(controllers::TruckLimitsFromConfig(scenario.Robot(2).truck), {0, 0, 0});
  const controllers::Pose leader{3.5, 0.5, 0.0};  // standing
  bool was_autonomous = false, rejoined = false;
  for (int k = 0; k < 400 && !rejoined; ++k) {
    const controllers::Pose& p = follower.pose();
    const double dx = leader.x - p.x, dy = leader.y - p.y;
    const LeaderView view{1, true, std::hypot(dx, dy), controllers::WrapAngle(std::atan2(dy, dx) - p.theta),
                          controllers::WrapAngle(leader.theta - p.theta), 0.0, 0.0, true};
    const FollowerStep step = two.Step({0.05 * k, {view}, {}});
    was_autonomous = was_autonomous || step.mode == "AutonNavig";
    if (was_autonomous && step.mode == "SB12C") rejoined = true;
    if (step.mode == "AutonNavig" && k > 10) {
      EXPECT_GT(step.command.v, 0.0) << "t = " << 0.05 * k;
    }
    follower.Step(step.command, 0.05);
  }
  EXPECT_TRUE(was_autonomous);
  EXPECT_TRUE(rejoined) << "never back within r2 of the leader";
}

TEST(FollowerControl, AutonomousNavigationDeadReckonsALeaderOutOfSight) {
  // The leader is seen 2 m ahead moving at 0.3 m/s, then lost: the robot
  // heads for where it should be now, not where it was, and not nowhere.
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  const LeaderView seen{1, true, 2.0, 0.0, 0.0, 0.3, 0.0, true};
  two.Step({0.0, {seen}, {}});
  LeaderView gone = seen;
  gone.usable = false;
  gone.velocity_valid = false;
  double travelled = 0;
  for (int k = 1; k <= 60; ++k) {
    const FollowerStep step = two.Step({0.05 * k, {gone}, {}});
    EXPECT_EQ("AutonNavig", step.mode);
    travelled += step.command.v * 0.05;
  }
  EXPECT_GT(travelled, 0.3);  // it moved towards the leader's dead-reckoned place
  // After kGoalLifetime without any estimate it stops.
  FollowerStep late;
  for (int k = 61; k <= 60 + static_cast<int>(FollowerControl::kGoalLifetime / 0.05) + 5; ++k) {
    late = two.Step({0.05 * k, {gone}, {}});
  }
  EXPECT_EQ(0.0, late.command.v);
}

TEST(FollowerControl, SaturatesToTheTruckAndSaysSo) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  const LeaderView far{1, true, 2.8, 0.0, 0.0, 0.9, 0.0, true};  // far ahead and fast
  const FollowerStep step = two.Step({0.0, {far}, {}});
  EXPECT_TRUE(step.saturation.Any());
  EXPECT_LE(std::abs(step.command.v), scenario.Robot(2).truck.max_speed + 1e-12);
  EXPECT_THROW(FollowerControl(1, scenario, triangle), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::formation
