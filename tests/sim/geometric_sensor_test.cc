// GeometricSensor: the floor geometry against brute force, what a robot
// sees and does not see (range, obstacles, teammates' collars), the
// obstacle reading and its collision rule, the noise model's statistics and
// the draws' independence from the order robots are sensed in. The model
// fit (SensingFitter) recovers a known model; its config edit loads back.
#include "omniform/sim/geometric_sensor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "omniform/sim/sensing_fit.h"

namespace omniform::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::ScenarioConfig Scenario(int robots) {
  config::ScenarioConfig s;
  s.name = "geometric";
  s.run.seed = 7;
  s.colors = config::DefaultColors();
  for (int r = 1; r <= robots; ++r) {
    config::RobotConfig robot;
    robot.id = r;
    robot.color = s.colors[static_cast<size_t>(r - 1)].name;
    s.robots.push_back(robot);
  }
  s.sensing.corruption_fraction = 0.0;
  return s;
}

config::ObstacleConfig Box(double x, double y, double length, double width) {
  config::ObstacleConfig o;
  o.type = config::ObstacleType::kBox;
  o.x = x, o.y = y, o.length = length, o.width = width;
  return o;
}

struct Reading {
  omniform_msgs::detections_t detections{};
  omniform_msgs::obstacle_t obstacle{};
  bool seen = false;
};

Reading SenseOnce(const GeometricSensor& sensor, int robot, int64_t tick = 0, bool noise = false) {
  Reading r;
  r.seen = sensor.Sense(robot, tick, &r.detections, &r.obstacle, noise);
  return r;
}

const omniform_msgs::detection_t* Of(const Reading& r, int teammate) {
  for (const auto& d : r.detections.detections) {
    if (d.teammate == teammate) return &d;
  }
  return nullptr;
}

// ------------------------------------------------------------- geometry

TEST(FloorGeometry, SegmentAndNearestPointAgreeWithDenseSampling) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  config::ObstacleConfig box = Box(0.2, -0.1, 1.0, 0.4);
  box.theta = 0.7;
  config::ObstacleConfig disc;
  disc.type = config::ObstacleType::kDisc;
  disc.x = -0.3, disc.y = 0.4, disc.radius = 0.35;
  config::ObstacleConfig wall;
  wall.type = config::ObstacleType::kWall;
  wall.from = {-1.0, -1.0}, wall.to = {1.0, 0.5}, wall.thickness = 0.1;
  for (const config::ObstacleConfig& o : {box, disc, wall}) {
    const FloorShape shape = ShapeOfObstacle(o);
    // Inside test by sampling the shape's own definition.
    const auto inside = [&](const Eigen::Vector2d& p) {
      Eigen::Vector2d nearest;
      return NearestPoint(shape, p, &nearest) == 0.0;
    };
    for (int trial = 0; trial < 300; ++trial) {
      const Eigen::Vector2d a(u(rng), u(rng)), b(u(rng), u(rng));
      bool sampled = false;
      for (int k = 0; k <= 4000 && !sampled; ++k) sampled = inside(a + (b - a) * (k / 4000.0));
      // A dense sampling can miss a grazing touch (a chord shorter than one
      // step, 1/4000 of the segment): only the sampled hits must agree.
      if (sampled) {
        EXPECT_TRUE(SegmentMeets(shape, a, b)) << trial;
      }
      // The nearest point: no sampled point of the shape's boundary nearer.
      Eigen::Vector2d nearest;
      const double distance = NearestPoint(shape, a, &nearest);
      EXPECT_NEAR(distance, (a - nearest).norm(), 1e-12);
      if (distance > 0.0) {
        EXPECT_NEAR(0.0, [&] {
          Eigen::Vector2d n2;
          return NearestPoint(shape, nearest, &n2);
        }(), 1e-9) << "the nearest point lies on the shape";
        for (int k = 0; k < 200; ++k) {
          const double angle = 2 * kPi * k / 200;
          const Eigen::Vector2d probe = nearest + 0.02 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
          if (inside(probe)) {
            EXPECT_GE((a - probe).norm(), distance - 1e-9);
          }
        }
      }
    }
    // A segment wholly inside meets the shape; one far away does not.
    Eigen::Vector2d centre = o.type == config::ObstacleType::kWall ? Eigen::Vector2d(0.0, -0.25)
                                                                  : Eigen::Vector2d(o.x, o.y);
    EXPECT_TRUE(SegmentMeets(shape, centre, centre + Eigen::Vector2d(0.01, 0.0)));
    EXPECT_FALSE(SegmentMeets(shape, {5.0, 5.0}, {6.0, 5.0}));
  }
}

