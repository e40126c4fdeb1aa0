#pragma once
// LeaderEkf: the decentralized leader observer of §V-A (Fig. 8). Follower R_j
// estimates, from its own range and bearing measurements of leader R_i
// (eq. 25) and its own commanded velocities (v_j, ω_j), the relative pose of
// the leader and the leader's linear and angular velocity — the feed-forward
// terms its controller needs. Pure core: no threads, no I/O, no clock; the
// caller passes the time step. Units: metres, seconds, radians.
//
// State (n = 5), in this order:
//   x = [ρ, β, φ, v_i, ω_i]
//   ρ = ρ_ij  separation of the robots' reference points [m]
//   β = β_ij  bearing of R_i in R_j's body frame, zero along R_j's heading,
//             counter-clockwise positive [rad, wrapped to (−π, π]]
//   φ = θ_i − θ_j  relative heading [rad, wrapped]
//   v_i, ω_i  the leader's linear [m/s] and angular [rad/s] velocity
// Input u = [v_j, ω_j], the follower's commanded velocities.
//
// Measurement (eq. 25): z = [ρ, β] with ρ² = (x_i−x_j)² + (y_i−y_j)² and
//   β = atan2(y_i − y_j, x_i − x_j) − θ_j.
// Eq. 25 adds a constant π/2, which only moves the zero of the camera's bearing;
// detection_t.bearing is in the observer's body frame (zero along the heading),
// so it is left out here. H = [I₂ 0] (what eq. 33 means once the state has
// five entries). R = diag(range_sigma², bearing_sigma²) from the detection.
//
// Relative kinematics, derived from eqs. 1 and 25 (eqs. 26–27 of the extracted
// paper text are garbled). Let Δp = p_i − p_j and λ = atan2(Δp) = θ_j + β. With
// ṗ_i = v_i(cos θ_i, sin θ_i) and ṗ_j = v_j(cos θ_j, sin θ_j):
//   ρ̇ = Δp·Δṗ/ρ       = v_i cos(φ − β) − v_j cos β
//   λ̇ = (Δp × Δṗ)/ρ²  = (v_i sin(φ − β) + v_j sin β)/ρ
//   β̇ = λ̇ − ω_j       = (v_i sin(φ − β) + v_j sin β)/ρ − ω_j
//   φ̇ = ω_i − ω_j,  v̇_i = 0,  ω̇_i = 0   (+ process noise)
// (the paper's α_ij = β_ij + θ_j − θ_i is −(φ − β)). Observability: with
// v_i ≠ 0 the two measured rates fix (v_i, φ) and the change of φ fixes ω_i;
// with v_i = 0 the relative heading is unobservable (its covariance stays
// large, nothing diverges).
//
// Discrete model (eq. 29), exact for velocities held over the step: each
// robot moves on its arc, d(v, ω) = v·(sin ωΔT/ω, (1 − cos ωΔT)/ω) in its own
// frame (series near ω = 0). In R_j's old frame the leader ends at
//   q = ρ(cos β, sin β) + Rot(φ) d(v_i, ω_i) − d(v_j, ω_j),
// so ρ' = |q|, β' = atan2(q) − ω_jΔT, φ' = φ + (ω_i − ω_j)ΔT; v_i, ω_i held.
// RelativeKinematics() is the continuous model above; Transition() is the
// discrete one with its analytic Jacobians (both checked numerically in
// tests/estimators/leader_ekf_test.cc).
//
// Process noise: the leader's velocities are random walks driven by white
// accelerations (spectral densities σ_a², σ_α²: Q_vv = σ_a²ΔT, Q_ωω = σ_α²ΔT),
// and the follower's executed velocities differ from the commanded ones by
// held white errors (σ_vj, σ_ωj): Q += G_u diag(σ_vj², σ_ωj²) G_uᵀ, G_u = ∂F/∂u.
//
// The leader is a car-like truck (DESIGN.md "Simulator"; the paper's
// Clodbusters), which the measurements alone do not say: (v_i, φ, ω_i) and
// (−v_i, φ + π, ω_i) predict exactly the same ρ and β for ever — the leader
// driving forward, or reversing while facing the other way. The paper is
// silent on it; a filter left free drifts to the mirror as readily as to the
// truth, and its ψ (computed from φ) is then wrong by up to π. What resolves
// it is what the leader can do (estimate projection onto the feasible set,
// after every predict and update):
//   v_i ≥ min_leader_speed (0: a formation leader drives forward). A mean
//     that crosses below it by more than mirror_sigmas standard deviations
//     (and mirror_min_speed), with no heading measured (below) within
//     lost_after, is the mirror: the state is flipped,
//     (v_i, φ) → (−v_i, φ + π), with P ← J P Jᵀ, J = diag(1, 1, 1, −1, 1);
//     a smaller crossing is clamped (a leader at rest looks like either).
//   |v_i| ≤ max_leader_speed; |ω_i| ≤ max_leader_curvature · |v_i| +
//     turn_rate_margin (Ackermann steering: no turning on the spot).
//
// The relative heading measured (§V-B's pair-wise localization): when the
// leader sees the follower too, at bearing β_ji in its own frame, the two
// lines of sight are one line, θ_j + β_ij = θ_i + β_ji + π, so
//   z_φ = β_ij − β_ji + π = φ,  H_φ = e_φ,  R_φ = σ²_β,ij + σ²_β,ji
// (β_ij the follower's own bearing of the leader). Fused after the
// range-bearing update as a scalar update, gated at χ²₁ (heading_gate_chi_square,
// 10.83 = 99.9 %); max_consecutive_rejections gated headings in a row reset φ
// to the measurement (its cross-covariances cleared). At (re-)initialization
// with a heading at hand, φ starts from it instead of the prior: the leader's
// heading is then observable from the first frame, not only once both have
// moved enough to tell it from the motion (and the mirror cannot arise).
//
// A follower whose truck does not do what its model says (held back, pushed,
// just released with its modelled speed far from the real one) is not an
// outlier of the leader's measurement but of the follower's own input, and
// the paper's filter, which takes the command as executed (eq. 29), has no
// room for it: every innovation is gated, the filter re-initializes with φ,
// v_i, ω_i at their prior, and the feed-forward of eqs. 2–3 runs on a
// leader at rest for as long as the fault lasts. With a fault bound set
// (follower_fault_speed, follower_fault_turn_rate > 0: what the truck can do
// at all, its top speed and top turn rate), a measurement that fails the gate
// is tried once more against the second hypothesis "since the last accepted
// measurement the follower's executed (v_j, ω_j) differed from the modelled
// one by a constant error of that size": its effect on the state is J δu,
// with J = Σ_k (Π F) G_k the input Jacobians propagated over the interval
// (held errors move the state along one direction, not a random walk), so
// the innovation covariance becomes S + H J Σ_f Jᵀ Hᵀ. If the measurement
// passes the same gate under it, it is fused with P + J Σ_f Jᵀ and a gain
// whose v_i and ω_i rows are zero (kAcceptedFollowerFault; a Schmidt update:
// what the follower's fault explains says nothing of the leader's velocity,
// which a constant input error does not touch at first order): ρ, β and φ
// follow what is seen, and no re-initialization throws the leader's
// velocity away. An outlier beyond what the truck could have done in the
// interval is still gated. The frames the nominal gate lets through during
// such a fault still read as a faster leader: (ρ, β) alone cannot tell the
// two apart, the leader's own commands can (leader_observer.h,
// use_leader_commands). (The paper is silent on a follower that cannot move;
// its §VI-B.2 restraint is exactly that case.)
//
// Run-time outcomes are status values, never exceptions: a missing frame
// predicts only (covariance grows); an innovation whose squared Mahalanobis
// distance exceeds the gate (χ²₂ quantile, 13.82 = 99.9 % by default) is
// rejected and reported; several rejections in a row mean the state no
// longer explains what is seen, so the filter re-initializes from the
// measurement with φ, v_i, ω_i back at their prior (keeping them would keep
// the error that caused the rejections); a measurement after more than
// `lost_after` seconds without one re-initializes ρ, β and keeps the
// velocities; a non-finite measurement or command is rejected; a
// non-finite or non-positive covariance (never expected) resets the filter.
// Only bad parameters throw (std::invalid_argument naming the field).

