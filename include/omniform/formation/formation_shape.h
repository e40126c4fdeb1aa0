#pragma once
// FormationShape: a formation's shape vectors r and control graph H, and the
// desired separations and bearings they imply (paper §IV-A).
//
// Frames and conventions (those of the controllers, eqs. 2–3): l_ij is the
// distance from the centre of leader R_i to the off-axis reference point
// P_j = (x_j + d cos θ_j, y_j + d sin θ_j) of follower R_j, and ψ_ij the
// angle of that vector in R_i's body frame (ψ = π: P_j straight behind R_i).
// Shape vectors r_j are robot centres in the formation frame {M}, fixed to
// R_1 (x forward, y left). At the formation's equilibrium on a straight
// path every robot has R_1's heading, so P_j = r_j + (d, 0) in {M} and the
// desired values of a pair follow from the shape alone (DesiredFromShape).
// Units: metres, radians.

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

#include "omniform/config/formation_config.h"
#include "omniform/formation/control_graph.h"

namespace omniform::formation {

struct SeparationBearing {
  double separation = 0.0;  ///< l [m]
  double bearing = 0.0;     ///< ψ [rad], in (-π, π]
};

/// The (l, ψ) of P_j seen from R_i when both are at their shape vectors with
/// {M}'s heading (see the header comment).
SeparationBearing DesiredFromShape(const Eigen::Vector2d& leader_centre,
                                   const Eigen::Vector2d& follower_centre, double d);

/// Eq. 24 as printed: ψ13^d = acos((l12² + l13² − l23²) / (2 l12 l13)) + ψ12^d.
/// It treats P_2 as R_2's centre (exact for d = 0) and puts R_3 on the
/// counter-clockwise side of l12. Nothing when the separations break the
/// triangle inequality.
std::optional<double> PaperEq24Psi13(double l12, double l13, double l23, double psi12);

/// The ψ13^d that makes l23 (centre of R_2 to P_3) equal `l23` when R_2 sits
/// at (l12, ψ12) and R_3 at separation l13, headings aligned as at
/// equilibrium: the exact form of eq. 24 for d > 0. `counter_clockwise`
/// picks the side of l12 that R_3 is on. Nothing when no such ψ13 exists.
std::optional<double> Psi13ForSeparations(double l12, double psi12, double l13, double l23, double d,
                                          bool counter_clockwise);

/// One edge of H with its desired values, from the config or the shape.
struct EdgeTarget {
  int from = 0;
  int to = 0;
  config::EdgeController controller = config::EdgeController::kSeparationBearing;
  SeparationBearing desired;
};

class FormationShape {
 public:
  /// From a config's formation (normally already validated: every robot has
  /// a shape vector, H keeps the rules); throws std::invalid_argument if not.
  static FormationShape FromConfig(const config::FormationConfig& formation, double d);

  const std::string& name() const { return name_; }
  int robot_count() const { return graph_.robot_count(); }
  const ControlGraph& graph() const { return graph_; }
  double d() const { return d_; }

  /// r_j in {M}; precondition 1 <= robot <= robot_count().
  Eigen::Vector2d ShapeVector(int robot) const { return shape_[static_cast<size_t>(robot)]; }
  /// Desired (l, ψ) of P_j from R_i for any pair, edge or not, from the shape.
  SeparationBearing Desired(int leader, int follower) const;
  /// The edges of H with their desired values (a config's l_m/psi_deg win
  /// over the shape).
  const std::vector<EdgeTarget>& targets() const { return targets_; }
  /// The desired values of edge i → j, or nothing if H has no such edge.
  std::optional<SeparationBearing> Target(int leader, int follower) const;
  /// This shape scaled about R_1 by `factor` > 0 (dilation, Remark 4).
  FormationShape Scaled(double factor) const;

 private:
  FormationShape(std::string name, ControlGraph graph, std::vector<Eigen::Vector2d> shape, double d,
                 std::vector<EdgeTarget> targets);

  std::string name_;
  ControlGraph graph_;
  std::vector<Eigen::Vector2d> shape_;  // index: robot id; [0] unused
  double d_ = 0.0;
  std::vector<EdgeTarget> targets_;
  std::vector<std::vector<int>> targets_into_;  // index: follower id; into targets_, in order
};

}  // namespace omniform::formation
