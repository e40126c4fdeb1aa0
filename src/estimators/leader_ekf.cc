#include "omniform/estimators/leader_ekf.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omniform/estimators/angles.h"

namespace omniform::estimators {
namespace {

void Require(bool ok, const char* field, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(std::string("LeaderEkfParams.") + field + " = " + std::to_string(value) +
                                ": expected " + expected);
  }
}

bool Finite(double x) { return std::isfinite(x); }

// A range-bearing the filter can use: finite, range and sigmas > 0.
bool Valid(const RangeBearing& m) {
  return Finite(m.range) && Finite(m.bearing) && Finite(m.range_sigma) && Finite(m.bearing_sigma) && m.range > 0 &&
         m.range_sigma > 0 && m.bearing_sigma > 0;
}

constexpr double kPiForMirror = 3.14159265358979323846;

// One robot's arc over T at held (v, ω), in its own frame at the start:
// d = v·(c(ω), s(ω)), c = sin(ωT)/ω, s = (1 − cos ωT)/ω, with dc/dω, ds/dω.
struct Arc {
  double c, s, dc, ds;
};

Arc ArcOf(double omega, double T) {
  const double x = omega * T;
  Arc arc{};
  if (std::abs(x) < 1e-2) {
    // Series; the first omitted terms are below 1e-15 relative at |x| = 1e-2.
    const double x2 = x * x;
    arc.c = T * (1.0 - x2 / 6.0 + x2 * x2 / 120.0);
    arc.s = T * x * (0.5 - x2 / 24.0 + x2 * x2 / 720.0);
    arc.dc = T * T * x * (-1.0 / 3.0 + x2 / 30.0);
    arc.ds = T * T * (0.5 - x2 / 8.0 + x2 * x2 / 144.0);
  } else {
    const double sin_x = std::sin(x), cos_x = std::cos(x);
    arc.c = sin_x / omega;
    arc.s = (1.0 - cos_x) / omega;
    arc.dc = (x * cos_x - sin_x) / (omega * omega);
    arc.ds = (x * sin_x - 1.0 + cos_x) / (omega * omega);
  }
  return arc;
}

}  // namespace

