// Estimators against the same algorithms written on dynamic-size Eigen
// matrices (Eigen::MatrixXd / VectorXd, JacobiSVD<MatrixXd>): one EKF
// predict + update of the leader observer (§V-A) and one triangulation solve
// of a three-robot team (§V-B: angles, sine rule, scale, two rotations).
//
// Both sides run on the same inputs — a 20 s circle run of the paper's
// experiment for the EKF, 256 noisy team observations for the triangulation —
// and their answers are compared (a mismatch fails the benchmark). The peer
// uses the same structure (H = [I 0] exploited by blocks, the same Joseph
// form; for the triangulation each direction normalized once, the same
// sine-rule identity and the same closed-form rotation of eq. 36 — frames
// [a₁, n × a₁, n] and the in-plane bisector, rotation_from_vectors.h); only
// the matrix sizes are dynamic, which is what the targets measure.
#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/benchmark.h"
#include "omniform/estimators/angles.h"
#include "omniform/estimators/leader_ekf.h"
#include "omniform/estimators/triangle_solver.h"

namespace omniform::bench {
namespace {

using estimators::FollowerCommand;
using estimators::kPi;
using estimators::LeaderEkf;
using estimators::RangeBearing;
using estimators::WrapAngle;
using Steady = std::chrono::steady_clock;

template <typename Fn>
double BestMicrosPerCall(Fn fn, int calls_per_round, int rounds = 5) {
  double best = 1e300;
  for (int round = 0; round < rounds; ++round) {
    const auto start = Steady::now();
    fn();
    const double us = std::chrono::duration<double, std::micro>(Steady::now() - start).count() / calls_per_round;
    best = std::min(best, us);
  }
  return best;
}

// ---------------------------------------------------------------- EKF peer

struct ArcDynamic {
  double c, s, dc, ds;
};

ArcDynamic ArcOf(double omega, double T) {
  const double x = omega * T;
  if (std::abs(x) < 1e-2) {
    const double x2 = x * x;
    return {T * (1.0 - x2 / 6.0 + x2 * x2 / 120.0), T * x * (0.5 - x2 / 24.0 + x2 * x2 / 720.0),
            T * T * x * (-1.0 / 3.0 + x2 / 30.0), T * T * (0.5 - x2 / 8.0 + x2 * x2 / 144.0)};
  }
  const double sin_x = std::sin(x), cos_x = std::cos(x);
  return {sin_x / omega, (1.0 - cos_x) / omega, (x * cos_x - sin_x) / (omega * omega),
          (x * sin_x - 1.0 + cos_x) / (omega * omega)};
}

class DynamicLeaderEkf {
 public:
  explicit DynamicLeaderEkf(const estimators::LeaderEkfParams& params)
      : params_(params), x_(Eigen::VectorXd::Zero(5)), P_(Eigen::MatrixXd::Identity(5, 5)) {}
  void Reset(const Eigen::VectorXd& x, const Eigen::MatrixXd& P) {
    x_ = x;
    P_ = P;
  }
  void Step(double dt, const FollowerCommand& u, const RangeBearing& z) {
    // Predict.
    const double rho = x_(0), beta = x_(1), phi = x_(2), v_i = x_(3), omega_i = x_(4);
    const ArcDynamic leader = ArcOf(omega_i, dt), follower = ArcOf(u.omega, dt);
    const double cb = std::cos(beta), sb = std::sin(beta), cp = std::cos(phi), sp = std::sin(phi);
    const double ldx = v_i * (cp * leader.c - sp * leader.s), ldy = v_i * (sp * leader.c + cp * leader.s);
    const double qx = rho * cb + ldx - u.v * follower.c, qy = rho * sb + ldy - u.v * follower.s;
    const double q2 = qx * qx + qy * qy, qn = std::sqrt(q2);
    Eigen::MatrixXd dq(2, 7);  // ∂q/∂(x, u)
    dq << cb, -rho * sb, -ldy, cp * leader.c - sp * leader.s, v_i * (cp * leader.dc - sp * leader.ds), -follower.c,
        -u.v * follower.dc, sb, rho * cb, ldx, sp * leader.c + cp * leader.s, v_i * (sp * leader.dc + cp * leader.ds),
        -follower.s, -u.v * follower.ds;
    Eigen::MatrixXd dpolar(2, 2);
    dpolar << qx / qn, qy / qn, -qy / q2, qx / q2;
    const Eigen::MatrixXd rows = dpolar * dq;
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(5, 5);
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(5, 2);
    F.topRows(2) = rows.leftCols(5);
    G.topRows(2) = rows.rightCols(2);
    F(2, 4) = dt;
    G(1, 1) -= dt;
    G(2, 1) = -dt;
    x_(0) = qn;
    x_(1) = WrapAngle(std::atan2(qy, qx) - u.omega * dt);
    x_(2) = WrapAngle(phi + (omega_i - u.omega) * dt);
    Eigen::MatrixXd input_variance = Eigen::MatrixXd::Zero(2, 2);
    input_variance(0, 0) = params_.follower_speed_sigma * params_.follower_speed_sigma;
    input_variance(1, 1) = params_.follower_turn_rate_sigma * params_.follower_turn_rate_sigma;
    Eigen::MatrixXd next = F * P_ * F.transpose() + G * input_variance * G.transpose();
    next(3, 3) += params_.leader_acceleration_sigma * params_.leader_acceleration_sigma * dt;
    next(4, 4) += params_.leader_angular_acceleration_sigma * params_.leader_angular_acceleration_sigma * dt;
    P_ = 0.5 * (next + next.transpose());
    // Update (H = [I 0] by blocks, as ours).
    Eigen::VectorXd innovation(2);
    innovation << z.range - x_(0), WrapAngle(z.bearing - x_(1));
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(2, 2);
    R(0, 0) = z.range_sigma * z.range_sigma;
    R(1, 1) = z.bearing_sigma * z.bearing_sigma;
    const Eigen::MatrixXd S_inverse = (P_.topLeftCorner(2, 2) + R).inverse();
    const double chi_square = innovation.dot(S_inverse * innovation);
    if (chi_square <= params_.gate_chi_square) {
      const Eigen::MatrixXd K = P_.leftCols(2) * S_inverse;
      x_ += K * innovation;
      Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(5, 5);
      I_KH.leftCols(2) -= K;
      next = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
      P_ = 0.5 * (next + next.transpose());
    }
    x_(1) = WrapAngle(x_(1));
    x_(2) = WrapAngle(x_(2));
  }
  const Eigen::VectorXd& mean() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }

 private:
  estimators::LeaderEkfParams params_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
};

struct EkfInput {
  FollowerCommand command;
  RangeBearing measurement;
};

// The paper's circle (radius 1.05 m, 0.4 m/s) with a follower 0.6 m behind.
std::vector<EkfInput> CircleRun(int steps) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<EkfInput> inputs;
  const double v = 0.4, omega = 0.4 / 1.05, dt = 0.05, lag = 0.6 / 1.05;  // follower's angle behind on the circle
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    const double a_i = omega * t, a_j = omega * t - lag;
    const double dx = 1.05 * (std::cos(a_i) - std::cos(a_j)), dy = 1.05 * (std::sin(a_i) - std::sin(a_j));
    const double theta_j = a_j + kPi / 2;
    EkfInput input;
    input.command = {v, omega};
    input.measurement.range_sigma = 0.04 * std::hypot(dx, dy);
    input.measurement.bearing_sigma = 0.75 * kPi / 180;
    input.measurement.range = std::hypot(dx, dy) + input.measurement.range_sigma * normal(rng);
    input.measurement.bearing =
        WrapAngle(std::atan2(dy, dx) - theta_j + input.measurement.bearing_sigma * normal(rng));
    inputs.push_back(input);
  }
  return inputs;
}

Result EkfBenchmark() {
  const std::vector<EkfInput> inputs = CircleRun(400);  // 20 s
  const estimators::LeaderEkfParams params;
  LeaderEkf::Vector x0;
  // A prior near the truth (φ = 0.571, v = 0.4, ω = 0.381) so that every
  // measurement is accepted: the peer implements the accepted path and the
  // gate, not the re-initialization logic, and the check below proves it
  // is not needed on this data.
  x0 << inputs[0].measurement.range, inputs[0].measurement.bearing, 0.5, 0.35, 0.3;
  LeaderEkf::Matrix P0 = LeaderEkf::Matrix::Zero();
  P0.diagonal() << 0.03 * 0.03, 0.02 * 0.02, 0.3 * 0.3, 0.1 * 0.1, 0.1 * 0.1;
  constexpr int kRepeats = 50;  // 50 × 400 steps per round
  {
    LeaderEkf check(params);
    check.Reset(x0, P0);
    for (size_t k = 1; k < inputs.size(); ++k) {
      const estimators::LeaderEkfStep step = check.Step(0.05, inputs[k - 1].command, &inputs[k].measurement);
      if (step.measurement != estimators::MeasurementOutcome::kAccepted) {
        throw std::runtime_error("EKF benchmark input: measurement " + std::to_string(k) + " not accepted");
      }
    }
  }

  LeaderEkf ours(params);
  double ours_checksum = 0;
  const double ours_us = BestMicrosPerCall(
      [&] {
        for (int r = 0; r < kRepeats; ++r) {
          ours.Reset(x0, P0);
          for (size_t k = 1; k < inputs.size(); ++k) ours.Step(0.05, inputs[k - 1].command, &inputs[k].measurement);
          ours_checksum += ours.mean()(3);
        }
      },
      kRepeats * static_cast<int>(inputs.size() - 1));

  DynamicLeaderEkf peer(params);
  double peer_checksum = 0;
  const Eigen::VectorXd x0_dynamic = x0;
  const Eigen::MatrixXd P0_dynamic = P0;
  const double peer_us = BestMicrosPerCall(
      [&] {
        for (int r = 0; r < kRepeats; ++r) {
          peer.Reset(x0_dynamic, P0_dynamic);
          for (size_t k = 1; k < inputs.size(); ++k) peer.Step(0.05, inputs[k - 1].command, inputs[k].measurement);
          peer_checksum += peer.mean()(3);
        }
      },
      kRepeats * static_cast<int>(inputs.size() - 1));

  const double mean_difference = (ours.mean() - peer.mean()).cwiseAbs().maxCoeff();
  const double covariance_difference = (ours.covariance() - peer.covariance()).cwiseAbs().maxCoeff();
  if (!(mean_difference < 1e-9 && covariance_difference < 1e-9 && std::abs(ours_checksum - peer_checksum) < 1e-6)) {
    throw std::runtime_error("EKF peer disagrees: mean " + std::to_string(mean_difference) + ", covariance " +
                             std::to_string(covariance_difference));
  }
  if (std::abs(ours.mean()(3) - 0.4) > 0.04) throw std::runtime_error("EKF did not converge in the benchmark run");
  return {"ekf_predict_update", ours_us, peer_us, "same EKF on Eigen::MatrixXd/VectorXd",
          "us per predict+update, 5 states"};
}

