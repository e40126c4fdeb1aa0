// The leader observer in the closed loop's real conditions (§V-A, §VI-B.2):
// the follower keeps 0.6 m at 180° behind a leader on the paper's circle
// (0.4 m/s, radius 1.05 m) with SB12C (eqs. 2–3) fed by this very filter's
// estimate and feed-forward; both robots are car-like trucks that start at
// rest and lag their commands (CarLikeTruck: τ 0.15 s, 1 m/s², curvature on
// the lagged speed, saturation of truck_limits.h); the follower's truck also
// slips (2 % of its speed, unmodelled); measurements carry the rendered
// detector's measured noise (range 3 %, bearing 0.5° RMS: rendered_teammates_test)
// and 17.5 % of the frames are lost to the link (§VI). The truth is the
// trucks', never the filter's own model.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/separation_bearing_controller.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/estimators/angles.h"
#include "omniform/estimators/follower_motion_model.h"
#include "omniform/estimators/leader_ekf.h"

namespace omniform::estimators {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.05;
constexpr double kLeaderSpeed = 0.4, kLeaderTurnRate = 0.4 / 1.05;
constexpr double kRangeSigmaFraction = 0.03, kBearingSigma = 0.5 * kPi / 180;
constexpr double kLostFrames = 0.175;

struct LoopResult {
  std::vector<double> nees;   // per step: (ρ, β, φ) error against the filter's 3×3 covariance
  int gated = 0, measured = 0;
  int reinitialized = 0;                        // by repeated rejections
  double restrained_speed_error = 0;            // mean |v̂ − v| / v while held and 3 s after (restraint runs)
  double restrained_range_error = 0;            // mean |ρ̂ − ρ| / ρ over the same time
  double speed_error = 0, turn_rate_error = 0;  // mean |v̂ − v| / v, |ω̂ − ω| / ω after 5 s
  double separation_error = 0;                  // mean |l − 0.6| / 0.6 after 5 s (l of eq. 2)
};

// A run's conditions. `model_the_truck`: the filter's input is
// FollowerMotionModel's executed arc (what LeaderObserver does), else the
// command (eq. 29 as printed). `fault_hypothesis`: the filter's follower-motion
// fault bound (leader_ekf.h) at the truck's top speed and turn rate, else none.
// `restrain_at` ≥ 0: the follower's truck is held in place for 5 s from then
// (Fig. 17) while its controller and filter go on as before, and released at rest.
struct LoopSetup {
  bool model_the_truck = true;
  bool fault_hypothesis = true;
  double restrain_at = -1.0;
  double duration = 40.0;
};

LoopResult RunLoop(unsigned seed, const LoopSetup& setup) {
  const bool model_the_truck = setup.model_the_truck;
  const double duration = setup.duration;
  constexpr double kHeld = 5.0;
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::bernoulli_distribution lost(kLostFrames);
  const controllers::TruckLimits limits;  // the Clodbuster defaults of the configs
  controllers::CarLikeTruck leader(limits, {1.05, 0.0, kPi / 2});
  // The config's start: 0.6 m centre to centre, i.e. 0.1 m short of the
  // desired l = 0.6 m to the follower's reference point d ahead (eq. 2):
  // the loop starts with a transient, as on the trucks.
  controllers::CarLikeTruck follower(limits, {1.05 + 0.03 * normal(rng), -0.6 + 0.03 * normal(rng), kPi / 2});
  FollowerMotionModel motion(limits);
  LeaderEkfParams params;
  params.max_leader_speed = limits.max_speed;
  params.max_leader_curvature = limits.MaxCurvature();
  params.follower_fault_speed = setup.fault_hypothesis ? limits.max_speed : 0.0;
  params.follower_fault_turn_rate = setup.fault_hypothesis ? limits.max_speed * limits.MaxCurvature() : 0.0;
  LeaderEkf ekf(params);
  const controllers::ControllerGains gains;  // k1 = k2 = 1, d = 0.1 m
  controllers::VelocityCommand command{};
  double previous_v = 0;
  LoopResult result;
  int samples = 0, restrained_samples = 0;
  const int steps = static_cast<int>(duration / kDt);
  for (int k = 0; k <= steps; ++k) {
    // The frame of step k: measure the trucks where they are.
    const controllers::Pose& l = leader.pose();
    const controllers::Pose& f = follower.pose();
    const double dx = l.x - f.x, dy = l.y - f.y;
    const double rho = std::hypot(dx, dy);
    const double beta = WrapAngle(std::atan2(dy, dx) - f.theta);
    const double phi = WrapAngle(l.theta - f.theta);
    RangeBearing measurement{rho * (1 + kRangeSigmaFraction * normal(rng)), WrapAngle(beta + kBearingSigma * normal(rng)),
                             kRangeSigmaFraction * rho, kBearingSigma};
    const bool seen = !lost(rng);
    const FollowerCommand executed = model_the_truck ? motion.Executed({command.v, command.omega}, k == 0 ? 0.0 : kDt)
                                                     : FollowerCommand{command.v, command.omega};
    const LeaderEkfStep report = ekf.Step(k == 0 ? 0.0 : kDt, executed, seen ? &measurement : nullptr);
    if (seen) ++result.measured;
    if (report.measurement == MeasurementOutcome::kGated) ++result.gated;
    if (report.measurement == MeasurementOutcome::kReinitialized) ++result.reinitialized;
    const LeaderEkf::Vector& x = ekf.mean();
    const double t = k * kDt;
    const bool restraint = setup.restrain_at >= 0;
    const bool held = restraint && t >= setup.restrain_at && t < setup.restrain_at + kHeld;
    if (restraint && t >= setup.restrain_at && t < setup.restrain_at + kHeld + 3.0) {
      result.restrained_speed_error += std::abs(x(LeaderEkf::kLeaderSpeed) - leader.speed()) / kLeaderSpeed;
      result.restrained_range_error += std::abs(x(LeaderEkf::kRho) - rho) / rho;
      ++restrained_samples;
    }
    if (k * kDt >= 0.5) {
      Eigen::Vector3d error(x(LeaderEkf::kRho) - rho, WrapAngle(x(LeaderEkf::kBeta) - beta),
                            WrapAngle(x(LeaderEkf::kRelativeHeading) - phi));
      const Eigen::Matrix3d P = ekf.covariance().topLeftCorner<3, 3>();
      result.nees.push_back(error.dot(P.ldlt().solve(error)));
    }
    if (k * kDt >= 5.0 && (k * kDt < 10.0 || k * kDt >= 25.0)) {  // settled, outside the change
      result.speed_error += std::abs(x(LeaderEkf::kLeaderSpeed) - leader.speed()) / kLeaderSpeed;
      result.turn_rate_error += std::abs(x(LeaderEkf::kLeaderTurnRate) - leader.angular_velocity()) / kLeaderTurnRate;
      result.separation_error +=
          std::abs(controllers::SeparationBearingFromPoses(l, f, gains.d).separation - 0.6) / 0.6;
      ++samples;
    }
    // SB12C on the estimate, with its feed-forward, saturated to the truck.
    const auto state = controllers::SeparationBearingFromFollowerView(
        x(LeaderEkf::kRho), x(LeaderEkf::kBeta), x(LeaderEkf::kRelativeHeading), gains.d);
    // A formation change for 10 s (the desired slot moves out to 0.9 m at
    // 150°, then back): the steps in demand the switching strategy makes.
    const bool changed = k * kDt >= 10.0 && k * kDt < 20.0;
    const controllers::SeparationBearingTarget desired{changed ? 0.9 : 0.6, changed ? 150.0 * kPi / 180 : kPi};
    const controllers::ControlOutput law = controllers::SeparationBearingControl(
        state, desired, controllers::VelocityCommand{x(LeaderEkf::kLeaderSpeed), x(LeaderEkf::kLeaderTurnRate)},
        gains);
    command = controllers::SaturateCommand(law.command, limits, previous_v, kDt).command;
    previous_v = command.v;
    leader.Step({kLeaderSpeed, kLeaderTurnRate}, kDt);
    const double slip = 1.0 + 0.02 * normal(rng);
    if (held) {
      // Held: the truck does not move, and is let go at rest.
      if (t + kDt >= setup.restrain_at + kHeld - 1e-9) follower = controllers::CarLikeTruck(limits, f, 0.0);
    } else {
      follower.Step({command.v * slip, command.omega * slip}, kDt);
    }
  }
  if (restrained_samples > 0) {
    result.restrained_speed_error /= restrained_samples;
    result.restrained_range_error /= restrained_samples;
  }
  result.speed_error /= samples;
  result.turn_rate_error /= samples;
  result.separation_error /= samples;
  return result;
}

struct Summary {
  double mean_nees = 0;       // over runs and steps
  double above = 0;           // fraction of steps whose run-averaged NEES is above the 95 % band (over-confident)
  double gated_fraction = 0;  // of the measurements
  double speed_error = 0, turn_rate_error = 0, separation_error = 0;  // means over runs
  double low = 0, high = 0;
};

// χ² quantile by the Wilson–Hilferty approximation (accurate to < 1 % for k ≥ 30).
double ChiSquareQuantile(double k, double z) {
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

Summary Sweep(const LoopSetup& setup, int runs) {
  std::vector<LoopResult> results;
  for (int run = 0; run < runs; ++run) results.push_back(RunLoop(5000 + static_cast<unsigned>(run), setup));
  Summary s;
  s.low = ChiSquareQuantile(3.0 * runs, -1.959964) / runs;
  s.high = ChiSquareQuantile(3.0 * runs, 1.959964) / runs;
  const size_t steps = results[0].nees.size();
  int inside = 0, gated = 0, measured = 0;  // inside: steps above the band
  for (size_t k = 0; k < steps; ++k) {
    double average = 0;
    for (const LoopResult& r : results) average += r.nees[k] / runs;
    s.mean_nees += average / static_cast<double>(steps);
    if (average > s.high) ++inside;
  }
  for (const LoopResult& r : results) {
    gated += r.gated;
    measured += r.measured;
    s.speed_error += r.speed_error / runs;
    s.turn_rate_error += r.turn_rate_error / runs;
    s.separation_error += r.separation_error / runs;
  }
  s.above = static_cast<double>(inside) / static_cast<double>(steps);
  s.gated_fraction = static_cast<double>(gated) / measured;
  return s;
}

TEST(LeaderEkfInTheLoop, IsConsistentAndAccurateWithTheTrucksLagModelled) {
  const Summary s = Sweep(LoopSetup{}, 20);
  std::printf("loop, truck modelled: NEES(rho, beta, phi) mean %.2f, band [%.2f, %.2f], %.1f %% of steps above it, "
              "%.2f %% gated; |v err| %.1f %%, |omega err| %.1f %%, separation error %.2f %%\n",
              s.mean_nees, s.low, s.high, 100 * s.above, 100 * s.gated_fraction, 100 * s.speed_error,
              100 * s.turn_rate_error, 100 * s.separation_error);
  // Consistent: the time-mean of the run-averaged NEES inside the 95 % band
  // of χ²(3·runs)/runs, few steps above it (over-confidence is what makes a
  // gate reject good measurements and a controller trust a wrong φ; 10 %
  // allows for correlated steps and the formation change's transients),
  // and the 99.9 % gate rejecting well under 1 % of good measurements.
  EXPECT_GT(s.mean_nees, s.low);
  EXPECT_LT(s.mean_nees, s.high);
  EXPECT_LT(s.above, 0.10);
  EXPECT_LT(s.gated_fraction, 0.005);
  // The targets of the paper's experiment (Fig. 16): the leader's v and ω
  // within 10 % on average; the follower holds 0.6 m within 5 %.
  EXPECT_LT(s.speed_error, 0.10);
  EXPECT_LT(s.turn_rate_error, 0.10);
  EXPECT_LT(s.separation_error, 0.05);
}

TEST(LeaderEkfInTheLoop, TakingTheCommandAsExecutedIsInconsistent) {
  // The negative control of the test above: the same runs with the command
  // as the filter's input (σ 0.01 m/s, 0.01 rad/s, the defaults) — what the
  // observer did before it modelled the truck — and the paper's gate (no
  // fault hypothesis, which would take the lag for a fault). The NEES must
  // fall far outside the band, or the test above proves nothing.
  LoopSetup paper;
  paper.model_the_truck = false;
  paper.fault_hypothesis = false;
  const Summary s = Sweep(paper, 20);
  std::printf("loop, command as input: NEES mean %.2f (band [%.2f, %.2f]), %.1f %% of steps above it, %.2f %% gated; "
              "|v err| %.1f %%, |omega err| %.1f %%\n",
              s.mean_nees, s.low, s.high, 100 * s.above, 100 * s.gated_fraction, 100 * s.speed_error,
              100 * s.turn_rate_error);
  EXPECT_GT(s.mean_nees, s.high);
  EXPECT_GT(s.above, 0.10);
  EXPECT_GT(s.gated_fraction, 0.005);
}

// Fig. 17's restraint: the follower's truck is held 5 s while its controller
// still commands it (full speed to catch up) and its filter still takes
// the modelled motion of those commands. The paper's filter gates frame
// after frame, re-initializes with v_i, ω_i, φ at their prior every five,
// and loses the leader's range; under the fault hypothesis the frames are
// taken and the range follows what is seen. (What the gate lets through
// still reads as a faster leader: the range-bearing alone cannot tell a held
// follower from it; the leader's commands can, use_leader_commands.)
TEST(LeaderEkfInTheLoop, ARestrainedFollowerIsNotReinitializedAndKeepsItsLeadersRange) {
  LoopSetup held;
  held.restrain_at = 25.0;
  held.duration = 34.0;
  LoopSetup paper = held;
  paper.fault_hypothesis = false;
  int reinitialized = 0, paper_reinitialized = 0;
  double range_error = 0, paper_range_error = 0, speed_error = 0, paper_speed_error = 0;
  constexpr int kRuns = 10;
  for (int run = 0; run < kRuns; ++run) {
    const LoopResult r = RunLoop(7000 + static_cast<unsigned>(run), held);
    const LoopResult p = RunLoop(7000 + static_cast<unsigned>(run), paper);
    reinitialized += r.reinitialized;
    paper_reinitialized += p.reinitialized;
    range_error += r.restrained_range_error / kRuns;
    paper_range_error += p.restrained_range_error / kRuns;
    speed_error += r.restrained_speed_error / kRuns;
    paper_speed_error += p.restrained_speed_error / kRuns;
  }
  std::printf("restraint, while held and 3 s after: re-initializations %d (paper's filter %d); |rho err| %.1f %% "
              "(paper's filter %.1f %%); |v err| %.1f %% (paper's filter %.1f %%)\n",
              reinitialized, paper_reinitialized, 100 * range_error, 100 * paper_range_error, 100 * speed_error,
              100 * paper_speed_error);
  EXPECT_GT(paper_reinitialized, kRuns);  // the negative control: the paper's filter does fail here
  EXPECT_EQ(reinitialized, 0);
  // The range within the detector's own 3 % on average, and well under the
  // paper's filter's error.
  EXPECT_LT(range_error, 0.03);
  EXPECT_LT(range_error, 0.5 * paper_range_error);
}

}  // namespace
}  // namespace omniform::estimators
