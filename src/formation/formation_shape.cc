#include "omniform/formation/formation_shape.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace omniform::formation {

namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapAngle(double angle) {
  angle = std::remainder(angle, 2.0 * kPi);  // in [-π, π]
  return angle <= -kPi ? angle + 2.0 * kPi : angle;
}

// acos of a ratio that may leave [-1, 1] only by rounding; nothing if by more.
std::optional<double> SafeAcos(double ratio) {
  constexpr double kRounding = 1e-12;
  if (!std::isfinite(ratio) || std::abs(ratio) > 1.0 + kRounding) return std::nullopt;
  return std::acos(std::clamp(ratio, -1.0, 1.0));
}

}  // namespace

SeparationBearing DesiredFromShape(const Eigen::Vector2d& leader_centre,
                                   const Eigen::Vector2d& follower_centre, double d) {
  const Eigen::Vector2d to_point = follower_centre + Eigen::Vector2d(d, 0.0) - leader_centre;
  return {to_point.norm(), WrapAngle(std::atan2(to_point.y(), to_point.x()))};
}

std::optional<double> PaperEq24Psi13(double l12, double l13, double l23, double psi12) {
  if (!(l12 > 0.0) || !(l13 > 0.0) || !(l23 > 0.0)) return std::nullopt;
  const auto angle = SafeAcos((l12 * l12 + l13 * l13 - l23 * l23) / (2.0 * l12 * l13));
  if (!angle) return std::nullopt;
  return WrapAngle(*angle + psi12);
}

std::optional<double> Psi13ForSeparations(double l12, double psi12, double l13, double l23, double d,
                                          bool counter_clockwise) {
  if (!(l12 > 0.0) || !(l13 > 0.0) || !(l23 > 0.0) || !(d >= 0.0)) return std::nullopt;
  // R_2's centre, in R_1's frame at equilibrium: P_2 minus d along the heading.
  const Eigen::Vector2d centre2(l12 * std::cos(psi12) - d, l12 * std::sin(psi12));
  const double c2 = centre2.norm();
  if (c2 <= 0.0) return std::nullopt;
  // |l13 u(ψ) − centre2|² = l23²  ⇔  cos(ψ − α) = (l13² + |centre2|² − l23²) / (2 l13 |centre2|).
  const auto half = SafeAcos((l13 * l13 + c2 * c2 - l23 * l23) / (2.0 * l13 * c2));
  if (!half) return std::nullopt;
  const double alpha = std::atan2(centre2.y(), centre2.x());
  return WrapAngle(counter_clockwise ? alpha + *half : alpha - *half);
}

FormationShape FormationShape::FromConfig(const config::FormationConfig& formation, double d) {
  int robot_count = 0;
  for (const config::ShapePoint& point : formation.shape) robot_count = std::max(robot_count, point.robot);
  std::vector<Eigen::Vector2d> shape(static_cast<size_t>(robot_count) + 1, Eigen::Vector2d::Zero());
  std::vector<bool> seen(shape.size(), false);
  for (const config::ShapePoint& point : formation.shape) {
    if (point.robot < 1) throw std::invalid_argument("formation '" + formation.name + "': robot ids start at 1");
    shape[static_cast<size_t>(point.robot)] = Eigen::Vector2d(point.x, point.y);
    seen[static_cast<size_t>(point.robot)] = true;
  }
  for (int id = 1; id <= robot_count; ++id) {
    if (!seen[static_cast<size_t>(id)]) {
      throw std::invalid_argument("formation '" + formation.name + "': robot " + std::to_string(id) +
                                  " has no shape vector");
    }
  }
  ControlGraph graph = ControlGraph::Create(robot_count, formation.edges);
  std::vector<EdgeTarget> targets;
  for (const config::EdgeConfig& edge : formation.edges) {
    SeparationBearing desired =
        DesiredFromShape(shape[static_cast<size_t>(edge.from)], shape[static_cast<size_t>(edge.to)], d);
    if (edge.separation) desired.separation = *edge.separation;
    if (edge.bearing) desired.bearing = WrapAngle(*edge.bearing);
    targets.push_back({edge.from, edge.to, edge.controller, desired});
  }
  return FormationShape(formation.name, std::move(graph), std::move(shape), d, std::move(targets));
}

FormationShape::FormationShape(std::string name, ControlGraph graph, std::vector<Eigen::Vector2d> shape,
                               double d, std::vector<EdgeTarget> targets)
    : name_(std::move(name)),
      graph_(std::move(graph)),
      shape_(std::move(shape)),
      d_(d),
      targets_(std::move(targets)) {
  // Target per leader, follower and tick: each follower's edges, found once.
  for (size_t k = 0; k < targets_.size(); ++k) {
    const size_t to = static_cast<size_t>(std::max(targets_[k].to, 0));
    if (targets_into_.size() <= to) targets_into_.resize(to + 1);
    targets_into_[to].push_back(static_cast<int>(k));
  }
}

SeparationBearing FormationShape::Desired(int leader, int follower) const {
  return DesiredFromShape(ShapeVector(leader), ShapeVector(follower), d_);
}

std::optional<SeparationBearing> FormationShape::Target(int leader, int follower) const {
  if (follower < 0 || static_cast<size_t>(follower) >= targets_into_.size()) return std::nullopt;
  for (const int k : targets_into_[static_cast<size_t>(follower)]) {
    const EdgeTarget& target = targets_[static_cast<size_t>(k)];
    if (target.from == leader && target.to == follower) return target.desired;
  }
  return std::nullopt;
}

FormationShape FormationShape::Scaled(double factor) const {
  if (!(factor > 0.0) || !std::isfinite(factor)) {
    throw std::invalid_argument("formation '" + name_ + "': scale factor must be > 0");
  }
  std::vector<Eigen::Vector2d> shape = shape_;
  const Eigen::Vector2d origin = shape_[1];
  for (size_t id = 1; id < shape.size(); ++id) shape[id] = origin + factor * (shape_[id] - origin);
  std::vector<EdgeTarget> targets = targets_;
  for (EdgeTarget& target : targets) {
    // A configured bearing keeps its angle; separations scale with the shape
    // (the angle of a dilated shape is unchanged only for d = 0: recompute).
    const SeparationBearing from_shape = DesiredFromShape(
        shape[static_cast<size_t>(target.from)], shape[static_cast<size_t>(target.to)], d_);
    const config::EdgeConfig* edge = graph_.Edge(target.from, target.to);
    target.desired.separation = edge && edge->separation ? *edge->separation * factor : from_shape.separation;
    target.desired.bearing = edge && edge->bearing ? WrapAngle(*edge->bearing) : from_shape.bearing;
  }
  return FormationShape(name_, graph_, std::move(shape), d_, std::move(targets));
}

}  // namespace omniform::formation