// ------------------------------------------------------ triangulation peer

struct DynamicTeamInput {
  std::vector<Eigen::VectorXd> direction;  // [a * 3 + b], 3 × 1
  std::vector<double> range, range_sigma;
};

struct DynamicPose {
  Eigen::MatrixXd rotation;
  Eigen::VectorXd translation;
};

Eigen::VectorXd DynamicCross(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd c(3);
  c << a(1) * b(2) - a(2) * b(1), a(2) * b(0) - a(0) * b(2), a(0) * b(1) - a(1) * b(0);
  return c;
}

// RotationFromUnitVectorPairs on dynamic-size matrices, step for step:
// R = B Rz(φ) Aᵀ with A = [a₁, n_a × a₁, n_a], B likewise.
Eigen::MatrixXd DynamicUnitRotation(const Eigen::VectorXd& a1, const Eigen::VectorXd& b1, const Eigen::VectorXd& a2,
                                    const Eigen::VectorXd& b2) {
  const Eigen::VectorXd cross_a = DynamicCross(a1, a2), cross_b = DynamicCross(b1, b2);
  const double sin_a = cross_a.norm(), sin_b = cross_b.norm(), cos_a = a1.dot(a2), cos_b = b1.dot(b2);
  const Eigen::VectorXd normal_a = cross_a / sin_a, normal_b = cross_b / sin_b;
  Eigen::MatrixXd A(3, 3), B(3, 3);
  A << a1, DynamicCross(normal_a, a1), normal_a;
  B << b1, DynamicCross(normal_b, b1), normal_b;
  const double dot_sum = 1.0 + cos_a * cos_b + sin_a * sin_b, cross_sum = cos_a * sin_b - sin_a * cos_b;
  const double length = std::sqrt(dot_sum * dot_sum + cross_sum * cross_sum);
  Eigen::MatrixXd turn = Eigen::MatrixXd::Identity(3, 3);
  turn(0, 0) = turn(1, 1) = dot_sum / length;
  turn(1, 0) = cross_sum / length;
  turn(0, 1) = -turn(1, 0);
  return B * turn * A.transpose();
}

// Poses of vertices 1 and 2 in vertex 0's frame, as SolveTriangle + TriangleEdgePose.
void DynamicTriangulate(const DynamicTeamInput& in, DynamicPose* pose1, DynamicPose* pose2) {
  std::vector<Eigen::VectorXd> unit(9);
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a != b) unit[static_cast<size_t>(a * 3 + b)] = in.direction[static_cast<size_t>(a * 3 + b)].normalized();
    }
  }
  auto u = [&](int a, int b) -> const Eigen::VectorXd& { return unit[static_cast<size_t>(a * 3 + b)]; };
  Eigen::VectorXd angle(3), sin_angle(3), cos_angle(3);
  for (int v = 0; v < 3; ++v) {
    const Eigen::VectorXd& to_b = u(v, (v + 1) % 3);
    const Eigen::VectorXd& to_c = u(v, (v + 2) % 3);
    sin_angle(v) = DynamicCross(to_b, to_c).norm();
    cos_angle(v) = to_b.dot(to_c);
    angle(v) = std::atan2(sin_angle(v), cos_angle(v));
  }
  const double correction = (angle.sum() - kPi) / 3.0;
  const Eigen::VectorXd unit_side = std::cos(correction) * sin_angle - std::sin(correction) * cos_angle;
  double rd = 0, dd = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      const size_t e = static_cast<size_t>(a * 3 + b);
      const double d = unit_side(3 - a - b), w = 1.0 / (in.range_sigma[e] * in.range_sigma[e]);
      rd += w * in.range[e] * d;
      dd += w * d * d;
    }
  }
  const Eigen::VectorXd side = (rd / dd) * unit_side;
  for (int b = 1; b <= 2; ++b) {
    const int c = 3 - b;
    const Eigen::VectorXd ac_minus_ab = side(b) * u(0, c) - side(c) * u(0, b);
    DynamicPose& pose = b == 1 ? *pose1 : *pose2;
    pose.rotation = DynamicUnitRotation(u(b, 0), -u(0, b), u(b, c), ac_minus_ab.normalized());
    pose.translation = side(c) * u(0, b);
  }
}

