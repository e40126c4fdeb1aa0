// LeaderEkf (§V-A): model derivatives and Jacobians against numerical
// differentiation, the paper's circle experiment (accuracy, missing frames),
// consistency over 50 seeded runs (NEES), and the unhappy paths.
#include "omniform/estimators/leader_ekf.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "omniform/estimators/angles.h"

namespace omniform::estimators {
namespace {

using Vector = LeaderEkf::Vector;
using Matrix = LeaderEkf::Matrix;

constexpr double kDt = 0.05;  // ΔT of §V-A

struct Pose {
  double x = 0, y = 0, theta = 0;
};

// Eq. 1 integrated exactly in the world frame for velocities held over dt
// (written independently of the filter's arc formulas).
Pose ExactStep(const Pose& p, double v, double omega, double dt) {
  Pose next;
  if (std::abs(omega) < 1e-12) {
    next.x = p.x + v * dt * std::cos(p.theta);
    next.y = p.y + v * dt * std::sin(p.theta);
  } else {
    next.x = p.x + v / omega * (std::sin(p.theta + omega * dt) - std::sin(p.theta));
    next.y = p.y - v / omega * (std::cos(p.theta + omega * dt) - std::cos(p.theta));
  }
  next.theta = p.theta + omega * dt;
  return next;
}

// The relative state of the header from world poses (eq. 25 without π/2).
Vector RelativeState(const Pose& leader, const Pose& follower, double v_i, double omega_i) {
  Vector x;
  x << std::hypot(leader.x - follower.x, leader.y - follower.y),
      WrapAngle(std::atan2(leader.y - follower.y, leader.x - follower.x) - follower.theta),
      WrapAngle(leader.theta - follower.theta), v_i, omega_i;
  return x;
}

Vector StateDifference(const Vector& a, const Vector& b) {
  Vector d = a - b;
  d(LeaderEkf::kBeta) = WrapAngle(d(LeaderEkf::kBeta));
  d(LeaderEkf::kRelativeHeading) = WrapAngle(d(LeaderEkf::kRelativeHeading));
  return d;
}

// ---- model and Jacobians

TEST(LeaderEkf, RelativeKinematicsMatchDifferentiatedWorldMotion) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose leader{uniform(rng), uniform(rng), 3 * uniform(rng)};
    const Pose follower{uniform(rng) + 2.5, uniform(rng), 3 * uniform(rng)};
    const double v_i = 0.8 * uniform(rng), omega_i = uniform(rng), v_j = 0.8 * uniform(rng), omega_j = uniform(rng);
    const double h = 1e-5;
    const Vector ahead = RelativeState(ExactStep(leader, v_i, omega_i, h), ExactStep(follower, v_j, omega_j, h), v_i,
                                       omega_i);
    const Vector behind = RelativeState(ExactStep(leader, v_i, omega_i, -h), ExactStep(follower, v_j, omega_j, -h),
                                        v_i, omega_i);
    const Vector numeric = StateDifference(ahead, behind) / (2 * h);
    const Vector analytic =
        LeaderEkf::RelativeKinematics(RelativeState(leader, follower, v_i, omega_i), {v_j, omega_j});
    // Central differences: truncation O(h²·|f'''|) ≈ 1e-10, rounding ≈ 1e-16/h ≈ 1e-11.
    EXPECT_LT((numeric - analytic).cwiseAbs().maxCoeff(), 1e-7) << "trial " << trial;
  }
}

