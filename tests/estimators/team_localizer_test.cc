// TeamLocalizer (§V-B): exact triangulation, triangulation against pair-wise
// on the same noisy data, mode switching on geometry and occlusion, n > 3
// robots, and degenerate input.
#include "omniform/estimators/team_localizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "omniform/estimators/angles.h"
#include "omniform/estimators/rotation_from_vectors.h"
#include "omniform/estimators/triangle_solver.h"

namespace omniform::estimators {
namespace {

struct WorldPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};

WorldPose Planar(double x, double y, double theta) {
  return {Eigen::Vector3d(x, y, 0), Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix()};
}

struct Noise {
  double bearing_sigma = 0;         // rad
  double range_sigma_fraction = 0;  // of the true range
};

// Every robot sees every other one, unless hidden[a][b]. Directions from the
// exact geometry; planar bearing noise rotates them about z.
TeamObservations Observe(const std::vector<WorldPose>& team, const Noise& noise, std::mt19937* rng,
                         const std::vector<std::pair<int, int>>& occluded = {}) {
  std::normal_distribution<double> normal(0.0, 1.0);
  TeamObservations observations(static_cast<int>(team.size()));
  for (int a = 0; a < static_cast<int>(team.size()); ++a) {
    for (int b = 0; b < static_cast<int>(team.size()); ++b) {
      if (a == b) continue;
      const WorldPose& from = team[static_cast<size_t>(a)];
      Eigen::Vector3d direction = from.rotation.transpose() * (team[static_cast<size_t>(b)].position - from.position);
      const double range = direction.norm();
      double range_sigma = noise.range_sigma_fraction > 0 ? noise.range_sigma_fraction * range : 0.01;
      double measured_range = range;
      if (rng != nullptr) {
        direction = Eigen::AngleAxisd(noise.bearing_sigma * normal(*rng), Eigen::Vector3d::UnitZ()) * direction;
        measured_range += noise.range_sigma_fraction * range * normal(*rng);
      }
      observations.SetDirection(a, b, direction, measured_range, range_sigma, std::max(noise.bearing_sigma, 1e-3));
    }
  }
  for (const auto& [a, b] : occluded) observations.Hide(a, b);
  return observations;
}

// Largest deviation of the estimate from the truth (relative to R1), over
// positions [m] and rotation entries.
double PoseError(const TeamPoseEstimate& estimate, const std::vector<WorldPose>& team) {
  double worst = 0;
  const WorldPose& reference = team[0];
  for (size_t b = 0; b < team.size(); ++b) {
    const LocalizedRobot& robot = estimate.robots[b];
    if (!robot.valid) return std::numeric_limits<double>::infinity();
    const Eigen::Vector3d position = reference.rotation.transpose() * (team[b].position - reference.position);
    const Eigen::Matrix3d rotation = reference.rotation.transpose() * team[b].rotation;
    worst = std::max(worst, (robot.position - position).cwiseAbs().maxCoeff());
    worst = std::max(worst, (robot.rotation - rotation).cwiseAbs().maxCoeff());
  }
  return worst;
}

double MinInteriorAngle(const std::vector<WorldPose>& team) {
  double smallest = kPi;
  for (int v = 0; v < 3; ++v) {
    const Eigen::Vector3d to_b = team[static_cast<size_t>((v + 1) % 3)].position - team[static_cast<size_t>(v)].position;
    const Eigen::Vector3d to_c = team[static_cast<size_t>((v + 2) % 3)].position - team[static_cast<size_t>(v)].position;
    smallest = std::min(smallest, std::atan2(to_b.cross(to_c).norm(), to_b.dot(to_c)));
  }
  return smallest;
}

std::vector<WorldPose> RandomPlanarTriangle(std::mt19937& rng, double min_angle) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (;;) {
    std::vector<WorldPose> team;
    for (int r = 0; r < 3; ++r) team.push_back(Planar(1.2 * uniform(rng), 1.2 * uniform(rng), kPi * uniform(rng)));
    const double side01 = (team[0].position - team[1].position).norm();
    if (MinInteriorAngle(team) > min_angle && side01 > 0.3) return team;
  }
}

