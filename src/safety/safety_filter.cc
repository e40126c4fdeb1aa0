#include "omniform/safety/safety_filter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace omniform::safety {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kPointAtOffset = 1e-6;  // [m] a point this close to P is on it

void Check(bool ok, const char* field, const char* expected, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "SafetyFilterParams." << field << ": expected " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

// A barrier row with the h it came from (the relaxation needs the sign, the
// cap on rows keeps the smallest).
struct BarrierRow {
  LinearConstraint constraint;
  double h = 0.0;
  Eigen::Vector2d approach_term = Eigen::Vector2d::Zero();  // w: the "do not approach" row's b is a · w
};

struct ConeAnswer {
  bool feasible = false;
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  double cost = kInfinity;
};

}  // namespace

void ValidateSafetyFilterParams(const SafetyFilterParams& params) {
  Check(std::isfinite(params.min_distance) && params.min_distance > 0, "min_distance", "a number > 0",
        params.min_distance);
  Check(std::isfinite(params.obstacle_min_distance) && params.obstacle_min_distance > 0, "obstacle_min_distance",
        "a number > 0", params.obstacle_min_distance);
  Check(std::isfinite(params.gamma) && params.gamma > 0, "gamma", "a number > 0", params.gamma);
  Check(std::isfinite(params.offset) && params.offset > 0, "offset", "a number > 0", params.offset);
  controllers::ValidateTruckLimits(params.limits);
}

const char* ToString(SafetyOutcome outcome) {
  switch (outcome) {
    case SafetyOutcome::kPassed: return "passed";
    case SafetyOutcome::kFiltered: return "filtered";
    case SafetyOutcome::kRecovering: return "recovering";
    case SafetyOutcome::kStopped: return "stopped";
  }
  return "stopped";
}

std::string SafetyReport::Describe() const {
  if (outcome == SafetyOutcome::kPassed) return "";
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%s v %.2f->%.2f m/s w %.2f->%.2f rad/s, %d/%d active", ToString(outcome),
                nominal.v, command.v, nominal.omega, command.omega, active_constraints, constraints);
  return buffer;
}

SafetyFilter::SafetyFilter(const SafetyFilterParams& params) : params_(params) {
  ValidateSafetyFilterParams(params_);
  max_curvature_ = params_.limits.MaxCurvature();
  // |u| = |v| sqrt(1 + (d κ)²) at most, on the curvature limit at top speed.
  max_point_speed_ = params_.limits.max_speed * std::hypot(1.0, params_.offset * max_curvature_);
}

SafetyReport SafetyFilter::Filter(const controllers::VelocityCommand& nominal,
                                  const std::vector<PerceivedPoint>& points) const {
  return Filter(nominal, points.data(), static_cast<int>(points.size()));
}