TEST(FloorGeometry, ShapeDistanceOfRectangles) {
  const FloorShape a = RectangleAt({0, 0, 0}, 0.5, 0.3);
  EXPECT_NEAR(0.5, ShapeDistance(a, RectangleAt({1.0, 0, 0}, 0.5, 0.3)), 1e-12);
  EXPECT_NEAR(0.0, ShapeDistance(a, RectangleAt({0.4, 0.1, 0.5}, 0.5, 0.3)), 1e-12);
  // Corner to corner, rotated 45°: the corner (0.25, 0.15) to the diamond's tip.
  const FloorShape diamond = RectangleAt({1.0, 0.15, kPi / 4}, 0.2, 0.2);
  EXPECT_NEAR(1.0 - 0.25 - 0.1 * std::sqrt(2.0), ShapeDistance(a, diamond), 1e-9);
}

// ----------------------------------------------------------- the sensor

TEST(GeometricSensor, SeesTeammatesInRangeWithTheirTrueBearingAndRange) {
  config::ScenarioConfig s = Scenario(3);
  GeometricSensor sensor(s);
  // R1 at the origin facing +y; R2 1 m ahead (its +y), R3 5 m away: out of reach.
  sensor.Update({{{0, 0, kPi / 2}, {0, 1.0, 0}, {5.0, 0, 0}}, {}});
  const Reading r = SenseOnce(sensor, 1);
  ASSERT_TRUE(r.seen);
  ASSERT_EQ(1, r.detections.num_detections);
  const omniform_msgs::detection_t* d = Of(r, 2);
  ASSERT_NE(nullptr, d);
  EXPECT_NEAR(0.0, d->bearing, 1e-12);
  EXPECT_NEAR(1.0, d->range, 1e-12);
  EXPECT_EQ(1, d->color);  // green, the second colour
  EXPECT_GT(d->range_sigma, 0.0);
  EXPECT_GT(d->bearing_sigma, 0.0);
  EXPECT_EQ(nullptr, Of(r, 3)) << "beyond max_range (" << sensor.Params().max_range << " m)";
  // R2 sees R1 behind it, at bearing π/2 − π... R2 faces +x: R1 is at −y, bearing −π/2.
  const Reading r2 = SenseOnce(sensor, 2);
  ASSERT_NE(nullptr, Of(r2, 1));
  EXPECT_NEAR(-kPi / 2, Of(r2, 1)->bearing, 1e-12);
}

TEST(GeometricSensor, ObstaclesAndNearerCollarsHideTeammates) {
  config::ScenarioConfig s = Scenario(4);
  s.obstacles.push_back(Box(1.0, 0.0, 0.2, 0.4));  // between R1 and R2
  GeometricSensor sensor(s);
  // R2 behind the box; R3 2 m along +y with R4's collar right on the line at 1 m;
  // R4 itself seen.
  sensor.Update({{{0, 0, 0}, {2.0, 0, 0}, {0, 2.0, 0}, {0.05, 1.0, 0}}, {}});
  const Reading r = SenseOnce(sensor, 1);
  EXPECT_EQ(nullptr, Of(r, 2)) << "behind an obstacle";
  EXPECT_EQ(nullptr, Of(r, 3)) << "behind R4's collar (5 cm off the line, collar radius 0.10 m)";
  EXPECT_NE(nullptr, Of(r, 4));
  // Moved 0.3 m aside, R4's collar no longer hides R3.
  sensor.Update({{{0, 0, 0}, {2.0, 0, 0}, {0, 2.0, 0}, {0.3, 1.0, 0}}, {}});
  EXPECT_NE(nullptr, Of(SenseOnce(sensor, 1), 3));
}