TEST(TeamLocalizer, NoiseFreeTriangulationReproducesThePosesIn3D) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  int solved = 0;
  while (solved < 200) {
    std::vector<WorldPose> team(3);
    for (auto& pose : team) {
      pose.position = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
      pose.rotation = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix();
    }
    if (MinInteriorAngle(team) < 0.3) continue;  // well inside the triangulation region
    TeamLocalizer localizer;
    const TeamPoseEstimate estimate = localizer.Solve(Observe(team, {}, nullptr));
    ASSERT_EQ(estimate.status, LocalizerStatus::kOk);
    ASSERT_EQ(estimate.mode, LocalizerMode::kTriangulation);
    EXPECT_LT(PoseError(estimate, team), 1e-9) << "trial " << solved;  // the bound
    ++solved;
  }
}

TEST(TeamLocalizer, NoiseFreePairwiseReproducesPlanarPoses) {
  TeamLocalizerParams params;
  params.mode_request = LocalizerModeRequest::kPairwiseOnly;
  std::mt19937 rng(6);
  for (int trial = 0; trial < 100; ++trial) {
    const std::vector<WorldPose> team = RandomPlanarTriangle(rng, 0.05);
    TeamLocalizer localizer(params);
    const TeamPoseEstimate estimate = localizer.Solve(Observe(team, {}, nullptr));
    ASSERT_EQ(estimate.mode, LocalizerMode::kPairwise);
    EXPECT_LT(PoseError(estimate, team), 1e-9) << "trial " << trial;
  }
}

TEST(TeamLocalizer, TriangulationHasLowerRangeErrorThanPairwiseOnTheSameData) {
  // Bearings σ = 1°, ranges σ = 10 % (the radial image distance of a collar
  // is the weak measurement). Triangulation fits one scale to six ranges and
  // takes the shape from angles; pair-wise fuses two ranges per robot.
  const Noise noise{kPi / 180, 0.10};
  TeamLocalizerParams pairwise_params;
  pairwise_params.mode_request = LocalizerModeRequest::kPairwiseOnly;
  TeamLocalizerParams triangulation_params;
  triangulation_params.mode_request = LocalizerModeRequest::kTriangulationOnly;
  std::mt19937 rng(7);
  double triangulation_error = 0, pairwise_error = 0;
  int samples = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const std::vector<WorldPose> team = RandomPlanarTriangle(rng, 30 * kPi / 180);
    const TeamObservations observations = Observe(team, noise, &rng);
    TeamLocalizer triangulation(triangulation_params), pairwise(pairwise_params);
    const TeamPoseEstimate by_triangulation = triangulation.Solve(observations);
    const TeamPoseEstimate by_pairs = pairwise.Solve(observations);
    ASSERT_EQ(by_triangulation.mode, LocalizerMode::kTriangulation);
    ASSERT_EQ(by_pairs.mode, LocalizerMode::kPairwise);
    for (size_t b = 1; b < 3; ++b) {
      const double truth = (team[b].position - team[0].position).norm();
      triangulation_error += std::abs(by_triangulation.robots[b].position.norm() - truth) / truth;
      pairwise_error += std::abs(by_pairs.robots[b].position.norm() - truth) / truth;
      ++samples;
    }
  }
  triangulation_error /= samples;
  pairwise_error /= samples;
  std::printf("mean range error: triangulation %.2f %%, pair-wise %.2f %% (paper: 3-5 %% vs 10 %%)\n",
              100 * triangulation_error, 100 * pairwise_error);
  // Expected ratio about sqrt(2/6) = 0.58 (six ranges against two); 0.8 leaves
  // room for the angle noise in the sine rule and still fails if the scale
  // were taken from fewer ranges.
  EXPECT_LT(triangulation_error, 0.8 * pairwise_error);
}