void LeaderEkfParams::Validate() const {
  Require(Finite(leader_acceleration_sigma) && leader_acceleration_sigma >= 0, "leader_acceleration_sigma",
          leader_acceleration_sigma, "a finite value >= 0 [m/s^2/sqrt(Hz)]");
  Require(Finite(leader_angular_acceleration_sigma) && leader_angular_acceleration_sigma >= 0,
          "leader_angular_acceleration_sigma", leader_angular_acceleration_sigma,
          "a finite value >= 0 [rad/s^2/sqrt(Hz)]");
  Require(Finite(follower_speed_sigma) && follower_speed_sigma >= 0, "follower_speed_sigma", follower_speed_sigma,
          "a finite value >= 0 [m/s]");
  Require(Finite(follower_turn_rate_sigma) && follower_turn_rate_sigma >= 0, "follower_turn_rate_sigma",
          follower_turn_rate_sigma, "a finite value >= 0 [rad/s]");
  Require(Finite(initial_relative_heading), "initial_relative_heading", initial_relative_heading, "a finite angle");
  Require(Finite(initial_relative_heading_sigma) && initial_relative_heading_sigma > 0,
          "initial_relative_heading_sigma", initial_relative_heading_sigma, "a finite value > 0 [rad]");
  Require(Finite(initial_leader_speed), "initial_leader_speed", initial_leader_speed, "a finite value [m/s]");
  Require(Finite(initial_leader_speed_sigma) && initial_leader_speed_sigma > 0, "initial_leader_speed_sigma",
          initial_leader_speed_sigma, "a finite value > 0 [m/s]");
  Require(Finite(initial_leader_turn_rate), "initial_leader_turn_rate", initial_leader_turn_rate,
          "a finite value [rad/s]");
  Require(Finite(initial_leader_turn_rate_sigma) && initial_leader_turn_rate_sigma > 0,
          "initial_leader_turn_rate_sigma", initial_leader_turn_rate_sigma, "a finite value > 0 [rad/s]");
  Require(Finite(gate_chi_square) && gate_chi_square > 0, "gate_chi_square", gate_chi_square,
          "a finite value > 0 (a chi-square quantile with 2 degrees of freedom)");
  Require(max_consecutive_rejections >= 1, "max_consecutive_rejections", max_consecutive_rejections,
          "an integer >= 1");
  Require(Finite(lost_after) && lost_after > 0, "lost_after", lost_after, "a finite value > 0 [s]");
  Require(Finite(max_prediction_step) && max_prediction_step > 0, "max_prediction_step", max_prediction_step,
          "a finite value > 0 [s]");
  Require(Finite(min_range) && min_range > 0, "min_range", min_range, "a finite value > 0 [m]");
  Require(Finite(max_leader_speed) && max_leader_speed > 0, "max_leader_speed", max_leader_speed,
          "a finite value > 0 [m/s]");
  Require(Finite(max_leader_turn_rate) && max_leader_turn_rate > 0, "max_leader_turn_rate", max_leader_turn_rate,
          "a finite value > 0 [rad/s]");
  Require(Finite(min_leader_speed) && min_leader_speed >= -max_leader_speed && min_leader_speed < max_leader_speed,
          "min_leader_speed", min_leader_speed, "a finite value in [-max_leader_speed, max_leader_speed) [m/s]");
  Require(Finite(max_leader_curvature) && max_leader_curvature > 0, "max_leader_curvature", max_leader_curvature,
          "a finite value > 0 [1/m]");
  Require(Finite(turn_rate_margin) && turn_rate_margin >= 0, "turn_rate_margin", turn_rate_margin,
          "a finite value >= 0 [rad/s]");
  Require(Finite(mirror_sigmas) && mirror_sigmas > 0, "mirror_sigmas", mirror_sigmas, "a finite value > 0");
  Require(Finite(mirror_min_speed) && mirror_min_speed >= 0, "mirror_min_speed", mirror_min_speed,
          "a finite value >= 0 [m/s]");
  Require(Finite(heading_gate_chi_square) && heading_gate_chi_square > 0, "heading_gate_chi_square",
          heading_gate_chi_square, "a finite value > 0 (a chi-square quantile with 1 degree of freedom)");
  Require(Finite(follower_fault_speed) && follower_fault_speed >= 0, "follower_fault_speed", follower_fault_speed,
          "a finite value >= 0 [m/s]");
  Require(Finite(follower_fault_turn_rate) && follower_fault_turn_rate >= 0, "follower_fault_turn_rate",
          follower_fault_turn_rate, "a finite value >= 0 [rad/s]");
}

LeaderEkf::LeaderEkf(const LeaderEkfParams& params) : params_(params) { params_.Validate(); }

LeaderEkf::Vector LeaderEkf::RelativeKinematics(const Vector& x, const FollowerCommand& u) {
  const double rho = x(kRho), beta = x(kBeta), phi = x(kRelativeHeading);
  const double v_i = x(kLeaderSpeed), omega_i = x(kLeaderTurnRate);
  Vector derivative;
  derivative(kRho) = v_i * std::cos(phi - beta) - u.v * std::cos(beta);
  derivative(kBeta) = (v_i * std::sin(phi - beta) + u.v * std::sin(beta)) / rho - u.omega;
  derivative(kRelativeHeading) = omega_i - u.omega;
  derivative(kLeaderSpeed) = 0;
  derivative(kLeaderTurnRate) = 0;
  return derivative;
}