TEST(LeaderEkf, TransitionIsExactForHeldVelocities) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose leader{uniform(rng), uniform(rng), 3 * uniform(rng)};
    const Pose follower{uniform(rng) + 2.5, uniform(rng), 3 * uniform(rng)};
    // Every fourth trial uses turn rates inside the series branch (|ωΔT| < 1e-2).
    const double scale = trial % 4 == 0 ? 1e-3 : 1.0;
    const double v_i = uniform(rng), omega_i = scale * 2 * uniform(rng);
    const double v_j = uniform(rng), omega_j = scale * 2 * uniform(rng);
    const double dt = trial % 2 == 0 ? kDt : 0.3;
    const Vector predicted =
        LeaderEkf::Transition(RelativeState(leader, follower, v_i, omega_i), {v_j, omega_j}, dt);
    const Vector exact = RelativeState(ExactStep(leader, v_i, omega_i, dt), ExactStep(follower, v_j, omega_j, dt),
                                       v_i, omega_i);
    // The world-frame reference v/ω·(sin(θ + ωΔT) − sin θ) cancels for small
    // ω: about 1e-16·v/ω ≈ 1e-13 of rounding, hence 1e-11.
    EXPECT_LT(StateDifference(predicted, exact).cwiseAbs().maxCoeff(), 1e-11) << "trial " << trial;
  }
}

TEST(LeaderEkf, TransitionTendsToTheContinuousModel) {
  Vector x;
  x << 0.6, 0.2, 0.5, 0.4, 0.38;
  const FollowerCommand u{0.35, -0.2};
  const double h = 1e-6;
  const Vector rate = StateDifference(LeaderEkf::Transition(x, u, h), x) / h;
  // Forward difference: error O(h·|f'|) ≈ 1e-6.
  EXPECT_LT((rate - LeaderEkf::RelativeKinematics(x, u)).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(LeaderEkf, JacobiansMatchNumericalDifferentiation) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  double worst_state = 0, worst_input = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double scale = trial % 3 == 0 ? 1e-3 : 1.0;  // a third in the series branch
    Vector x;
    x << 0.3 + 1.5 * (uniform(rng) + 1), 3 * uniform(rng), 3 * uniform(rng), uniform(rng), scale * 2 * uniform(rng);
    const FollowerCommand u{uniform(rng), scale * 2 * uniform(rng)};
    const double dt = trial % 2 == 0 ? kDt : 0.2;
    Matrix F;
    LeaderEkf::InputMatrix G;
    LeaderEkf::Transition(x, u, dt, &F, &G);
    const double h = 1e-6;
    for (int c = 0; c < LeaderEkf::kStateSize; ++c) {
      Vector up = x, down = x;
      up(c) += h;
      down(c) -= h;
      const Vector column =
          StateDifference(LeaderEkf::Transition(up, u, dt), LeaderEkf::Transition(down, u, dt)) / (2 * h);
      worst_state = std::max(worst_state, (column - F.col(c)).cwiseAbs().maxCoeff());
    }
    for (int c = 0; c < 2; ++c) {
      FollowerCommand up = u, down = u;
      (c == 0 ? up.v : up.omega) += h;
      (c == 0 ? down.v : down.omega) -= h;
      const Vector column =
          StateDifference(LeaderEkf::Transition(x, up, dt), LeaderEkf::Transition(x, down, dt)) / (2 * h);
      worst_input = std::max(worst_input, (column - G.col(c)).cwiseAbs().maxCoeff());
    }
  }
  // Central differences with h = 1e-6 on O(1) functions: error below 1e-8;
  // a wrong term in a Jacobian is off by O(dt) ≥ 1e-2.
  EXPECT_LT(worst_state, 1e-7);
  EXPECT_LT(worst_input, 1e-7);
}