TEST(TriangleSolver, EdgeRotationEqualsTheSvdFitOfEquation34) {
  // TriangleEdgePose solves eq. 36 in closed form; the reference solves the
  // same eq. 34 pairs (−^aT_b ↔ ^bT_a, ^aT_c − ^aT_b ↔ ^bT_c, plus their
  // cross product) by SVD with the determinant check. Noisy directions in
  // 3-D (non-level robots) and in the plane, every ordered edge: the two
  // must agree to rounding (1e-12 on rotation entries).
  std::mt19937 rng(13);
  std::normal_distribution<double> normal(0.0, 1.0);
  double worst = 0;
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const bool planar = trial % 2 == 0;
    std::vector<WorldPose> team(3);
    for (auto& pose : team) {
      pose = planar ? Planar(normal(rng), normal(rng), kPi * normal(rng))
                    : WorldPose{Eigen::Vector3d(normal(rng), normal(rng), normal(rng)),
                                Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng))
                                    .normalized()
                                    .toRotationMatrix()};
    }
    if (MinInteriorAngle(team) < 0.3) continue;
    TeamObservations observations(3);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        if (a == b) continue;
        const WorldPose& from = team[static_cast<size_t>(a)];
        Eigen::Vector3d direction = from.rotation.transpose() * (team[static_cast<size_t>(b)].position - from.position);
        const double range = direction.norm();
        Eigen::Vector3d noise = 0.02 * range * Eigen::Vector3d(normal(rng), normal(rng), planar ? 0.0 : normal(rng));
        observations.SetDirection(a, b, direction + noise, range * (1 + 0.05 * normal(rng)), 0.05 * range, 0.02);
      }
    }
    const TriangleSolution triangle = SolveTriangle(observations, 0, 1, 2);
    ASSERT_EQ(triangle.status, RelativePoseStatus::kOk);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        if (a == b) continue;
        const int c = 3 - a - b;
        const RelativePose pose = TriangleEdgePose(triangle, a, b);
        ASSERT_EQ(pose.status, RelativePoseStatus::kOk);
        const Eigen::Vector3d t_ab = triangle.side[c] * triangle.unit[a][b];
        const Eigen::Vector3d t_ac = triangle.side[b] * triangle.unit[a][c];
        const Eigen::Vector3d t_ba = triangle.side[c] * triangle.unit[b][a];
        const Eigen::Vector3d t_bc = triangle.side[a] * triangle.unit[b][c];
        const Eigen::Vector3d a1 = t_ba.normalized(), b1 = (-t_ab).normalized();
        const Eigen::Vector3d a2 = t_bc.normalized(), b2 = (t_ac - t_ab).normalized();
        const Eigen::Vector3d a3 = a1.cross(a2).normalized(), b3 = b1.cross(b2).normalized();
        const RotationFit reference =
            RotationFromCorrelation(a1 * b1.transpose() + a2 * b2.transpose() + a3 * b3.transpose());
        ASSERT_EQ(reference.status, RotationStatus::kOk);
        worst = std::max(worst, (pose.rotation - reference.rotation).cwiseAbs().maxCoeff());
        EXPECT_LT((pose.translation - t_ab).cwiseAbs().maxCoeff(), 1e-15);
        ++compared;
      }
    }
  }
  std::printf("triangle edge rotation vs SVD over %d edges: worst entry %.1e\n", compared, worst);
  EXPECT_GT(compared, 1000);
  EXPECT_LT(worst, 1e-12);
}

// R1 and R3 two metres apart, R2 between them at height h: the interior angles
// at R1 and R3 are atan(h) (the formation of Fig. 10 going in-line).
std::vector<WorldPose> NearlyInLine(double angle) {
  return {Planar(0, 0, 0.1), Planar(-1.0, -std::tan(angle), 0.2), Planar(-2.0, 0, -0.1)};
}