#include <Eigen/Core>

namespace omniform::estimators {

/// Settings of the leader observer; defaults fit the paper's trucks at ΔT = 50 ms.
struct LeaderEkfParams {
  double leader_acceleration_sigma = 0.05;          ///< σ_a, m/s² per √Hz (v_i random walk)
  double leader_angular_acceleration_sigma = 0.05;  ///< σ_α, rad/s² per √Hz (ω_i random walk)
  double follower_speed_sigma = 0.01;               ///< σ_vj, m/s, executed − commanded v_j
  double follower_turn_rate_sigma = 0.01;           ///< σ_ωj, rad/s, executed − commanded ω_j
  double initial_relative_heading = 0.0;            ///< prior mean of φ at (re-)initialization, rad
  double initial_relative_heading_sigma = 0.7;      ///< rad
  double initial_leader_speed = 0.0;                ///< prior mean of v_i, m/s
  double initial_leader_speed_sigma = 0.5;          ///< m/s
  double initial_leader_turn_rate = 0.0;            ///< prior mean of ω_i, rad/s
  double initial_leader_turn_rate_sigma = 0.5;      ///< rad/s
  double gate_chi_square = 13.8155;                 ///< χ²₂ at 99.9 %: larger innovations are outliers
  int max_consecutive_rejections = 5;               ///< then re-initialize from the measurement
  double lost_after = 1.0;                          ///< s without a measurement → kLost
  double max_prediction_step = 0.05;                ///< s; a longer dt is integrated in sub-steps
  double min_range = 0.05;                          ///< m; ρ is kept above (β is singular at 0)
  double max_leader_speed = 5.0;                    ///< m/s; |v_i| is clamped (guard, not a model)
  double max_leader_turn_rate = 10.0;               ///< rad/s; |ω_i| is clamped
  /// m/s; v_i is kept at or above it (header comment). −max_leader_speed:
  /// the leader may reverse (no constraint, no mirror resolution).
  double min_leader_speed = 0.0;
  double max_leader_curvature = 1.75;               ///< 1/m, tan φ_max / L of the leader's truck (> 0)
  double turn_rate_margin = 0.1;                    ///< rad/s, added to κ_max |v_i| (≥ 0)
  double mirror_sigmas = 2.0;                       ///< v_i below min by this many σ_v: the mirror (> 0)
  double mirror_min_speed = 0.05;                   ///< m/s, and by at least this much (≥ 0)
  double heading_gate_chi_square = 10.828;          ///< χ²₁ at 99.9 %: larger heading innovations are outliers
  /// m/s, ≥ 0: σ of the follower's executed v_j from its model under the
  /// fault hypothesis (header comment), the top speed of the paper's truck
  /// (controllers::TruckLimits); 0 with follower_fault_turn_rate 0: no such
  /// hypothesis, the paper's filter.
  double follower_fault_speed = 1.0;
  double follower_fault_turn_rate = 1.75;           ///< rad/s, ≥ 0: the same for ω_j (top speed · tan 30° / 0.33 m)

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

/// One range-bearing measurement of the leader (the fields of detection_t).
struct RangeBearing {
  double range = 0;          ///< m
  double bearing = 0;        ///< rad, follower's body frame
  double range_sigma = 0;    ///< m, > 0
  double bearing_sigma = 0;  ///< rad, > 0
};

/// The relative heading φ = θ_i − θ_j from the two robots' bearings of each
/// other (header comment).
struct HeadingMeasurement {
  double relative_heading = 0;  ///< rad
  double sigma = 0;             ///< rad, > 0
};

/// The leader's own velocity as its commands say (the leader's command_t
/// through its truck's drive model, follower_motion_model.h): a direct
/// measurement of the states v_i, ω_i (LeaderObserverParams::use_leader_commands).
struct LeaderVelocityMeasurement {
  double v = 0;              ///< m/s
  double omega = 0;          ///< rad/s
  double v_sigma = 0;        ///< m/s, > 0: executed − modelled v_i (a push, slip)
  double omega_sigma = 0;    ///< rad/s, > 0
};

/// The follower's commanded velocities (command_t.v, command_t.omega).
struct FollowerCommand {
  double v = 0;      ///< m/s
  double omega = 0;  ///< rad/s
};

/// Track state; the values are leader_estimate_t's STATUS_* constants.
enum class LeaderTrack : int {
  kUninitialized = 0,
  kTracking = 1,    ///< a measurement was accepted this step
  kPredicting = 2,  ///< no accepted measurement this step; covariance grows
  kLost = 3,        ///< longer than lost_after without a measurement; do not use
};

/// What became of this step's measurement.
enum class MeasurementOutcome {
  kNone,           ///< no measurement was given
  kAccepted,       ///< EKF update
  kAcceptedFollowerFault,  ///< gated, then taken under the follower-motion fault hypothesis (header comment)
  kInitialized,    ///< first measurement: ρ, β from it, the rest from the prior
  kReinitialized,  ///< after a long loss or repeated rejections
  kGated,          ///< innovation outside the χ² gate: rejected as an outlier
  kInvalid,        ///< non-finite value, non-positive range or sigma: rejected
};

/// Report of one Step().
struct LeaderEkfStep {
  LeaderTrack track = LeaderTrack::kUninitialized;
  MeasurementOutcome measurement = MeasurementOutcome::kNone;
  double innovation_chi_square = 0;  ///< νᵀS⁻¹ν of the measurement, 0 if none
  bool command_invalid = false;      ///< non-finite command: the last valid one was used
  bool dt_invalid = false;           ///< non-finite or negative dt: no prediction
  bool reset_by_guard = false;       ///< the state became non-finite and was cleared
  bool mirrored = false;             ///< the state was flipped to the forward-driving branch
  MeasurementOutcome heading = MeasurementOutcome::kNone;  ///< what became of the heading measurement
};

class LeaderEkf {
 public:
  static constexpr int kStateSize = 5;
  static constexpr int kRho = 0, kBeta = 1, kRelativeHeading = 2, kLeaderSpeed = 3, kLeaderTurnRate = 4;
  using Vector = Eigen::Matrix<double, kStateSize, 1>;
  using Matrix = Eigen::Matrix<double, kStateSize, kStateSize>;
  using InputMatrix = Eigen::Matrix<double, kStateSize, 2>;
  using MeasurementMatrix = Eigen::Matrix<double, 2, kStateSize>;

