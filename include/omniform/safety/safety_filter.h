#pragma once
// SafetyFilter: a decentralized control-barrier-function filter between a
// follower's control law and its truck (docs/DESIGN.md "Safety filter"), on
// what the robot itself perceives — its own detections of teammates
// (R<i>.DETECTIONS: bearing, range) and its obstacle reading (R<i>.OBSTACLE)
// — never the simulator's truth. Robotarium-style barrier certificates, but
// each robot filters its own command on its own vision estimates.
//
// Formulation. P is the point d ahead of the robot's centre (the
// feedback-linearization point of the laws, eq. 2's P_j, gains.d). In the
// body frame its velocity is u = (u1, u2) = (v, d ω), so v = u1, ω = u2 / d.
// For each perceived point q_k (body frame, with its own velocity w_k when
// estimated, else static)
//     h_k = ||p − q_k||² − D_s²,   ḣ_k = 2 (p − q_k) · (u − w_k),
// and the barrier condition ḣ_k ≥ −γ h_k keeps {h_k ≥ 0} forward invariant:
//     2 (p − q_k) · u ≥ −γ h_k + 2 (p − q_k) · w_k                 (one row each).
// The filtered u minimizes ||u − u_nominal||² over those rows and the truck's
// limits (planar_qp.h, exact).
//
// In reverse the leading end is the rear: the point P' = (−d, 0), whose
// velocity is (u1, −u2), gets the same rows, h'_k = ||p' − q_k||² − D_s²:
//     2 M (p' − q_k) · u ≥ −γ h'_k + 2 (p' − q_k) · w_k,   M = diag(1, −1),
// on the reverse cone only (below). A reversing truck's P still moves, so
// P's rows hold there too.
//
// The car-like limits. |v| ≤ v_max is two rows. The curvature limit
// |ω| ≤ κ_max |v| is |u2| ≤ d κ_max |u1|: not convex, but exactly the union of
// two convex cones, forwards (u1 ≥ 0) and in reverse (u1 ≤ 0), each two rows.
// The QP is solved on each cone and the cheaper feasible answer taken, so the
// result is the exact minimizer over the truck's true (v, ω) set; no post-clip.
// The acceleration limit is left to the truck: the filter may ask for a stop
// at once, and the truck's a_max and lag τ (car_like_model.h) make the
// braking; the lagged closed loop τ s̈ + ṡ + γ s = 0 of the clearance s is
// overdamped, hence does not cross the boundary, for γ ≤ 1 / (4 τ)
// (1.67 /s for the default τ = 0.15 s).
//
// What is guaranteed: ||p − q_k|| ≥ D_s, and in reverse ||p' − q_k|| ≥ D_s
// too, i.e. the robot's centre keeps at least D_s − d from each point, D_s +
// d straight ahead, and D_s + d straight behind once it has reversed. A teammate's point
// is its collar (its centre) and an obstacle's the nearest point of its
// boundary, hence the two distances (SafetyFilterParams).
//
// Outcomes (a status, never an exception):
//  - the nominal command satisfies every row: it passes unchanged;
//  - else the QP's minimizer (filtered);
//  - no cone is feasible (the robot is already inside some D_s and cannot
//    leave fast enough): the rows of the points inside are relaxed to "do
//    not approach" (ḣ_k ≥ 0) and the QP solved again (recovering,
//    reported infeasible);
//  - still infeasible (a point inside moving towards the robot), a point
//    on P itself (within 1 µm: h has no gradient there), or a non-finite
//    nominal command: stop (0, 0), reported infeasible.
// A point that is not finite is ignored and counted; no point, no row.
//
// Units: metres, seconds, radians; points in the robot's body frame (x
// forward, y left) from its centre; velocities in m/s in that frame.

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/safety/planar_qp.h"