TEST(TeamLocalizer, NearCollinearTeamSwitchesToPairwiseWithHysteresis) {
  TeamLocalizer localizer;
  std::vector<LocalizerMode> modes;
  std::vector<int> degrees;
  for (int d = 20; d >= 4; --d) degrees.push_back(d);
  for (int d = 5; d <= 20; ++d) degrees.push_back(d);
  for (int d : degrees) {
    const std::vector<WorldPose> team = NearlyInLine(d * kPi / 180 + 0.5 * kPi / 180);  // d + 0.5°
    const TeamPoseEstimate estimate = localizer.Solve(Observe(team, {}, nullptr));
    modes.push_back(estimate.mode);
    // Transparent to the controllers: the poses are right in either mode.
    EXPECT_LT(PoseError(estimate, team), 1e-9) << d << " deg";
  }
  for (size_t step = 0; step < degrees.size(); ++step) {
    const int d = degrees[step];
    const bool going_down = step < 17;
    // Down: triangulation while the angle (d + 0.5°) is above 10°. Up: back
    // only once it exceeds 13°.
    const bool triangulating = going_down ? d >= 10 : d >= 13;
    EXPECT_EQ(modes[step], triangulating ? LocalizerMode::kTriangulation : LocalizerMode::kPairwise)
        << (going_down ? "down " : "up ") << d + 0.5 << " deg";
  }
}

TEST(TeamLocalizer, OcclusionSwitchesToThePairwiseChainAndBackAfterTheDwell) {
  const std::vector<WorldPose> team = {Planar(0, 0, 0.3), Planar(-0.8, 0.5, -0.2), Planar(-0.9, -0.6, 0.4)};
  TeamLocalizer localizer;
  EXPECT_EQ(localizer.Solve(Observe(team, {}, nullptr)).mode, LocalizerMode::kTriangulation);
  // An obstacle blocks the line of sight R1–R3 (Fig. 10c).
  const TeamPoseEstimate occluded = localizer.Solve(Observe(team, {}, nullptr, {{0, 2}, {2, 0}}));
  EXPECT_EQ(occluded.mode, LocalizerMode::kPairwise);
  EXPECT_EQ(occluded.robots[2].parent, 1);  // R3 relative to R2, chained into R1's frame
  EXPECT_EQ(occluded.robots[2].by, LocalizedBy::kPairwise);
  EXPECT_LT(PoseError(occluded, team), 1e-9);
  // Visible again: pair-wise until the line has stayed clear for the dwell.
  const int dwell = TeamLocalizerParams{}.visibility_dwell;
  for (int frame = 1; frame <= dwell; ++frame) {
    const TeamPoseEstimate estimate = localizer.Solve(Observe(team, {}, nullptr));
    EXPECT_EQ(estimate.mode, frame < dwell ? LocalizerMode::kPairwise : LocalizerMode::kTriangulation) << frame;
  }
}