LeaderEkf::Vector LeaderEkf::Transition(const Vector& x, const FollowerCommand& u, double dt,
                                        Matrix* state_jacobian, InputMatrix* input_jacobian) {
  const double rho = x(kRho), beta = x(kBeta), phi = x(kRelativeHeading);
  const double v_i = x(kLeaderSpeed), omega_i = x(kLeaderTurnRate);
  const Arc leader = ArcOf(omega_i, dt);
  const Arc follower = ArcOf(u.omega, dt);
  const double cos_beta = std::cos(beta), sin_beta = std::sin(beta);
  const double cos_phi = std::cos(phi), sin_phi = std::sin(phi);
  // Leader's displacement Rot(φ)·d_i in the follower's old frame.
  const double leader_dx = v_i * (cos_phi * leader.c - sin_phi * leader.s);
  const double leader_dy = v_i * (sin_phi * leader.c + cos_phi * leader.s);
  const double qx = rho * cos_beta + leader_dx - u.v * follower.c;
  const double qy = rho * sin_beta + leader_dy - u.v * follower.s;
  const double q2 = qx * qx + qy * qy;
  const double q_norm = std::sqrt(q2);

  Vector next;
  next(kRho) = q_norm;
  next(kBeta) = WrapAngle(std::atan2(qy, qx) - u.omega * dt);
  next(kRelativeHeading) = WrapAngle(phi + (omega_i - u.omega) * dt);
  next(kLeaderSpeed) = v_i;
  next(kLeaderTurnRate) = omega_i;

  if (state_jacobian == nullptr && input_jacobian == nullptr) return next;
  // ∂ρ'/∂q = qᵀ/|q|, ∂β'/∂q = (−q_y, q_x)/|q|² (the final rotation by −ω_jΔT keeps norms).
  const double q_safe = std::max(q_norm, 1e-300);
  const double drho_dqx = qx / q_safe, drho_dqy = qy / q_safe;
  const double dbeta_dqx = -qy / std::max(q2, 1e-300), dbeta_dqy = qx / std::max(q2, 1e-300);
  auto row_pair = [&](double dqx, double dqy, double* drho, double* dbeta) {
    *drho = drho_dqx * dqx + drho_dqy * dqy;
    *dbeta = dbeta_dqx * dqx + dbeta_dqy * dqy;
  };
  if (state_jacobian != nullptr) {
    Matrix& F = *state_jacobian;
    F.setIdentity();
    // ∂q/∂ρ = (cos β, sin β); ∂q/∂β = ρ(−sin β, cos β); ∂q/∂φ = J·Rot(φ)d_i;
    // ∂q/∂v_i = Rot(φ)(c, s); ∂q/∂ω_i = v_i Rot(φ)(c', s').
    row_pair(cos_beta, sin_beta, &F(kRho, kRho), &F(kBeta, kRho));
    row_pair(-rho * sin_beta, rho * cos_beta, &F(kRho, kBeta), &F(kBeta, kBeta));
    row_pair(-leader_dy, leader_dx, &F(kRho, kRelativeHeading), &F(kBeta, kRelativeHeading));
    row_pair(cos_phi * leader.c - sin_phi * leader.s, sin_phi * leader.c + cos_phi * leader.s,
             &F(kRho, kLeaderSpeed), &F(kBeta, kLeaderSpeed));
    row_pair(v_i * (cos_phi * leader.dc - sin_phi * leader.ds), v_i * (sin_phi * leader.dc + cos_phi * leader.ds),
             &F(kRho, kLeaderTurnRate), &F(kBeta, kLeaderTurnRate));
    F(kRelativeHeading, kLeaderTurnRate) = dt;
  }
  if (input_jacobian != nullptr) {
    InputMatrix& G = *input_jacobian;
    G.setZero();
    // ∂q/∂v_j = −(c, s); ∂q/∂ω_j = −v_j(c', s'); β' and φ' also lose ω_jΔT directly.
    row_pair(-follower.c, -follower.s, &G(kRho, 0), &G(kBeta, 0));
    row_pair(-u.v * follower.dc, -u.v * follower.ds, &G(kRho, 1), &G(kBeta, 1));
    G(kBeta, 1) -= dt;
    G(kRelativeHeading, 1) = -dt;
  }
  return next;
}

Eigen::Vector2d LeaderEkf::MeasurementModel(const Vector& x) { return x.head<2>(); }

LeaderEkf::MeasurementMatrix LeaderEkf::MeasurementJacobian() {
  MeasurementMatrix H = MeasurementMatrix::Zero();
  H(0, kRho) = 1;
  H(1, kBeta) = 1;
  return H;
}

void LeaderEkf::Clear() {
  mean_.setZero();
  covariance_.setIdentity();
  track_ = LeaderTrack::kUninitialized;
  seconds_since_measurement_ = 0;
  consecutive_rejections_ = 0;
  consecutive_heading_rejections_ = 0;
  seconds_since_heading_ = 1e9;
  fault_jacobian_.setZero();
}

void LeaderEkf::Reset(const Vector& mean, const Matrix& covariance) {
  if (!mean.allFinite() || !covariance.allFinite()) {
    throw std::invalid_argument("LeaderEkf::Reset: mean and covariance must be finite");
  }
  if (!covariance.isApprox(covariance.transpose(), 1e-9) || covariance.llt().info() != Eigen::Success) {
    throw std::invalid_argument("LeaderEkf::Reset: covariance must be symmetric positive definite");
  }
  mean_ = mean;
  covariance_ = covariance;
  track_ = LeaderTrack::kPredicting;
  seconds_since_measurement_ = 0;
  consecutive_rejections_ = 0;
  fault_jacobian_.setZero();
  Guard();
}