  /// Throws std::invalid_argument if params.Validate() does.
  explicit LeaderEkf(const LeaderEkfParams& params = {});

  /// One filter cycle: predict over dt [s] with the command held since the
  /// previous step, then update with the measurement if one is given
  /// (nullptr: the frame was missing, corrupt, or the leader not seen).
  LeaderEkfStep Step(double dt, const FollowerCommand& command, const RangeBearing* measurement,
                     const HeadingMeasurement* heading = nullptr);

  /// Updates v_i, ω_i with the leader's velocity from its own commands (a
  /// linear measurement, H = [0 0 0 I₂]; no gate: its error is the model's,
  /// not an outlier's). It makes v_i, ω_i observable on their own: from the
  /// range-bearing alone only the relative motion is, and a follower held
  /// back by a load (executed v_j below its model) is read as a faster
  /// leader, which the feed-forward of eqs. 2–3 / 15–16 then integrates.
  /// Nothing happens before the filter is initialized (kNone); kInvalid for
  /// a non-finite value or a sigma ≤ 0.
  MeasurementOutcome UpdateLeaderVelocity(const LeaderVelocityMeasurement& measurement);

  /// νᵀS⁻¹ν of `measurement` against the current state (ν its innovation,
  /// S = H P Hᵀ + R), to choose among several candidates of one leader in a
  /// frame (leader_observer.h); +∞ before initialization, once lost, or for
  /// an invalid measurement.
  double SquaredMahalanobis(const RangeBearing& measurement) const;