// The sensor skips the collars that cannot hide a teammate (farther than
// it, or off its line of sight by more than their radius) before the exact
// test: on crowded random scenes, with collars grazing the line to within
// 1e-12 m and robots on top of each other, it hides exactly the teammates
// the definition (a nearer collar within its radius of the line) hides,
// and reports the very same numbers.
TEST(GeometricSensor, HidesExactlyWhatANearerCollarCoversOnCrowdedScenes) {
  constexpr int kRobots = 120;
  config::ScenarioConfig s = Scenario(0);
  for (int r = 1; r <= kRobots; ++r) {
    config::RobotConfig robot;
    robot.id = r;
    robot.color = s.colors[static_cast<size_t>(r - 1) % s.colors.size()].name;
    robot.collar.radius = 0.05 + 0.1 * ((r * 37) % 11) / 10.0;  // 5 to 15 cm
    s.robots.push_back(robot);
  }
  GeometricSensor sensor(s);
  const config::GeometricSensingParams& p = sensor.Params();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-4.0, 4.0), angle(-kPi, kPi), unit(0.0, 1.0);
  int hidden_total = 0, grazing_total = 0;
  for (int scene = 0; scene < 40; ++scene) {
    SensedWorld world;
    for (int r = 0; r < kRobots; ++r) world.robots.push_back({coordinate(rng), coordinate(rng), angle(rng)});
    // Robots put on the line from robot 1 to another, at their collar
    // radius from it (± 1e-12 m), and one on top of robot 8.
    const controllers::Pose& from = world.robots[0];
    for (int r = 1; r < 20; ++r) {
      const controllers::Pose& to = world.robots[static_cast<size_t>(r)];
      const double dx = to.x - from.x, dy = to.y - from.y, length = std::hypot(dx, dy);
      if (!(length > 0.0)) continue;
      const size_t grazer = static_cast<size_t>(20 + r);
      const double offset = s.robots[grazer].collar.radius + (r % 3 - 1) * 1e-12;
      const double along = unit(rng);
      world.robots[grazer].x = from.x + along * dx - offset * dy / length;
      world.robots[grazer].y = from.y + along * dy + offset * dx / length;
      ++grazing_total;
    }
    world.robots[40].x = world.robots[7].x + 1e-3, world.robots[40].y = world.robots[7].y;
    sensor.Update(world);
    for (int observer = 1; observer <= kRobots; observer += 7) {
      const controllers::Pose& at = world.robots[static_cast<size_t>(observer - 1)];
      const Eigen::Vector2d a(at.x, at.y);
      // The definition, every pair.
      std::vector<int> visible;
      for (int k = 1; k <= kRobots; ++k) {
        if (k == observer) continue;
        const Eigen::Vector2d b(world.robots[static_cast<size_t>(k - 1)].x, world.robots[static_cast<size_t>(k - 1)].y);
        const double range = (b - a).norm();
        if (range < p.min_range || range > p.max_range) continue;
        bool hidden = false;
        for (int o = 1; o <= kRobots && !hidden; ++o) {
          if (o == observer || o == k) continue;
          const Eigen::Vector2d c(world.robots[static_cast<size_t>(o - 1)].x,
                                  world.robots[static_cast<size_t>(o - 1)].y);
          if ((c - a).norm() >= range) continue;
          const double t = std::clamp((c - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
          hidden = (c - (a + t * (b - a))).norm() < s.robots[static_cast<size_t>(o - 1)].collar.radius;
        }
        if (hidden) {
          ++hidden_total;
        } else {
          visible.push_back(k);
        }
      }
      const Reading reading = SenseOnce(sensor, observer);
      std::vector<int> seen;
      for (const auto& d : reading.detections.detections) {
        seen.push_back(d.teammate);
        const Eigen::Vector2d b(world.robots[static_cast<size_t>(d.teammate - 1)].x,
                                world.robots[static_cast<size_t>(d.teammate - 1)].y);
        EXPECT_EQ((b - a).norm(), d.range) << "scene " << scene << ", R" << observer << " sees R" << d.teammate;
      }
      EXPECT_EQ(visible, seen) << "scene " << scene << ", observer R" << observer;
    }
  }
  EXPECT_GT(hidden_total, 1000) << "the scenes hide teammates";
  EXPECT_GT(grazing_total, 500);
}

TEST(GeometricSensor, ReportsTheNearestObstacleAndFlagsContactAsTheDetectorDoes) {
  config::ScenarioConfig s = Scenario(2);
  s.obstacles.push_back(Box(1.5, 0.0, 0.2, 1.0));  // face at x = 1.4
  config::ObjectConfig carried;
  carried.x = 0.5, carried.length = 0.2, carried.width = 0.2, carried.carried = true;
  s.objects.push_back(carried);
  GeometricSensor sensor(s);
  sensor.Update({{{0, 0, 0}, {-1.0, 0, 0}}, {{0.5, 0.0, 0.0}}});
  Reading r = SenseOnce(sensor, 1);
  ASSERT_TRUE(r.obstacle.valid);
  EXPECT_NEAR(1.4, r.obstacle.distance, 1e-12) << "the carried box in front is not an obstacle";
  EXPECT_NEAR(0.0, r.obstacle.direction, 1e-12);
  EXPECT_FALSE(r.obstacle.collision);
  // The truck's bumper (0.25 m ahead of its centre) 4 cm from the face: contact (margin 5 cm).
  sensor.Update({{{1.11, 0, 0}, {-1.0, 0, 0}}, {{0.5, 0.0, 0.0}}});
  r = SenseOnce(sensor, 1);
  EXPECT_TRUE(r.obstacle.collision);
  EXPECT_NEAR(0.29, r.obstacle.distance, 1e-9);
  // 3 m from everything: no obstacle in range.
  sensor.Update({{{-3.0, 3.0, 0}, {-1.0, 0, 0}}, {{0.5, 0.0, 0.0}}});
  r = SenseOnce(sensor, 1);
  EXPECT_FALSE(r.obstacle.valid);
  EXPECT_FALSE(r.obstacle.collision);
  // An object not carried is an obstacle.
  s.objects[0].carried = false;
  GeometricSensor uncarried(s);
  uncarried.Update({{{0, 0, 0}, {-1.0, 0, 0}}, {{0.5, 0.0, 0.0}}});
  EXPECT_NEAR(0.4, SenseOnce(uncarried, 1).obstacle.distance, 1e-12);
}

TEST(GeometricSensor, NoiseFollowsTheModelAndFramesAreLostAtTheConfiguredRate) {
  config::ScenarioConfig s = Scenario(2);
  s.sensing.corruption_fraction = 0.2;
  s.sensing.geometric.bearing_sigma = {0.01, 0.005};
  s.sensing.geometric.range_sigma = {0.01, 0.02};
  s.sensing.geometric.detection_probability = 0.9;
  GeometricSensor sensor(s);
  constexpr double kRange = 2.0;
  sensor.Update({{{0, 0, 0}, {kRange, 0, 0}}, {}});
  constexpr int kTicks = 20000;
  int lost = 0, detected = 0;
  double sum_b = 0, sum_bb = 0, sum_r = 0, sum_rr = 0;
  for (int64_t tick = 0; tick < kTicks; ++tick) {
    const Reading r = SenseOnce(sensor, 1, tick, /*noise=*/true);
    if (!r.seen) {
      ++lost;
      EXPECT_TRUE(r.detections.frame_rejected);
      EXPECT_EQ(0, r.detections.num_detections);
      continue;
    }
    const omniform_msgs::detection_t* d = Of(r, 2);
    if (d == nullptr) continue;
    ++detected;
    sum_b += d->bearing, sum_bb += d->bearing * d->bearing;
    const double e = d->range - kRange;
    sum_r += e, sum_rr += e * e;
    EXPECT_NEAR(0.01 + 0.005 * kRange, d->bearing_sigma, 1e-12) << "the model's σ, reported";
  }
  // Binomial: 3σ bands.
  const double p_lost = static_cast<double>(lost) / kTicks;
  EXPECT_NEAR(0.2, p_lost, 3 * std::sqrt(0.2 * 0.8 / kTicks));
  const int seen = kTicks - lost;
  EXPECT_NEAR(0.9, static_cast<double>(detected) / seen, 3 * std::sqrt(0.9 * 0.1 / seen));
  // σ estimates from ~14 000 samples: relative error 1/sqrt(2N) ≈ 0.6 %; 5 % bound.
  const double sd_b = std::sqrt(sum_bb / detected - std::pow(sum_b / detected, 2));
  const double sd_r = std::sqrt(sum_rr / detected - std::pow(sum_r / detected, 2));
  EXPECT_NEAR(0.01 + 0.005 * kRange, sd_b, 0.05 * (0.01 + 0.005 * kRange));
  EXPECT_NEAR(0.01 + 0.02 * kRange * kRange, sd_r, 0.05 * (0.01 + 0.02 * kRange * kRange));
  EXPECT_NEAR(0.0, sum_b / detected, 4 * sd_b / std::sqrt(detected)) << "unbiased";
}

TEST(GeometricSensor, ARobotsReadingsDoNotDependOnWhoElseIsSensedOrInWhatOrder) {
  config::ScenarioConfig s = Scenario(3);
  s.sensing.corruption_fraction = 0.3;
  GeometricSensor a(s), b(s);
  const SensedWorld world{{{0, 0, 0}, {1.0, 0.2, 0}, {-0.5, 1.0, 1.0}}, {}};
  a.Update(world);
  b.Update(world);
  const Reading a3 = SenseOnce(a, 3, 42, true);
  SenseOnce(b, 1, 42, true);
  SenseOnce(b, 2, 42, true);
  const Reading b3 = SenseOnce(b, 3, 42, true);
  ASSERT_EQ(a3.seen, b3.seen);
  ASSERT_EQ(a3.detections.num_detections, b3.detections.num_detections);
  for (int k = 0; k < a3.detections.num_detections; ++k) {
    EXPECT_EQ(a3.detections.detections[static_cast<size_t>(k)].bearing,
              b3.detections.detections[static_cast<size_t>(k)].bearing);
    EXPECT_EQ(a3.detections.detections[static_cast<size_t>(k)].range,
              b3.detections.detections[static_cast<size_t>(k)].range);
  }
  // Another tick, other draws.
  const Reading a3_next = SenseOnce(a, 3, 43, true);
  if (a3.seen && a3_next.seen && a3.detections.num_detections > 0 && a3_next.detections.num_detections > 0) {
    EXPECT_NE(a3.detections.detections[0].range, a3_next.detections.detections[0].range);
  }
}

TEST(GeometricSensor, RefusesAWorldOfAnotherSizeAndAnUnknownRobot) {
  GeometricSensor sensor(Scenario(2));
  EXPECT_THROW(sensor.Update({{{0, 0, 0}}, {}}), std::invalid_argument);
  sensor.Update({{{0, 0, 0}, {1, 0, 0}}, {}});
  omniform_msgs::detections_t d;
  omniform_msgs::obstacle_t o;
  EXPECT_THROW(sensor.Sense(3, 0, &d, &o), std::invalid_argument);
  config::ScenarioConfig bad = Scenario(2);
  bad.sensing.geometric.detection_probability = 1.5;
  EXPECT_THROW(GeometricSensor{bad}, std::invalid_argument);
  // A robot whose pose is not finite is neither seen nor a crash.
  sensor.Update({{{0, 0, 0}, {std::nan(""), 0, 0}}, {}});
  EXPECT_EQ(nullptr, Of(SenseOnce(sensor, 1), 2));
}

// -------------------------------------------------------------- the fit

TEST(SensingFit, RecoversAKnownModelFromItsSamplesDespiteOutliers) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> range(0.5, 3.5);
  SensingFitter fitter;
  for (int k = 0; k < 40000; ++k) {
    const double rho = range(rng);
    double eb = (0.002 + 0.001 * rho) * n(rng);
    const double er = (0.001 + 0.004 * rho * rho) * n(rng);
    if (k % 50 == 0) eb += 0.5;  // 2 % of the detections associated with the wrong blob
    fitter.AddDetection(rho, eb, er);
    fitter.AddInView(rho, k % 20 != 0);
  }
  for (int k = 0; k < 2000; ++k) fitter.AddInView(4.5 + 0.4 * k / 2000.0, k % 10 == 0);  // out of reach
  for (int k = 0; k < 5000; ++k) fitter.AddObstacle(0.01 * n(rng) + (k % 40 == 0 ? 1.0 : 0.0));
  config::GeometricSensingParams start;
  start.max_range = 3.0;
  const SensingFit fit = fitter.Fit(start);
  // The per-bin σ of ~2 600 samples is within ~2 % (MAD: 1.65/sqrt(2N)); the
  // line through 12 bins tighter. Bounds: 15 % of each coefficient's share.
  EXPECT_NEAR(0.002, fit.params.bearing_sigma[0], 0.0006);
  EXPECT_NEAR(0.001, fit.params.bearing_sigma[1], 0.0002);
  EXPECT_NEAR(0.001, fit.params.range_sigma[0], 0.0015);
  EXPECT_NEAR(0.004, fit.params.range_sigma[1], 0.0004);
  EXPECT_NEAR(0.95, fit.params.detection_probability, 0.005);
  EXPECT_NEAR(0.01, fit.params.obstacle_sigma, 0.0008);
  EXPECT_GE(fit.params.max_range, 3.4) << "detections reach 3.5 m";
  EXPECT_LE(fit.params.max_range, 4.5) << "and end before 4.5 m";
}