TEST(TeamLocalizer, LocalizesFiveRobotsByTriplesAndChainsWhereNeeded) {
  const std::vector<WorldPose> team = {Planar(0, 0, 0.1), Planar(-0.8, 0.6, -0.3), Planar(-0.8, -0.6, 0.5),
                                       Planar(-1.7, 0.1, 2.0), Planar(-2.6, 0.4, -1.0)};
  TeamLocalizer all_visible;
  const TeamPoseEstimate full = all_visible.Solve(Observe(team, {}, nullptr));
  EXPECT_EQ(full.status, LocalizerStatus::kOk);
  EXPECT_EQ(full.mode, LocalizerMode::kTriangulation);
  int well_conditioned = 0;  // of the C(5, 3) = 10 triples; (R1, R4, R5) is nearly in line
  for (int i = 0; i < 5; ++i) {
    for (int j = i + 1; j < 5; ++j) {
      for (int k = j + 1; k < 5; ++k) {
        const std::vector<WorldPose> triple = {team[static_cast<size_t>(i)], team[static_cast<size_t>(j)],
                                               team[static_cast<size_t>(k)]};
        if (MinInteriorAngle(triple) > TeamLocalizerParams{}.min_interior_angle) ++well_conditioned;
      }
    }
  }
  EXPECT_LT(well_conditioned, 10);
  EXPECT_EQ(full.active_triples, well_conditioned);
  EXPECT_LT(PoseError(full, team), 1e-9);

  // R5 is seen only by R4 and sees only R4: its pose comes by a pair-wise edge.
  std::vector<std::pair<int, int>> occluded;
  for (int r = 0; r < 3; ++r) {
    occluded.push_back({r, 4});
    occluded.push_back({4, r});
  }
  TeamLocalizer chained;
  const TeamPoseEstimate mixed = chained.Solve(Observe(team, {}, nullptr, occluded));
  EXPECT_EQ(mixed.status, LocalizerStatus::kOk);
  EXPECT_EQ(mixed.mode, LocalizerMode::kPairwise);
  EXPECT_EQ(mixed.robots[3].by, LocalizedBy::kTriangulation);
  EXPECT_EQ(mixed.robots[4].by, LocalizedBy::kPairwise);
  EXPECT_EQ(mixed.robots[4].parent, 3);
  EXPECT_LT(PoseError(mixed, team), 1e-9);

  // Nobody sees R5 at all: the others are still localized, R5 is not.
  for (int r = 0; r < 4; ++r) {
    occluded.push_back({r, 4});
    occluded.push_back({4, r});
  }
  TeamLocalizer partial_localizer;
  const TeamPoseEstimate partial = partial_localizer.Solve(Observe(team, {}, nullptr, occluded));
  EXPECT_EQ(partial.status, LocalizerStatus::kPartial);
  EXPECT_FALSE(partial.robots[4].valid);
  EXPECT_TRUE(partial.robots[3].valid);
}

TEST(TeamLocalizer, LocalizesFourRobotsWithNoise) {
  // Four robots, noisy planar data: every robot within a few centimetres.
  const std::vector<WorldPose> team = {Planar(0, 0, 0), Planar(-0.9, 0.7, 0.4), Planar(-0.9, -0.7, -0.4),
                                       Planar(-1.8, 0, 0.2)};
  std::mt19937 rng(9);
  TeamLocalizer localizer;
  double worst = 0;
  for (int frame = 0; frame < 200; ++frame) {
    const TeamPoseEstimate estimate = localizer.Solve(Observe(team, {0.5 * kPi / 180, 0.03}, &rng));
    ASSERT_EQ(estimate.status, LocalizerStatus::kOk);
    worst = std::max(worst, PoseError(estimate, team));
  }
  std::printf("4 robots, 0.5 deg / 3 %%: worst pose error %.3f\n", worst);
  EXPECT_LT(worst, 0.15);  // ~4 σ of a 3 % range error at 1.8 m, plus bearing noise
}

