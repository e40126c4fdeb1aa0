#pragma once
// Formations (shape vectors + control graphs), gains and switching of §III–IV.
// Units: metres, seconds, radians, kilograms (the YAML spells the unit in
// each key; angles there are in degrees). Keys: configs/README.md.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/config_node.h"

namespace omniform::config {

/// The controller an edge of the control graph stands for (paper §III).
enum class EdgeController {
  kSeparationBearing,      ///< "SBC", SB_ijC, eqs. 2–3; one incoming edge
  kSeparationSeparation,   ///< "SSC", S_ik S_jk C, eqs. 20–21; two incoming edges
  kDilation,               ///< "DILATION", SB_12 B_123, eqs. 15–16; two incoming edges
  kSeparationObstacle,     ///< "SDOC", SD_oC, eqs. 12–13; one incoming edge
};

/// An edge i → j of a control graph: R_j keeps a constraint with R_i.
struct EdgeConfig {
  int from = 0;                  ///< leader i (< to)
  int to = 0;                    ///< follower j
  EdgeController controller = EdgeController::kSeparationBearing;
  std::optional<double> separation;  ///< [m] l_ij^d; absent: from the shape vectors
  std::optional<double> bearing;     ///< [rad] ψ_ij^d; absent: from the shape vectors
};

/// A robot's place in the formation frame (shape vector r of DESIGN.md).
struct ShapePoint {
  int robot = 0;
  double x = 0.0;  ///< [m] forward of the lead robot
  double y = 0.0;  ///< [m] left of the lead robot
};

/// A named formation: shape + control graph (acyclic, edges from lower to
/// higher id, at most two incoming edges per robot, every follower reached).
struct FormationConfig {
  std::string name;
  std::vector<ShapePoint> shape;  ///< one per robot
  std::vector<EdgeConfig> edges;
};

struct FormationsConfig {
  std::string initial;      ///< name of the formation at t = 0 (default: the first)
  std::string on_obstacle;  ///< formation to switch to near obstacles ("" = none; §VI-B.3)
  std::vector<FormationConfig> shapes;
  double switch_distance = 1.5;     ///< [m] an obstacle ahead of R_1 nearer than this switches
  double ahead_half_angle = 0.7854;  ///< [rad] "ahead": within this of R_1's heading (45°)
  double clear_time = 2.0;          ///< [s] nothing ahead for this long switches back
  /// [s] how a follower's desired values move at a change of formation
  /// (formation/formation_transition.h): 0, the polar ramp round each leader
  /// at 0.2 m/s; T > 0, its place moves along the straight segment to the
  /// new one over T, smoothly, with the rates fed forward to the laws.
  double transition_time = 0.0;
};

// ---------------------------------------------------- control, switching

/// Gains of the feedback-linearized controllers (paper §III).
struct GainsParams {
  double k1 = 1.0;  ///< [1/s] separation gain, > 0
  double k2 = 1.0;  ///< [1/s] bearing gain, > 0
  double ko = 1.0;  ///< [1/s] obstacle-distance gain of SDoC, > 0
  double d = 0.1;   ///< [m] offset of the reference point P_j, > 0
  /// Feed the leaders' estimated velocities forward (u_i in F of eqs. 2–3,
  /// 12–13, 15–16, 20–21); false: v_i = ω_i = 0 there, pure feedback on the
  /// estimated relative state (the "feed-forward on vs off" runs, Figs. 16–17).
  bool feed_forward = true;
  /// With feed_forward: also the leaders' turn rates ω_i (F1 of eqs. 2–3,
  /// F2 of 15–16); false: v_i only, ω_i = 0 there. In a chain of SB_ijC
  /// followers (an in-line convoy) the exact cancellation of ω_i makes each
  /// follower's place swing with its leader's heading, l behind it, so a
  /// weave grows down the chain at every frequency; without ω_i the bearing
  /// follows at the rate k2, and a weave does not grow while k2 ≤ v / l
  /// (docs/DESIGN.md "Controllers"; tools/gen-scale-configs).
  bool feed_forward_turn_rate = true;
  /// SB_ijC's rejoin: while |l^d − l| > rejoin_fraction · l^d, k2 is scaled by
  /// (rejoin_fraction · l^d / |l^d − l|)², so that a follower far from its
  /// place closes the separation first, at a closing speed its truck can
  /// stop from (separation_bearing_controller.h); 0: the paper's constant k2
  /// and eq. 4's approach. The default 0.4 (docs/DESIGN.md "Controllers").
  double rejoin_fraction = 0.4;
};

/// Switching boundaries of §IV (Figs. 6–7) and anti-chatter settings.
struct SwitchingParams {
  double r1 = 1.5;           ///< [m] range within which both leaders are usable; r1 < r2
  double r2 = 3.0;           ///< [m] maximum detection range
  double delta_safe = 0.8;   ///< [m] obstacle safety region δ_safe
  double delta_o = 0.5;      ///< [m] desired distance to an obstacle δ_o; < δ_safe
  double dwell = 0.5;        ///< [s] minimum time in a mode before leaving it
  double hysteresis = 0.05;  ///< [m] margin added to a boundary when crossing back
  /// [m] >= 0: a follower's place moves sideways so that P's track clears an
  /// obstacle point ahead by this much (formation/pass_clearance.h); 0: off,
  /// the paper's switching alone.
  double pass_clearance = 0.0;
};

/// Reads the `formations` map (initial, on_obstacle, shapes).
FormationsConfig ReadFormationsConfig(const ConfigNode& node);
/// Reads the `gains` map.
GainsParams ReadGainsParams(const ConfigNode& node);
/// Reads the `switching` map.
SwitchingParams ReadSwitchingParams(const ConfigNode& node);
/// YAML spellings: SBC, SSC, DILATION, SDOC.
const EnumNames<EdgeController>& EdgeControllerNames();
std::string ToString(EdgeController controller);

}  // namespace omniform::config