namespace omniform::safety {

struct SafetyFilterParams {
  double min_distance = 0.6;           ///< D_s [m] from P to a teammate's centre, > 0
  double obstacle_min_distance = 0.6;  ///< D_s [m] from P to an obstacle's boundary point, > 0
  double gamma = 1.0;                  ///< γ [1/s] of ḣ ≥ −γ h, > 0
  double offset = 0.1;                 ///< d [m] of P ahead of the centre (gains.d), > 0
  controllers::TruckLimits limits;     ///< v_max and κ_max
};

/// Throws std::invalid_argument naming the field unless every value is finite and in range.
void ValidateSafetyFilterParams(const SafetyFilterParams& params);

enum class PerceivedKind { kTeammate, kObstacle };

/// One point the robot perceives.
struct PerceivedPoint {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< [m] body frame, from the centre
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s] its own motion (world), in the body frame
  PerceivedKind kind = PerceivedKind::kTeammate;
  int id = 0;  ///< the teammate's robot number; 0 for an obstacle
};

enum class SafetyOutcome {
  kPassed,      ///< nominal satisfies every barrier row: unchanged
  kFiltered,    ///< the QP's minimizer
  kRecovering,  ///< infeasible; the points already inside relaxed to "do not approach"
  kStopped,     ///< infeasible even so, or a non-finite nominal: (0, 0)
};
const char* ToString(SafetyOutcome outcome);

struct SafetyReport {
  controllers::VelocityCommand nominal;
  controllers::VelocityCommand command;  ///< what the truck is told
  SafetyOutcome outcome = SafetyOutcome::kPassed;
  bool intervened = false;       ///< command ≠ nominal
  bool infeasible = false;       ///< kRecovering or kStopped
  int constraints = 0;           ///< P's barrier rows (points that can bind at the truck's top speed); P''s not counted
  int active_constraints = 0;    ///< barrier rows of the answer's cone (P''s too in reverse) holding with equality
  int ignored_points = 0;        ///< points with a non-finite position or velocity
  int dropped_points = 0;        ///< beyond kMaxPoints (the farthest, by h, are dropped; P' capped alike)
  double min_clearance_m = 0.0;  ///< min_k ||p − q_k|| − D_s,k over the points (+inf without any)
  /// [rad] body-frame bearing, from the centre, of the point that binds: of
  /// the active rows the one of smallest h (the nearest to its boundary);
  /// when stopped, the row of smallest h. NaN when passed, or no row binds.
  double binding_bearing = std::numeric_limits<double>::quiet_NaN();
  /// E.g. "filtered v 0.50->0.12 m/s w 0.00->0.00 rad/s, 1/2 active", or "" when passed.
  std::string Describe() const;
};

class SafetyFilter {
 public:
  /// At most this many barrier rows (with the 4 rows of a cone: 32 in the QP).
  static constexpr int kMaxPoints = 28;

  /// Throws std::invalid_argument on bad params (ValidateSafetyFilterParams).
  explicit SafetyFilter(const SafetyFilterParams& params);

  /// The command closest to `nominal` that keeps every perceived point's
  /// barrier (header comment). `nominal` should already be within the
  /// truck's limits (the laws' SaturateCommand); a nominal that keeps every
  /// barrier passes unchanged whatever it is. Never throws.
  SafetyReport Filter(const controllers::VelocityCommand& nominal, const std::vector<PerceivedPoint>& points) const;
  SafetyReport Filter(const controllers::VelocityCommand& nominal, const PerceivedPoint* points, int count) const;

  const SafetyFilterParams& params() const { return params_; }

 private:
  SafetyFilterParams params_;
  double max_curvature_;  ///< κ_max [1/m]
  double max_point_speed_;  ///< [m/s] the largest |u| the truck can give P
};

/// The points of the previous frame as seen after the robot held `command`
/// for `dt` seconds (a unicycle arc; each point moved by its own velocity):
/// how a rejected frame's perception is bridged. Points stay in the body
/// frame; non-finite input gives the points unchanged.
std::vector<PerceivedPoint> MoveWithOwnMotion(const std::vector<PerceivedPoint>& points,
                                              const controllers::VelocityCommand& command, double dt);

}  // namespace omniform::safety