void LeaderEkf::Predict(double dt, const FollowerCommand& command) {
  constexpr double kMaxSubsteps = 1000;
  const double substeps = std::ceil(dt / params_.max_prediction_step - 1e-9);
  if (substeps > kMaxSubsteps) {
    // A gap this long (50 s at the defaults) is a loss, not a prediction:
    // the next measurement re-initializes.
    seconds_since_measurement_ += dt;
    return;
  }
  const int steps = std::max(1, static_cast<int>(substeps));
  const double h = dt / steps;
  const double follower_speed_var = params_.follower_speed_sigma * params_.follower_speed_sigma;
  const double follower_turn_var = params_.follower_turn_rate_sigma * params_.follower_turn_rate_sigma;
  Matrix F;
  InputMatrix G;
  for (int step = 0; step < steps; ++step) {
    mean_ = Transition(mean_, command, h, &F, &G);
    Matrix next = F * covariance_ * F.transpose();
    next.noalias() += G.col(0) * (follower_speed_var * G.col(0).transpose());
    next.noalias() += G.col(1) * (follower_turn_var * G.col(1).transpose());
    next(kLeaderSpeed, kLeaderSpeed) += params_.leader_acceleration_sigma * params_.leader_acceleration_sigma * h;
    next(kLeaderTurnRate, kLeaderTurnRate) +=
        params_.leader_angular_acceleration_sigma * params_.leader_angular_acceleration_sigma * h;
    covariance_ = next;
    fault_jacobian_ = F * fault_jacobian_ + G;
    if (!Guard()) return;
  }
  seconds_since_measurement_ += dt;
}

void LeaderEkf::InitializeFrom(const RangeBearing& measurement, bool keep_velocity) {
  const bool keep = keep_velocity && mean_.allFinite();
  mean_(kRho) = measurement.range;
  mean_(kBeta) = measurement.bearing;
  if (!keep) {
    mean_(kRelativeHeading) = params_.initial_relative_heading;
    mean_(kLeaderSpeed) = params_.initial_leader_speed;
    mean_(kLeaderTurnRate) = params_.initial_leader_turn_rate;
  }
  covariance_.setZero();
  covariance_(kRho, kRho) = measurement.range_sigma * measurement.range_sigma;
  covariance_(kBeta, kBeta) = measurement.bearing_sigma * measurement.bearing_sigma;
  covariance_(kRelativeHeading, kRelativeHeading) =
      params_.initial_relative_heading_sigma * params_.initial_relative_heading_sigma;
  covariance_(kLeaderSpeed, kLeaderSpeed) = params_.initial_leader_speed_sigma * params_.initial_leader_speed_sigma;
  covariance_(kLeaderTurnRate, kLeaderTurnRate) =
      params_.initial_leader_turn_rate_sigma * params_.initial_leader_turn_rate_sigma;
  seconds_since_measurement_ = 0;
  consecutive_rejections_ = 0;
  consecutive_heading_rejections_ = 0;
  fault_jacobian_.setZero();
  Guard();
}