TEST(LeaderEkf, MeasurementJacobianMatchesNumericalDifferentiation) {
  Vector x;
  x << 0.7, -2.0, 1.0, 0.3, 0.1;
  const double h = 1e-6;
  for (int c = 0; c < LeaderEkf::kStateSize; ++c) {
    Vector up = x, down = x;
    up(c) += h;
    down(c) -= h;
    const Eigen::Vector2d column =
        (LeaderEkf::MeasurementModel(up) - LeaderEkf::MeasurementModel(down)) / (2 * h);
    EXPECT_LT((column - LeaderEkf::MeasurementJacobian().col(c)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// ---- the paper's experiment (§VI, Figs. 16–17): leader on a circle of radius
// 1.05 m at 0.4 m/s; the follower keeps about 0.6 m behind it (ψ = 180°).

constexpr double kLeaderSpeed = 0.4;
constexpr double kLeaderTurnRate = 0.4 / 1.05;
constexpr double kBearingSigma = 0.75 * kPi / 180;  // 0.75°
constexpr double kRangeSigmaFraction = 0.04;       // 4 % of the range

// An exact follower law: the follower's off-axis point (d = 0.1 m ahead of its
// axle) tracks the point 0.5 m behind the leader, with feed-forward of that
// point's velocity and gain 1/s; the centre separation settles near 0.6 m.
FollowerCommand FollowerLaw(const Pose& leader, double v_i, double omega_i, const Pose& follower) {
  const double behind = 0.5, d = 0.1, gain = 1.0;
  const double target_x = leader.x - behind * std::cos(leader.theta);
  const double target_y = leader.y - behind * std::sin(leader.theta);
  const double target_vx = v_i * std::cos(leader.theta) - behind * omega_i * -std::sin(leader.theta);
  const double target_vy = v_i * std::sin(leader.theta) - behind * omega_i * std::cos(leader.theta);
  const double point_x = follower.x + d * std::cos(follower.theta);
  const double point_y = follower.y + d * std::sin(follower.theta);
  const double vx = target_vx + gain * (target_x - point_x), vy = target_vy + gain * (target_y - point_y);
  const double c = std::cos(follower.theta), s = std::sin(follower.theta);
  return {c * vx + s * vy, (-s * vx + c * vy) / d};
}

RangeBearing Measure(const Pose& leader, const Pose& follower, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Vector truth = RelativeState(leader, follower, 0, 0);
  RangeBearing m;
  m.range_sigma = kRangeSigmaFraction * truth(LeaderEkf::kRho);
  m.bearing_sigma = kBearingSigma;
  m.range = truth(LeaderEkf::kRho) + m.range_sigma * normal(rng);
  m.bearing = WrapAngle(truth(LeaderEkf::kBeta) + m.bearing_sigma * normal(rng));
  return m;
}

struct CircleErrors {
  double speed_error_mean = 0;      // mean |v̂ − v| / v after 5 s
  double turn_rate_error_mean = 0;  // mean |ω̂ − ω| / ω after 5 s
  double range_error_mean = 0;      // mean |ρ̂ − ρ| / ρ after 5 s
};

CircleErrors RunCircle(unsigned seed, double missing_fraction, double duration = 30.0) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution missing(missing_fraction);
  LeaderEkf ekf;  // default parameters, initialized from the first measurement
  Pose leader{1.05, 0.0, kPi / 2};
  Pose follower{1.05 + 0.3, -0.75, kPi / 2 - 0.3};  // off the steady state: a transient to converge from
  FollowerCommand command{};
  CircleErrors errors;
  int samples = 0;
  const int steps = static_cast<int>(duration / kDt);
  for (int k = 0; k <= steps; ++k) {
    const bool seen = !missing(rng);
    const RangeBearing measurement = Measure(leader, follower, rng);
    ekf.Step(k == 0 ? 0.0 : kDt, command, seen ? &measurement : nullptr);
    if (k * kDt >= 5.0) {
      const Vector truth = RelativeState(leader, follower, kLeaderSpeed, kLeaderTurnRate);
      errors.speed_error_mean += std::abs(ekf.mean()(LeaderEkf::kLeaderSpeed) - kLeaderSpeed) / kLeaderSpeed;
      errors.turn_rate_error_mean +=
          std::abs(ekf.mean()(LeaderEkf::kLeaderTurnRate) - kLeaderTurnRate) / kLeaderTurnRate;
      errors.range_error_mean += std::abs(ekf.mean()(LeaderEkf::kRho) - truth(0)) / truth(0);
      ++samples;
    }
    command = FollowerLaw(leader, kLeaderSpeed, kLeaderTurnRate, follower);
    leader = ExactStep(leader, kLeaderSpeed, kLeaderTurnRate, kDt);
    follower = ExactStep(follower, command.v, command.omega, kDt);
  }
  errors.speed_error_mean /= samples;
  errors.turn_rate_error_mean /= samples;
  errors.range_error_mean /= samples;
  return errors;
}

TEST(LeaderEkf, EstimatesTheLeadersVelocityOnThePapersCircle) {
  // Mean over 10 seeds so that one lucky noise draw cannot pass the test.
  CircleErrors mean;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const CircleErrors e = RunCircle(seed, 0.0);
    mean.speed_error_mean += e.speed_error_mean / 10;
    mean.turn_rate_error_mean += e.turn_rate_error_mean / 10;
    mean.range_error_mean += e.range_error_mean / 10;
  }
  std::printf("circle, all frames: mean |v err| %.2f %%, |omega err| %.2f %%, |rho err| %.2f %%\n",
              100 * mean.speed_error_mean, 100 * mean.turn_rate_error_mean, 100 * mean.range_error_mean);
  EXPECT_LE(mean.speed_error_mean, 0.05);      // the bound
  EXPECT_LE(mean.turn_rate_error_mean, 0.05);  // the bound
  EXPECT_LE(mean.range_error_mean, kRangeSigmaFraction);  // filtering beats one raw range
}

TEST(LeaderEkf, ConvergesWithTwentyPercentOfMeasurementsMissing) {
  CircleErrors mean;
  for (unsigned seed = 101; seed <= 110; ++seed) {
    const CircleErrors e = RunCircle(seed, 0.2);
    mean.speed_error_mean += e.speed_error_mean / 10;
    mean.turn_rate_error_mean += e.turn_rate_error_mean / 10;
  }
  std::printf("circle, 20 %% missing: mean |v err| %.2f %%, |omega err| %.2f %%\n", 100 * mean.speed_error_mean,
              100 * mean.turn_rate_error_mean);
  EXPECT_LE(mean.speed_error_mean, 0.05);
  EXPECT_LE(mean.turn_rate_error_mean, 0.05);
}

// Wilson–Hilferty approximation of the chi-square quantile (relative error
// below 1e-3 for k ≥ 100).
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

TEST(LeaderEkf, IsConsistentOverFiftySeededRuns) {
  // Truth drawn from the filter's own model: the leader's velocities random-
  // walk with the configured accelerations, the follower executes its command
  // with the configured errors, the initial estimate is drawn from P₀. The
  // average NEES of a consistent filter is then χ²(N·n)/N distributed at each
  // step (Bar-Shalom, Estimation with Applications to Tracking, §5.4).
  // A slippery follower (executed velocities 0.05 m/s, 0.1 rad/s off the
  // command) so that the input-noise term of Q matters and is checked too.
  LeaderEkfParams params;
  params.follower_speed_sigma = 0.05;
  params.follower_turn_rate_sigma = 0.1;
  // The truth is the filter's random-walk model, not a car: no car-like
  // feasible set (the loop test, leader_ekf_loop_test.cc, has the trucks).
  params.min_leader_speed = -params.max_leader_speed;
  params.max_leader_curvature = 1e3;
  constexpr int kRuns = 50, kSteps = 300;
  std::vector<double> nees_sum(kSteps, 0.0);
  int gated = 0;
  for (int run = 0; run < kRuns; ++run) {
    std::mt19937 rng(1000 + static_cast<unsigned>(run));
    std::normal_distribution<double> normal(0.0, 1.0);
    Pose leader{1.05, 0.0, kPi / 2};
    Pose follower{1.05, -0.6, kPi / 2 - 0.3};
    double v_i = kLeaderSpeed, omega_i = kLeaderTurnRate;
    LeaderEkf ekf(params);
    const Vector truth0 = RelativeState(leader, follower, v_i, omega_i);
    Matrix P0 = Matrix::Zero();
    P0.diagonal() << std::pow(kRangeSigmaFraction * truth0(0), 2), std::pow(kBearingSigma, 2), 0.2 * 0.2, 0.1 * 0.1,
        0.1 * 0.1;
    Vector draw;
    for (int c = 0; c < 5; ++c) draw(c) = normal(rng);
    ekf.Reset(truth0 + Matrix(P0.llt().matrixL()) * draw, P0);
    for (int k = 0; k < kSteps; ++k) {
      const FollowerCommand command = FollowerLaw(leader, v_i, omega_i, follower);
      leader = ExactStep(leader, v_i, omega_i, kDt);
      follower = ExactStep(follower, command.v + params.follower_speed_sigma * normal(rng),
                           command.omega + params.follower_turn_rate_sigma * normal(rng), kDt);
      v_i += params.leader_acceleration_sigma * std::sqrt(kDt) * normal(rng);
      omega_i += params.leader_angular_acceleration_sigma * std::sqrt(kDt) * normal(rng);
      const RangeBearing measurement = Measure(leader, follower, rng);
      const LeaderEkfStep report = ekf.Step(kDt, command, &measurement);
      // The 99.9 % gate rejects about one good measurement in a thousand.
      if (report.measurement == MeasurementOutcome::kGated) ++gated;
      const Vector error = StateDifference(RelativeState(leader, follower, v_i, omega_i), ekf.mean());
      nees_sum[static_cast<size_t>(k)] += error.dot(ekf.covariance().ldlt().solve(error));
    }
  }
  const double low = ChiSquareQuantile(kRuns * 5.0, -1.959964) / kRuns;
  const double high = ChiSquareQuantile(kRuns * 5.0, 1.959964) / kRuns;
  int inside = 0;
  double mean_nees = 0;
  for (double sum : nees_sum) {
    const double average = sum / kRuns;
    mean_nees += average / kSteps;
    if (average >= low && average <= high) ++inside;
  }
  const double fraction = static_cast<double>(inside) / kSteps;
  std::printf("NEES: band [%.2f, %.2f], time-mean %.2f (n = 5), %.1f %% of steps inside, %d of %d gated\n", low,
              high, mean_nees, 100 * fraction, gated, kRuns * kSteps);
  EXPECT_LT(gated, kRuns * kSteps / 200);  // 0.1 % expected; 0.5 % would mean an inconsistent S
  // 95 % of the steps should fall inside; 90 % allows for the steps being
  // correlated and for the EKF's linearization (an inconsistent filter —
  // e.g. Q without the input term, or a wrong Jacobian — falls far below).
  EXPECT_GE(fraction, 0.90);
  EXPECT_GT(mean_nees, low);
  EXPECT_LT(mean_nees, high);
}

// ---- the relative heading measured (leader_ekf.h; §V-B pair-wise)

TEST(LeaderEkf, AHeadingMeasurementFixesPhiFromTheFirstFrameAndOutvotesTheMirror) {
  // The leader stands still: no motion tells its heading. Range-bearing
  // alone leaves φ at its prior; with the heading it is known at once.
  const double phi = 2.0;
  const RangeBearing seen{1.0, 0.3, 0.04, kBearingSigma};
  const HeadingMeasurement heading{phi, std::sqrt(2.0) * kBearingSigma};
  LeaderEkf alone, with_heading;
  for (int k = 0; k < 20; ++k) {
    alone.Step(k == 0 ? 0.0 : kDt, {}, &seen);
    const LeaderEkfStep report = with_heading.Step(k == 0 ? 0.0 : kDt, {}, &seen, &heading);
    EXPECT_EQ(report.heading, k == 0 ? MeasurementOutcome::kInitialized : MeasurementOutcome::kAccepted);
  }
  EXPECT_NEAR(alone.mean()(LeaderEkf::kRelativeHeading), LeaderEkfParams{}.initial_relative_heading, 1e-9);
  EXPECT_NEAR(with_heading.mean()(LeaderEkf::kRelativeHeading), phi, 1e-9);
  EXPECT_LT(std::sqrt(with_heading.covariance()(LeaderEkf::kRelativeHeading, LeaderEkf::kRelativeHeading)),
            heading.sigma);
  // A filter sitting on the mirror (φ + π, −v): the gate refuses the first
  // headings, then φ restarts from the measurement; no mirror flip fights it.
  LeaderEkf mirrored;
  Vector mean;
  mean << 1.0, 0.3, WrapAngle(phi + kPi), 0.0, 0.0;
  Matrix P = Matrix::Identity() * 1e-4;
  mirrored.Reset(mean, P);
  MeasurementOutcome outcome = MeasurementOutcome::kNone;
  int steps = 0;
  for (; steps < 20 && outcome != MeasurementOutcome::kReinitialized; ++steps) {
    outcome = mirrored.Step(kDt, {}, &seen, &heading).heading;
    if (outcome != MeasurementOutcome::kReinitialized) {
      EXPECT_EQ(outcome, MeasurementOutcome::kGated);
    }
  }
  EXPECT_EQ(steps, LeaderEkfParams{}.max_consecutive_rejections);
  EXPECT_NEAR(WrapAngle(mirrored.mean()(LeaderEkf::kRelativeHeading) - phi), 0.0, 1e-9);
  // Invalid headings are a status, not a NaN.
  const HeadingMeasurement bad{std::nan(""), 0.01};
  EXPECT_EQ(with_heading.Step(kDt, {}, &seen, &bad).heading, MeasurementOutcome::kInvalid);
  EXPECT_TRUE(with_heading.mean().allFinite());
}

// ---- unhappy paths

struct Converged {
  LeaderEkf ekf;
  Pose leader{1.05, 0.0, kPi / 2};
  Pose follower{1.05, -0.6, kPi / 2 - 0.3};
  FollowerCommand command{};
  std::mt19937 rng{7};
  explicit Converged(const LeaderEkfParams& params = {}) : ekf(params) {
    for (int k = 0; k < 200; ++k) Advance(true);
  }
  LeaderEkfStep Advance(bool seen, const RangeBearing* override_measurement = nullptr) {
    const RangeBearing measurement = Measure(leader, follower, rng);
    const RangeBearing* given = override_measurement != nullptr ? override_measurement : &measurement;
    const LeaderEkfStep report = ekf.Step(kDt, command, seen ? given : nullptr);
    command = FollowerLaw(leader, kLeaderSpeed, kLeaderTurnRate, follower);
    leader = ExactStep(leader, kLeaderSpeed, kLeaderTurnRate, kDt);
    follower = ExactStep(follower, command.v, command.omega, kDt);
    return report;
  }
};

TEST(LeaderEkf, GatesAnOutlierAndReportsIt) {
  Converged run;
  const double speed_before = run.ekf.mean()(LeaderEkf::kLeaderSpeed);
  RangeBearing outlier = Measure(run.leader, run.follower, run.rng);
  outlier.range += 1.0;  // 1 m off, about 40 σ
  const LeaderEkfStep report = run.Advance(true, &outlier);
  EXPECT_EQ(report.measurement, MeasurementOutcome::kGated);
  EXPECT_EQ(report.track, LeaderTrack::kPredicting);
  EXPECT_GT(report.innovation_chi_square, LeaderEkfParams{}.gate_chi_square);
  EXPECT_NEAR(run.ekf.mean()(LeaderEkf::kLeaderSpeed), speed_before, 0.01);
  EXPECT_EQ(run.Advance(true).measurement, MeasurementOutcome::kAccepted);
}

// The follower-motion fault hypothesis (leader_ekf.h): a range 8 σ off the
// prediction, which the follower's own truck could have caused in one frame
// (1 m/s for 50 ms is 5 cm), is taken as its fault — with the leader's
// velocity left where it was — while the paper's gate rejects it, and an
// outlier beyond what the truck can do is still rejected.
TEST(LeaderEkf, AMeasurementTheFollowersTruckCouldExplainIsItsFault) {
  LeaderEkfParams paper;
  paper.follower_fault_speed = 0.0;
  paper.follower_fault_turn_rate = 0.0;
  for (const bool fault : {true, false}) {
    Converged run(fault ? LeaderEkfParams{} : paper);
    const LeaderEkf::Vector before = run.ekf.mean();
    RangeBearing off = Measure(run.leader, run.follower, run.rng);
    off.range += 8.0 * off.range_sigma;
    const LeaderEkfStep report = run.Advance(true, &off);
    EXPECT_GT(report.innovation_chi_square, LeaderEkfParams{}.gate_chi_square);  // outside the nominal gate
    if (fault) {
      EXPECT_EQ(report.measurement, MeasurementOutcome::kAcceptedFollowerFault);
      EXPECT_EQ(report.track, LeaderTrack::kTracking);
      EXPECT_EQ(run.ekf.mean()(LeaderEkf::kLeaderSpeed), before(LeaderEkf::kLeaderSpeed));
      EXPECT_EQ(run.ekf.mean()(LeaderEkf::kLeaderTurnRate), before(LeaderEkf::kLeaderTurnRate));
      EXPECT_GT(run.ekf.mean()(LeaderEkf::kRho), before(LeaderEkf::kRho) + 4.0 * off.range_sigma);  // ρ follows
    } else {
      EXPECT_EQ(report.measurement, MeasurementOutcome::kGated);
    }
    RangeBearing far = Measure(run.leader, run.follower, run.rng);
    far.range += 0.5;  // ten frames' worth of the truck's top speed
    EXPECT_EQ(run.Advance(true, &far).measurement, MeasurementOutcome::kGated);
  }
}

TEST(LeaderEkf, RepeatedRejectionsReinitialize) {
  Converged run;
  RangeBearing far{};
  for (int k = 1; k <= LeaderEkfParams{}.max_consecutive_rejections; ++k) {
    far = Measure(run.leader, run.follower, run.rng);
    far.range += 2.0;  // e.g. the leader was lifted away
    const LeaderEkfStep report = run.Advance(true, &far);
    EXPECT_EQ(report.measurement,
              k < LeaderEkfParams{}.max_consecutive_rejections ? MeasurementOutcome::kGated
                                                               : MeasurementOutcome::kReinitialized);
  }
  EXPECT_NEAR(run.ekf.mean()(LeaderEkf::kRho), far.range, 1e-12);
}

TEST(LeaderEkf, MissingFramesPredictOnlyThenLostThenReinitialize) {
  Converged run;
  double previous_range_variance = run.ekf.covariance()(0, 0);
  const int steps_to_lost = static_cast<int>(LeaderEkfParams{}.lost_after / kDt);
  for (int k = 1; k <= steps_to_lost + 5; ++k) {
    const LeaderEkfStep report = run.Advance(false);
    EXPECT_EQ(report.measurement, MeasurementOutcome::kNone);
    EXPECT_EQ(report.track, k <= steps_to_lost ? LeaderTrack::kPredicting : LeaderTrack::kLost) << k;
    EXPECT_GT(run.ekf.covariance()(0, 0), previous_range_variance) << "covariance must grow, step " << k;
    previous_range_variance = run.ekf.covariance()(0, 0);
  }
  const LeaderEkfStep report = run.Advance(true);
  EXPECT_EQ(report.measurement, MeasurementOutcome::kReinitialized);
  EXPECT_EQ(report.track, LeaderTrack::kTracking);
  for (int k = 0; k < 200; ++k) run.Advance(true);
  EXPECT_NEAR(run.ekf.mean()(LeaderEkf::kLeaderSpeed), kLeaderSpeed, 0.05 * kLeaderSpeed);
}

TEST(LeaderEkf, InvalidInputIsAStatusAndNeverANaN) {
  Converged run;
  RangeBearing bad = Measure(run.leader, run.follower, run.rng);
  bad.bearing = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(run.Advance(true, &bad).measurement, MeasurementOutcome::kInvalid);
  bad = Measure(run.leader, run.follower, run.rng);
  bad.range_sigma = 0;
  EXPECT_EQ(run.Advance(true, &bad).measurement, MeasurementOutcome::kInvalid);
  EXPECT_TRUE(run.ekf.mean().allFinite());
  const LeaderEkfStep nan_command =
      run.ekf.Step(kDt, {std::numeric_limits<double>::infinity(), 0.0}, nullptr);
  EXPECT_TRUE(nan_command.command_invalid);
  EXPECT_TRUE(run.ekf.Step(std::numeric_limits<double>::quiet_NaN(), {}, nullptr).dt_invalid);
  EXPECT_TRUE(run.ekf.Step(-1.0, {}, nullptr).dt_invalid);

  // Garbage of every kind: the state and covariance stay finite throughout.
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const double specials[] = {0.0, -0.0, 1e-300, 1e300, -1e300, std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()};
  auto garbage = [&](double typical) {
    return rng() % 4 == 0 ? specials[rng() % 7] : typical * (1 + uniform(rng));
  };
  for (int k = 0; k < 20000; ++k) {
    const RangeBearing m{garbage(0.6), garbage(3.0), garbage(0.03), garbage(0.02)};
    run.ekf.Step(garbage(0.05), {garbage(1.0), garbage(2.0)}, rng() % 3 == 0 ? nullptr : &m);
    ASSERT_TRUE(run.ekf.mean().allFinite()) << "step " << k;
    ASSERT_TRUE(run.ekf.covariance().allFinite()) << "step " << k;
  }
}

TEST(LeaderEkf, BadParametersThrowNamingTheField) {
  LeaderEkfParams params;
  params.gate_chi_square = -1;
  try {
    LeaderEkf ekf(params);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("LeaderEkfParams.gate_chi_square"), std::string::npos) << e.what();
  }
  params = {};
  params.lost_after = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(LeaderEkf{params}, std::invalid_argument);
  params = {};
  params.follower_fault_speed = -0.5;
  EXPECT_THROW(LeaderEkf{params}, std::invalid_argument);
  params = {};
  params.follower_fault_turn_rate = std::numeric_limits<double>::infinity();
  EXPECT_THROW(LeaderEkf{params}, std::invalid_argument);
  LeaderEkf ekf;
  EXPECT_THROW(ekf.Reset(Vector::Zero(), -Matrix::Identity()), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::estimators

namespace omniform::estimators {
namespace {

// The leader's velocity from its commands (UpdateLeaderVelocity): a linear
// update of v_i, ω_i only in the mean's other rows through their correlation;
// nothing before the first range-bearing; a bad sigma is refused.
TEST(LeaderEkf, LeaderVelocityMeasurementUpdatesTheVelocityStates) {
  LeaderEkf ekf;
  EXPECT_EQ(MeasurementOutcome::kNone, ekf.UpdateLeaderVelocity({0.2, 0.05, 0.02, 0.02}));
  const RangeBearing seen{0.8, 0.1, 0.02, 0.01};
  ekf.Step(0.0, {}, &seen);
  ASSERT_TRUE(ekf.initialized());
  const double v_variance = ekf.covariance()(LeaderEkf::kLeaderSpeed, LeaderEkf::kLeaderSpeed);
  EXPECT_EQ(MeasurementOutcome::kInvalid, ekf.UpdateLeaderVelocity({0.2, 0.05, 0.0, 0.02}));
  EXPECT_EQ(MeasurementOutcome::kInvalid, ekf.UpdateLeaderVelocity({NAN, 0.05, 0.02, 0.02}));
  for (int k = 0; k < 20; ++k) {
    ekf.Step(0.05, {0.2, 0.05}, &seen);
    EXPECT_EQ(MeasurementOutcome::kAccepted, ekf.UpdateLeaderVelocity({0.2, 0.05, 0.02, 0.02}));
  }
  EXPECT_NEAR(0.2, ekf.mean()(LeaderEkf::kLeaderSpeed), 0.02);
  EXPECT_NEAR(0.05, ekf.mean()(LeaderEkf::kLeaderTurnRate), 0.02);
  EXPECT_LT(ekf.covariance()(LeaderEkf::kLeaderSpeed, LeaderEkf::kLeaderSpeed), 0.02 * 0.02);
  EXPECT_LT(ekf.covariance()(LeaderEkf::kLeaderSpeed, LeaderEkf::kLeaderSpeed), v_variance);
  const Eigen::LLT<LeaderEkf::Matrix> llt(ekf.covariance());
  EXPECT_EQ(Eigen::Success, llt.info());
}

}  // namespace
}  // namespace omniform::estimators