  /// Forgets everything; the next measurement initializes.
  void Clear();
  /// Sets the estimate explicitly (e.g. from another source). Throws
  /// std::invalid_argument for a non-finite mean or a covariance that is not
  /// symmetric positive definite.
  void Reset(const Vector& mean, const Matrix& covariance);

  LeaderTrack track() const { return track_; }
  bool initialized() const { return track_ != LeaderTrack::kUninitialized; }
  const Vector& mean() const { return mean_; }
  const Matrix& covariance() const { return covariance_; }
  double seconds_since_measurement() const { return seconds_since_measurement_; }
  const LeaderEkfParams& params() const { return params_; }

  /// Continuous relative kinematics ẋ = f(x, u) (header comment), noise-free.
  static Vector RelativeKinematics(const Vector& x, const FollowerCommand& u);
  /// Discrete transition x(k+1) = F(x(k), u(k)) over dt, exact for held
  /// velocities; fills the Jacobians ∂F/∂x and ∂F/∂u if non-null.
  /// Precondition: x finite with ρ > 0 (the filter keeps ρ ≥ min_range).
  static Vector Transition(const Vector& x, const FollowerCommand& u, double dt,
                           Matrix* state_jacobian = nullptr, InputMatrix* input_jacobian = nullptr);
  /// h(x) = [ρ, β]ᵀ and its Jacobian H = [I₂ 0].
  static Eigen::Vector2d MeasurementModel(const Vector& x);
  static MeasurementMatrix MeasurementJacobian();