MeasurementOutcome LeaderEkf::Update(const RangeBearing& measurement, double* chi_square) {
  *chi_square = 0;
  if (!Valid(measurement)) return MeasurementOutcome::kInvalid;
  if (track_ == LeaderTrack::kUninitialized) {
    InitializeFrom(measurement, false);
    return MeasurementOutcome::kInitialized;
  }
  if (Lost()) {
    InitializeFrom(measurement, true);
    return MeasurementOutcome::kReinitialized;
  }
  Eigen::Vector2d innovation;
  Eigen::Matrix2d S_inverse;
  const auto gate = [&](const Matrix& P, double* distance) {
    return Innovation(measurement, P, &innovation, &S_inverse, distance);
  };
  if (!gate(covariance_, chi_square)) return MeasurementOutcome::kInvalid;
  MeasurementOutcome accepted = MeasurementOutcome::kAccepted;
  if (!(*chi_square <= params_.gate_chi_square)) {
    // The follower-motion fault hypothesis (header comment): P + J Σ_f Jᵀ.
    bool fault_explains = false;
    if (params_.follower_fault_speed > 0 || params_.follower_fault_turn_rate > 0) {
      const Eigen::Vector2d fault_variance(params_.follower_fault_speed * params_.follower_fault_speed,
                                           params_.follower_fault_turn_rate * params_.follower_fault_turn_rate);
      const Matrix faulted =
          covariance_ + fault_jacobian_ * fault_variance.asDiagonal() * fault_jacobian_.transpose();
      double distance = 0;
      if (gate(faulted, &distance) && distance <= params_.gate_chi_square) {
        covariance_ = faulted;
        fault_explains = true;
        accepted = MeasurementOutcome::kAcceptedFollowerFault;
      }
    }
    if (!fault_explains) {
      if (++consecutive_rejections_ >= params_.max_consecutive_rejections) {
        InitializeFrom(measurement, false);
        return MeasurementOutcome::kReinitialized;
      }
      return MeasurementOutcome::kGated;
    }
  }
  Eigen::Matrix<double, kStateSize, 2> gain = covariance_.leftCols<2>() * S_inverse;
  if (accepted == MeasurementOutcome::kAcceptedFollowerFault) {
    // What the follower's fault explains says nothing of the leader's
    // velocity (header comment): a Schmidt update, v_i and ω_i not moved.
    // The Joseph form below keeps P right for this gain too.
    gain.row(kLeaderSpeed).setZero();
    gain.row(kLeaderTurnRate).setZero();
  }
  mean_.noalias() += gain * innovation;
  // Joseph form: stays symmetric positive definite under rounding.
  Matrix I_KH = Matrix::Identity();
  I_KH.leftCols<2>() -= gain;
  Matrix next = I_KH * covariance_ * I_KH.transpose();
  next.noalias() += gain.col(0) * (measurement.range_sigma * measurement.range_sigma * gain.col(0).transpose());
  next.noalias() += gain.col(1) * (measurement.bearing_sigma * measurement.bearing_sigma * gain.col(1).transpose());
  covariance_ = next;
  seconds_since_measurement_ = 0;
  consecutive_rejections_ = 0;
  fault_jacobian_.setZero();
  return accepted;
}

bool LeaderEkf::Innovation(const RangeBearing& measurement, const Matrix& P, Eigen::Vector2d* innovation,
                           Eigen::Matrix2d* S_inverse, double* distance) const {
  *innovation = Eigen::Vector2d(measurement.range - mean_(kRho), WrapAngle(measurement.bearing - mean_(kBeta)));
  Eigen::Matrix2d S = P.topLeftCorner<2, 2>();
  S(0, 0) += measurement.range_sigma * measurement.range_sigma;
  S(1, 1) += measurement.bearing_sigma * measurement.bearing_sigma;
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  if (!(det > 0) || !Finite(det)) return false;
  *S_inverse << S(1, 1) / det, -S(0, 1) / det, -S(1, 0) / det, S(0, 0) / det;
  *distance = innovation->dot(*S_inverse * *innovation);
  return Finite(*distance);
}

double LeaderEkf::SquaredMahalanobis(const RangeBearing& measurement) const {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!Valid(measurement) || track_ == LeaderTrack::kUninitialized || Lost()) return kInfinity;
  Eigen::Vector2d innovation;
  Eigen::Matrix2d S_inverse;
  double distance = 0;
  return Innovation(measurement, covariance_, &innovation, &S_inverse, &distance) ? distance : kInfinity;
}