TEST(SensingFit, WritesTheModelIntoAScenarioFileKeepingEveryOtherLine) {
  config::GeometricSensingParams p;
  p.bearing_sigma = {0.001, 0.0002};
  const std::string block = "name: x\n# a comment\nsensing:\n  corruption_fraction: 0.1  # kept\n\nreport:\n  settle_s: 5\n";
  const std::string added = WriteGeometricSensing(block, p);
  EXPECT_NE(std::string::npos, added.find("  corruption_fraction: 0.1  # kept\n  geometric: {max_range_m:"));
  EXPECT_NE(std::string::npos, added.find("# a comment\n"));
  EXPECT_NE(std::string::npos, added.find("\nreport:\n  settle_s: 5\n"));
  // Written again: replaced, not added twice; a block-map entry replaced whole.
  const std::string again = WriteGeometricSensing(added, p);
  EXPECT_EQ(added, again);
  const std::string nested = "sensing:\n  geometric:\n    max_range_m: 2\n    obstacle_sigma_m: 0.1\n  pixel_noise: 2\n";
  const std::string replaced = WriteGeometricSensing(nested, p);
  EXPECT_EQ(std::string::npos, replaced.find("max_range_m: 2\n"));
  EXPECT_NE(std::string::npos, replaced.find("\n  pixel_noise: 2\n"));
  // Absent: appended; inline: refused.
  EXPECT_NE(std::string::npos, WriteGeometricSensing("name: x\n", p).find("\nsensing:\n  geometric: {"));
  EXPECT_THROW(WriteGeometricSensing("sensing: {pixel_noise: 2}\n", p), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::sim