Result TriangulationBenchmark() {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr int kSets = 256;
  std::vector<estimators::TeamObservations> ours_inputs;
  std::vector<DynamicTeamInput> peer_inputs;
  const Eigen::Vector3d base[3] = {{0, 0, 0}, {-0.8, 0.6, 0}, {-0.8, -0.6, 0}};
  for (int set = 0; set < kSets; ++set) {
    double heading[3];
    Eigen::Vector3d position[3];
    for (int r = 0; r < 3; ++r) {
      heading[r] = 0.3 * normal(rng);
      position[r] = base[r] + Eigen::Vector3d(0.05 * normal(rng), 0.05 * normal(rng), 0);
    }
    estimators::TeamObservations observations(3);
    DynamicTeamInput dynamic{std::vector<Eigen::VectorXd>(9, Eigen::VectorXd::Zero(3)), std::vector<double>(9, 1.0),
                             std::vector<double>(9, 1.0)};
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        if (a == b) continue;
        const Eigen::Vector3d d = position[b] - position[a];
        const double bearing = std::atan2(d.y(), d.x()) - heading[a] + kPi / 180 * normal(rng);
        const double range = d.norm() * (1 + 0.05 * normal(rng)), sigma = 0.05 * d.norm();
        observations.SetBearing(a, b, bearing, range, sigma, kPi / 180);
        const size_t e = static_cast<size_t>(a * 3 + b);
        dynamic.direction[e] = observations.at(a, b).direction;
        dynamic.range[e] = range;
        dynamic.range_sigma[e] = sigma;
      }
    }
    ours_inputs.push_back(observations);
    peer_inputs.push_back(dynamic);
  }

  std::vector<estimators::RelativePose> ours_out(2 * kSets);
  const double ours_us = BestMicrosPerCall(
      [&] {
        for (int set = 0; set < kSets; ++set) {
          const estimators::TriangleSolution triangle =
              estimators::SolveTriangle(ours_inputs[static_cast<size_t>(set)], 0, 1, 2);
          ours_out[static_cast<size_t>(2 * set)] = estimators::TriangleEdgePose(triangle, 0, 1);
          ours_out[static_cast<size_t>(2 * set + 1)] = estimators::TriangleEdgePose(triangle, 0, 2);
        }
      },
      kSets, 20);
  std::vector<DynamicPose> peer_out(2 * kSets);
  const double peer_us = BestMicrosPerCall(
      [&] {
        for (int set = 0; set < kSets; ++set) {
          DynamicTriangulate(peer_inputs[static_cast<size_t>(set)], &peer_out[static_cast<size_t>(2 * set)],
                             &peer_out[static_cast<size_t>(2 * set + 1)]);
        }
      },
      kSets, 20);

  double worst = 0;
  for (size_t i = 0; i < ours_out.size(); ++i) {
    if (ours_out[i].status != estimators::RelativePoseStatus::kOk) throw std::runtime_error("triangulation failed");
    worst = std::max(worst, (ours_out[i].rotation - Eigen::Matrix3d(peer_out[i].rotation)).cwiseAbs().maxCoeff());
    worst = std::max(worst,
                     (ours_out[i].translation - Eigen::Vector3d(peer_out[i].translation)).cwiseAbs().maxCoeff());
  }
  if (!(worst < 1e-9)) throw std::runtime_error("triangulation peer disagrees by " + std::to_string(worst));
  return {"triangulation_solve", ours_us, peer_us, "same triangulation and closed-form rotation on Eigen::MatrixXd/VectorXd",
          "us per 3-robot solve (angles, sine rule, scale, 2 rotations)"};
}

std::vector<Result> EstimatorBenchmarks() { return {EkfBenchmark(), TriangulationBenchmark()}; }

const Registrar kRegistrar("estimators", EstimatorBenchmarks);

}  // namespace
}  // namespace omniform::bench