MeasurementOutcome LeaderEkf::UpdateLeaderVelocity(const LeaderVelocityMeasurement& measurement) {
  const bool valid = Finite(measurement.v) && Finite(measurement.omega) && Finite(measurement.v_sigma) &&
                     Finite(measurement.omega_sigma) && measurement.v_sigma > 0 && measurement.omega_sigma > 0;
  if (!valid) return MeasurementOutcome::kInvalid;
  if (track_ == LeaderTrack::kUninitialized) return MeasurementOutcome::kNone;
  const Eigen::Vector2d innovation(measurement.v - mean_(kLeaderSpeed), measurement.omega - mean_(kLeaderTurnRate));
  Eigen::Matrix2d S = covariance_.bottomRightCorner<2, 2>();
  S(0, 0) += measurement.v_sigma * measurement.v_sigma;
  S(1, 1) += measurement.omega_sigma * measurement.omega_sigma;
  const double det = S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  if (!(det > 0) || !Finite(det)) return MeasurementOutcome::kInvalid;  // only with a corrupted P
  Eigen::Matrix2d S_inverse;
  S_inverse << S(1, 1) / det, -S(0, 1) / det, -S(1, 0) / det, S(0, 0) / det;
  const Eigen::Matrix<double, kStateSize, 2> gain = covariance_.rightCols<2>() * S_inverse;
  mean_.noalias() += gain * innovation;
  // Joseph form, as in Update.
  Matrix I_KH = Matrix::Identity();
  I_KH.rightCols<2>() -= gain;
  Matrix next = I_KH * covariance_ * I_KH.transpose();
  next.noalias() += gain.col(0) * (measurement.v_sigma * measurement.v_sigma * gain.col(0).transpose());
  next.noalias() += gain.col(1) * (measurement.omega_sigma * measurement.omega_sigma * gain.col(1).transpose());
  covariance_ = next;
  if (!Guard()) return MeasurementOutcome::kInvalid;
  ApplyLeaderConstraints();
  return MeasurementOutcome::kAccepted;
}

MeasurementOutcome LeaderEkf::UpdateHeading(const HeadingMeasurement& heading, bool just_initialized) {
  if (!Finite(heading.relative_heading) || !Finite(heading.sigma) || !(heading.sigma > 0)) {
    return MeasurementOutcome::kInvalid;
  }
  const double variance = heading.sigma * heading.sigma;
  const auto restart_heading = [&] {
    // φ from the measurement alone: its correlations with the rest are gone.
    mean_(kRelativeHeading) = WrapAngle(heading.relative_heading);
    covariance_.row(kRelativeHeading).setZero();
    covariance_.col(kRelativeHeading).setZero();
    covariance_(kRelativeHeading, kRelativeHeading) = variance;
    consecutive_heading_rejections_ = 0;
  };
  if (just_initialized) {
    restart_heading();
    return MeasurementOutcome::kInitialized;
  }
  const double innovation = WrapAngle(heading.relative_heading - mean_(kRelativeHeading));
  const double S = covariance_(kRelativeHeading, kRelativeHeading) + variance;
  if (!(S > 0) || !Finite(S)) return MeasurementOutcome::kInvalid;
  if (!(innovation * innovation / S <= params_.heading_gate_chi_square)) {
    if (++consecutive_heading_rejections_ >= params_.max_consecutive_rejections) {
      restart_heading();
      return MeasurementOutcome::kReinitialized;
    }
    return MeasurementOutcome::kGated;
  }
  // Scalar update, H = e_φ; Joseph form as for (ρ, β).
  const Vector gain = covariance_.col(kRelativeHeading) / S;
  mean_ += gain * innovation;
  Matrix I_KH = Matrix::Identity();
  I_KH.col(kRelativeHeading) -= gain;
  Matrix next = I_KH * covariance_ * I_KH.transpose();
  next.noalias() += gain * (variance * gain.transpose());
  covariance_ = next;
  consecutive_heading_rejections_ = 0;
  return MeasurementOutcome::kAccepted;
}

bool LeaderEkf::Lost() const {
  // The tolerance absorbs the rounding of summed steps (20 × 0.05 s is not 1 s).
  return seconds_since_measurement_ > params_.lost_after + 1e-9;
}

bool LeaderEkf::ApplyLeaderConstraints() {
  if (track_ == LeaderTrack::kUninitialized && !mean_.allFinite()) return false;
  bool mirrored = false;
  double& v = mean_(kLeaderSpeed);
  const bool constrained = params_.min_leader_speed > -params_.max_leader_speed;
  if (constrained && v < params_.min_leader_speed) {
    const double sigma_v = std::sqrt(std::max(covariance_(kLeaderSpeed, kLeaderSpeed), 0.0));
    const double below = params_.min_leader_speed - v;
    const bool heading_measured = seconds_since_heading_ <= params_.lost_after;
    if (!heading_measured && below > params_.mirror_sigmas * sigma_v && below > params_.mirror_min_speed) {
      // The mirror branch: the same ρ, β history with the leader facing the
      // other way and reversing. J P Jᵀ with J = diag(1, 1, 1, −1, 1) negates
      // v_i's row and column (its variance stays).
      v = -v;
      mean_(kRelativeHeading) = WrapAngle(mean_(kRelativeHeading) + kPiForMirror);
      covariance_.row(kLeaderSpeed) *= -1.0;
      covariance_.col(kLeaderSpeed) *= -1.0;
      mirrored = true;
    }
    v = std::max(v, params_.min_leader_speed);
  }
  v = std::clamp(v, -params_.max_leader_speed, params_.max_leader_speed);
  const double turn_limit =
      std::min(params_.max_leader_turn_rate, params_.max_leader_curvature * std::abs(v) + params_.turn_rate_margin);
  mean_(kLeaderTurnRate) = std::clamp(mean_(kLeaderTurnRate), -turn_limit, turn_limit);
  return mirrored;
}