SafetyReport SafetyFilter::Filter(const controllers::VelocityCommand& nominal, const PerceivedPoint* points,
                                  int count) const {
  SafetyReport report;
  report.nominal = nominal;
  report.command = nominal;
  report.min_clearance_m = kInfinity;
  const auto stop = [&report] {
    report.outcome = SafetyOutcome::kStopped;
    report.command = {};
    report.infeasible = true;
    report.intervened = report.nominal.v != 0.0 || report.nominal.omega != 0.0;
    return report;
  };
  if (!std::isfinite(nominal.v) || !std::isfinite(nominal.omega)) return stop();

  const double d = params_.offset;
  const Eigen::Vector2d p(d, 0.0);
  const Eigen::Vector2d u_nominal(nominal.v, d * nominal.omega);

  // Barrier rows: 2 (p − q) · u ≥ −γ h + 2 (p − q) · w.
  std::array<BarrierRow, kMaxPoints + 4> candidates;  // before the cap
  int rows = 0;
  bool point_at_offset = false;
  std::vector<BarrierRow> overflow;  // only for more points than the array holds
  for (int k = 0; k < std::max(count, 0); ++k) {
    const PerceivedPoint& point = points[k];
    if (!point.position.allFinite() || !point.velocity.allFinite()) {
      ++report.ignored_points;
      continue;
    }
    const double distance =
        point.kind == PerceivedKind::kTeammate ? params_.min_distance : params_.obstacle_min_distance;
    const Eigen::Vector2d difference = p - point.position;
    const double separation = difference.norm();
    report.min_clearance_m = std::min(report.min_clearance_m, separation - distance);
    // A point at P itself gives h no gradient: no direction is known to
    // lead out, so the one defined answer is a stop.
    if (separation < kPointAtOffset) point_at_offset = true;
    BarrierRow row;
    row.h = difference.squaredNorm() - distance * distance;
    row.constraint.a = 2.0 * difference;
    row.approach_term = point.velocity;
    row.constraint.b = -params_.gamma * row.h + row.constraint.a.dot(point.velocity);
    // |a · u| ≤ |a| max|u| for every command the truck can take: a row whose
    // b is below −|a| max|u| never binds.
    if (row.constraint.b < -row.constraint.a.norm() * max_point_speed_) continue;
    if (rows < static_cast<int>(candidates.size())) {
      candidates[static_cast<std::size_t>(rows++)] = row;
    } else {
      overflow.push_back(row);
    }
  }
  if (point_at_offset) return stop();
  std::vector<BarrierRow> all;
  BarrierRow* barrier = candidates.data();
  if (!overflow.empty()) {
    all.assign(candidates.begin(), candidates.begin() + rows);
    all.insert(all.end(), overflow.begin(), overflow.end());
    barrier = all.data();
    rows = static_cast<int>(all.size());
  }
  if (rows > kMaxPoints) {
    // The nearest (smallest h) bind first.
    std::nth_element(barrier, barrier + kMaxPoints, barrier + rows,
                     [](const BarrierRow& x, const BarrierRow& y) { return x.h < y.h; });
    report.dropped_points = rows - kMaxPoints;
    rows = kMaxPoints;
  }
  report.constraints = rows;

  bool nominal_safe = true;
  for (int k = 0; k < rows && nominal_safe; ++k) {
    nominal_safe = barrier[k].constraint.a.dot(u_nominal) >= barrier[k].constraint.b;
  }
  if (nominal_safe) return report;  // kPassed, unchanged

  // The QP on each cone of the curvature limit (header comment).
  const double slope = d * max_curvature_;
  const double v_max = params_.limits.max_speed;
  std::array<LinearConstraint, kMaxPoints + 3> qp;
  PlanarQpParams qp_params;
  qp_params.least_violating = false;  // the filter's fallbacks are its own (header)
  const auto solve = [&](bool relax_inside) {
    for (int k = 0; k < rows; ++k) {
      qp[static_cast<std::size_t>(k)] = barrier[k].constraint;
      if (relax_inside && barrier[k].h < 0.0) {
        qp[static_cast<std::size_t>(k)].b = barrier[k].constraint.a.dot(barrier[k].approach_term);  // ḣ ≥ 0
      }
    }
    ConeAnswer best;
    // The nominal's own cone first; the other is solved only when the
    // distance to the cone alone (3 rows) could still beat the first answer.
    const double first = u_nominal.x() >= 0.0 ? 1.0 : -1.0;
    for (const double direction : {first, -first}) {
      LinearConstraint* limits = qp.data() + rows;
      limits[0] = {Eigen::Vector2d(-direction, 0.0), -v_max};         // ±u1 ≤ v_max
      limits[1] = {Eigen::Vector2d(direction * slope, -1.0), 0.0};    // u2 ≤ ±dκ u1
      limits[2] = {Eigen::Vector2d(direction * slope, 1.0), 0.0};     // −u2 ≤ ±dκ u1
      if (best.feasible && SolvePlanarQp(u_nominal, limits, 3, qp_params).cost >= best.cost) continue;
      const PlanarQpResult result = SolvePlanarQp(u_nominal, qp.data(), rows + 3, qp_params);
      if (result.status == PlanarQpStatus::kOptimal && result.cost < best.cost) {
        best = {true, result.u, result.cost};
      }
    }
    return best;
  };
  ConeAnswer answer = solve(false);
  report.outcome = SafetyOutcome::kFiltered;
  if (!answer.feasible) {
    answer = solve(true);
    report.outcome = SafetyOutcome::kRecovering;
    report.infeasible = true;
  }
  if (!answer.feasible) return stop();

  for (int k = 0; k < rows; ++k) {
    const LinearConstraint& c = qp[static_cast<std::size_t>(k)];
    const double tolerance = 1e-9 * std::max({1.0, c.a.norm(), std::abs(c.b)});
    if (std::abs(c.a.dot(answer.u) - c.b) <= tolerance) ++report.active_constraints;
  }
  // Exact on the cone up to rounding; the clamps only remove that rounding.
  const double v = std::clamp(answer.u.x(), -v_max, v_max);
  const double omega_limit = std::abs(v) * max_curvature_;
  report.command = {v, std::clamp(answer.u.y() / d, -omega_limit, omega_limit)};
  report.intervened = report.command.v != nominal.v || report.command.omega != nominal.omega;
  return report;
}

std::vector<PerceivedPoint> MoveWithOwnMotion(const std::vector<PerceivedPoint>& points,
                                              const controllers::VelocityCommand& command, double dt) {
  if (!std::isfinite(command.v) || !std::isfinite(command.omega) || !std::isfinite(dt)) return points;
  const double turn = command.omega * dt;
  // The robot's displacement over the arc, in the old body frame.
  Eigen::Vector2d displacement;
  if (std::abs(turn) < 1e-9) {
    displacement = {command.v * dt, 0.0};
  } else {
    const double radius = command.v / command.omega;
    displacement = {radius * std::sin(turn), radius * (1.0 - std::cos(turn))};
  }
  const double c = std::cos(turn), s = std::sin(turn);
  const auto to_new = [c, s](const Eigen::Vector2d& x) { return Eigen::Vector2d(c * x.x() + s * x.y(), -s * x.x() + c * x.y()); };
  std::vector<PerceivedPoint> moved = points;
  for (PerceivedPoint& point : moved) {
    point.position = to_new(point.position + point.velocity * dt - displacement);
    point.velocity = to_new(point.velocity);
  }
  return moved;
}

}  // namespace omniform::safety