 private:
  void Predict(double dt, const FollowerCommand& command);
  MeasurementOutcome Update(const RangeBearing& measurement, double* chi_square);
  MeasurementOutcome UpdateHeading(const HeadingMeasurement& heading, bool just_initialized);
  void InitializeFrom(const RangeBearing& measurement, bool keep_velocity);
  bool Guard();  // clamps, wraps, symmetrizes; false if the state was non-finite and got cleared
  bool Lost() const;
  /// ν and νᵀS⁻¹ν for covariance P, with S⁻¹ for the gain; false for a
  /// singular S (only with a corrupted P).
  bool Innovation(const RangeBearing& measurement, const Matrix& P, Eigen::Vector2d* innovation,
                  Eigen::Matrix2d* S_inverse, double* distance) const;
  /// The car-like leader's feasible set (header comment); true if it flipped the state.
  bool ApplyLeaderConstraints();

  LeaderEkfParams params_;
  Vector mean_ = Vector::Zero();
  Matrix covariance_ = Matrix::Identity();
  LeaderTrack track_ = LeaderTrack::kUninitialized;
  FollowerCommand last_valid_command_{};
  double seconds_since_measurement_ = 0;
  int consecutive_rejections_ = 0;
  /// J of the fault hypothesis (header comment): ∂x/∂(constant input error)
  /// accumulated since the last accepted range-bearing measurement.
  InputMatrix fault_jacobian_ = InputMatrix::Zero();
  int consecutive_heading_rejections_ = 0;
  /// [s] since a heading measurement was taken; while below lost_after the
  /// mirror is settled by measurement and v_i is only clamped, never flipped.
  double seconds_since_heading_ = 1e9;
};

}  // namespace omniform::estimators