bool LeaderEkf::Guard() {
  mean_(kBeta) = WrapAngle(mean_(kBeta));
  mean_(kRelativeHeading) = WrapAngle(mean_(kRelativeHeading));
  if (mean_(kRho) < params_.min_range) mean_(kRho) = params_.min_range;  // NaN fails below, not here
  mean_(kLeaderSpeed) = std::clamp(mean_(kLeaderSpeed), -params_.max_leader_speed, params_.max_leader_speed);
  mean_(kLeaderTurnRate) =
      std::clamp(mean_(kLeaderTurnRate), -params_.max_leader_turn_rate, params_.max_leader_turn_rate);
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  const bool ok = mean_.allFinite() && covariance_.allFinite() && (covariance_.diagonal().array() > 0).all();
  if (!ok) Clear();
  return ok;
}

LeaderEkfStep LeaderEkf::Step(double dt, const FollowerCommand& command, const RangeBearing* measurement,
                             const HeadingMeasurement* heading) {
  LeaderEkfStep report;
  FollowerCommand used = command;
  if (!Finite(command.v) || !Finite(command.omega)) {
    report.command_invalid = true;
    used = last_valid_command_;
  } else {
    last_valid_command_ = command;
  }
  if (track_ != LeaderTrack::kUninitialized) {
    if (!Finite(dt) || dt < 0) {
      report.dt_invalid = true;
    } else if (dt > 0) {
      Predict(dt, used);
      report.reset_by_guard = track_ == LeaderTrack::kUninitialized;
      if (report.reset_by_guard) track_ = LeaderTrack::kUninitialized;
    }
  }
  if (measurement != nullptr) {
    report.measurement = Update(*measurement, &report.innovation_chi_square);
    if (!Guard()) report.reset_by_guard = true;
  }
  const bool initialized_now = report.measurement == MeasurementOutcome::kInitialized ||
                               report.measurement == MeasurementOutcome::kReinitialized;
  if (heading != nullptr && !report.reset_by_guard && (track_ != LeaderTrack::kUninitialized || initialized_now)) {
    report.heading = UpdateHeading(*heading, initialized_now);
    if (!Guard()) report.reset_by_guard = true;
  }
  const bool heading_taken = report.heading == MeasurementOutcome::kAccepted ||
                             report.heading == MeasurementOutcome::kInitialized ||
                             report.heading == MeasurementOutcome::kReinitialized;
  if (heading_taken) {
    seconds_since_heading_ = 0;
  } else if (Finite(dt) && dt > 0) {
    seconds_since_heading_ += dt;
  }
  if (!report.reset_by_guard && track_ != LeaderTrack::kUninitialized) report.mirrored = ApplyLeaderConstraints();
  if (!report.reset_by_guard && report.measurement == MeasurementOutcome::kInitialized) {
    report.mirrored = ApplyLeaderConstraints();
  }
  const bool accepted = report.measurement == MeasurementOutcome::kAccepted ||
                        report.measurement == MeasurementOutcome::kAcceptedFollowerFault ||
                        report.measurement == MeasurementOutcome::kInitialized ||
                        report.measurement == MeasurementOutcome::kReinitialized;
  if (report.reset_by_guard) {
    track_ = LeaderTrack::kUninitialized;
  } else if (accepted) {
    track_ = LeaderTrack::kTracking;
  } else if (track_ != LeaderTrack::kUninitialized) {
    track_ = Lost() ? LeaderTrack::kLost : LeaderTrack::kPredicting;
  }
  report.track = track_;
  return report;
}

}  // namespace omniform::estimators