TEST(TeamLocalizer, DegenerateInputGivesAStatusNotACrash) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Coincident robots R1 and R2: the directions between them are zero vectors.
  const std::vector<WorldPose> coincident = {Planar(0, 0, 0), Planar(0, 0, 1.0), Planar(-1, 0.5, 0)};
  TeamLocalizer localizer;
  TeamPoseEstimate estimate = localizer.Solve(Observe(coincident, {}, nullptr));
  EXPECT_EQ(estimate.invalid_observations, 2);
  EXPECT_NE(estimate.mode, LocalizerMode::kTriangulation);
  for (const auto& robot : estimate.robots) {
    EXPECT_TRUE(robot.position.allFinite() && robot.rotation.allFinite() && std::isfinite(robot.theta));
  }

  const std::vector<WorldPose> team = {Planar(0, 0, 0), Planar(-0.8, 0.6, 0), Planar(-0.8, -0.6, 0)};
  for (int kind = 0; kind < 4; ++kind) {
    TeamObservations observations = Observe(team, {}, nullptr);
    const DirectionObservation good = observations.at(1, 2);
    if (kind == 0) observations.SetDirection(1, 2, Eigen::Vector3d::Zero(), good.range, good.range_sigma, 0.01);
    if (kind == 1) observations.SetDirection(1, 2, Eigen::Vector3d(nan, 0, 0), good.range, good.range_sigma, 0.01);
    if (kind == 2) observations.SetDirection(1, 2, good.direction, nan, good.range_sigma, 0.01);
    if (kind == 3) {
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) {
          if (a != b) observations.SetDirection(a, b, Eigen::Vector3d(nan, nan, nan), nan, nan, nan);
        }
      }
    }
    TeamLocalizer fresh;
    estimate = fresh.Solve(observations);
    EXPECT_GT(estimate.invalid_observations, 0) << "kind " << kind;
    for (const auto& robot : estimate.robots) {
      EXPECT_TRUE(robot.position.allFinite() && robot.rotation.allFinite() && std::isfinite(robot.sigma_xy))
          << "kind " << kind;
    }
    if (kind == 3) {
      EXPECT_EQ(estimate.status, LocalizerStatus::kNoSolution);
      EXPECT_EQ(estimate.mode, LocalizerMode::kNone);
    } else {
      // One bad entry: R2–R3 still come through the other lines of sight.
      EXPECT_EQ(estimate.status, LocalizerStatus::kOk) << "kind " << kind;
    }
  }
  // A NaN range on one entry only drops that range: triangulation stands.
  TeamObservations one_nan_range = Observe(team, {}, nullptr);
  one_nan_range.SetDirection(1, 2, one_nan_range.at(1, 2).direction, nan, 0.01, 0.01);
  TeamLocalizer still;
  EXPECT_EQ(still.Solve(one_nan_range).mode, LocalizerMode::kTriangulation);
}

TEST(TeamObservations, UsableUnitDirectionAgreesWithDirectionUsableAndUnitDirection) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  TeamObservations observations(2);
  Eigen::Vector3d unit;
  EXPECT_FALSE(observations.UsableUnitDirection(0, 1, &unit));  // not seen
  observations.SetDirection(0, 1, Eigen::Vector3d(3.0, -4.0, 12.0), 13.0, 0.1, 0.01);
  ASSERT_TRUE(observations.UsableUnitDirection(0, 1, &unit));
  EXPECT_TRUE(observations.DirectionUsable(0, 1));
  EXPECT_LT((unit - Eigen::Vector3d(3.0, -4.0, 12.0) / 13.0).cwiseAbs().maxCoeff(), 1e-16);
  EXPECT_EQ(unit, observations.UnitDirection(0, 1));
  // Zero, NaN, infinite, and finite but too long to normalize (‖·‖² overflows):
  // none is usable, by either call.
  for (const Eigen::Vector3d& bad : {Eigen::Vector3d::Zero().eval(), Eigen::Vector3d(nan, 0, 0),
                                     Eigen::Vector3d(inf, 0, 0), Eigen::Vector3d(1e200, 1e200, 0)}) {
    observations.SetDirection(0, 1, bad, 1.0, 0.1, 0.01);
    EXPECT_FALSE(observations.UsableUnitDirection(0, 1, &unit)) << bad.transpose();
    EXPECT_FALSE(observations.DirectionUsable(0, 1)) << bad.transpose();
    EXPECT_FALSE(observations.RangeUsable(0, 1)) << bad.transpose();
  }
  EXPECT_EQ(observations.CountInvalid(), 1);
}

TEST(TeamLocalizer, BadParametersAndIndicesThrow) {
  TeamLocalizerParams params;
  params.min_interior_angle = -0.1;
  try {
    TeamLocalizer localizer(params);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TeamLocalizerParams.min_interior_angle"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TeamObservations(1), std::invalid_argument);
  EXPECT_THROW(TeamObservations(kMaxTeamSize + 1), std::invalid_argument);
  TeamObservations observations(3);
  EXPECT_THROW(observations.SetBearing(0, 3, 0.0, 1.0, 0.1, 0.01), std::out_of_range);
  EXPECT_THROW(observations.SetBearing(1, 1, 0.0, 1.0, 0.1, 0.01), std::out_of_range);
}

}  // namespace
}  // namespace omniform::estimators
