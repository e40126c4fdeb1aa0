#pragma once
// A car-like truck's limits and the explicit saturation of a commanded
// (v, ω) to them (docs/DESIGN.md "Controllers"; the Clodbuster trucks of the paper's §VI).
//
// The laws of §III output (v, ω) of a unicycle. A Clodbuster-like truck has
// Ackermann steering, ω = v tan φ / L with |φ| ≤ φ_max, hence a minimum
// turning radius R_min = L / tan φ_max and |ω| ≤ |v| / R_min; its speed is
// bounded and it cannot change speed faster than its acceleration limit.
//
// Saturation breaks exact linearization: while any limit clips the command,
// ż ≠ p, the closed loop is no longer eq. 4 (or 14, 17, 22), the exponential
// rate k is lost and the error may grow (in particular a car cannot turn on
// the spot, so |ω| is zero at v = 0). The report says which limit clipped
// and by how much, so that the controller agent publishes it with the mode.
//
// Units: metres, seconds, radians.

#include <optional>
#include <string>

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

struct TruckLimits {
  double wheelbase = 0.33;               ///< L [m], > 0
  double max_steering_angle = 0.5235988; ///< φ_max [rad], in (0, π/2)
  double max_speed = 1.0;                ///< [m/s], > 0; the same forwards and in reverse
  double max_acceleration = 1.0;         ///< [m/s²], > 0
  double velocity_time_constant = 0.15;  ///< τ [s], ≥ 0: first-order response of v (car_like_model.h)

  /// tan φ_max / L [1/m].
  double MaxCurvature() const;
  /// L / tan φ_max [m].
  double MinTurningRadius() const;
};

/// Throws std::invalid_argument naming the field unless every limit is in range.
void ValidateTruckLimits(const TruckLimits& limits);

/// A saturated command and what was clipped.
struct SaturationReport {
  VelocityCommand requested;   ///< what the law asked for
  VelocityCommand command;     ///< what the truck is told: within every limit
  bool speed_clipped = false;         ///< |v| > max_speed
  bool acceleration_clipped = false;  ///< |v − v_previous| > max_acceleration · dt
  bool turn_rate_clipped = false;     ///< |ω| > |v| / R_min (v after the two clips above)
  bool Any() const { return speed_clipped || acceleration_clipped || turn_rate_clipped; }
  /// E.g. "speed v 1.40->1.00 m/s; turn rate w 2.00->1.75 rad/s", or "" when nothing was clipped.
  std::string Describe() const;
};

/// Clips `requested` to `limits` in this order: |v| ≤ max_speed; then, when
/// `previous_v` is given, |v − previous_v| ≤ max_acceleration · dt; then
/// |ω| ≤ |v| · MaxCurvature() for that v (ω keeps its sign). A non-finite
/// request gives a zero command with every flag set. Throws
/// std::invalid_argument on bad limits or a negative dt.
SaturationReport SaturateCommand(const VelocityCommand& requested, const TruckLimits& limits,
                                 std::optional<double> previous_v = std::nullopt, double dt = 0.0);

}  // namespace omniform::controllers
