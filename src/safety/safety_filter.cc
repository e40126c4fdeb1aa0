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
// No default member initializers: the row sets' arrays are not zeroed on
// every call, only the rows written are read.
struct BarrierRow {
  Eigen::Vector2d a;  // the row a · u ≥ b
  double b;
  double h;
  double relaxed_b;       // b of the "do not approach" row ḣ ≥ 0: 2 (p − q) · w
  Eigen::Vector2d point;  // q: its bearing is SafetyReport::binding_bearing
};

// The rows of one reference point, capped to the kMaxPoints of smallest h.
struct RowSet {
  std::array<BarrierRow, SafetyFilter::kMaxPoints + 4> fixed;  // before the cap
  std::vector<BarrierRow> all;  // only for more rows than `fixed` holds
  BarrierRow* data = nullptr;
  int count = 0;
  int dropped = 0;
  bool point_at_reference = false;

  void Add(const BarrierRow& row) {
    if (all.empty() && count < static_cast<int>(fixed.size())) {
      fixed[static_cast<std::size_t>(count++)] = row;
      return;
    }
    if (all.empty()) all.assign(fixed.begin(), fixed.begin() + count);
    all.push_back(row);
    count = static_cast<int>(all.size());
  }
  void Finish() {
    data = all.empty() ? fixed.data() : all.data();
    if (count <= SafetyFilter::kMaxPoints) return;
    // The nearest (smallest h) bind first.
    std::nth_element(data, data + SafetyFilter::kMaxPoints, data + count,
                     [](const BarrierRow& x, const BarrierRow& y) { return x.h < y.h; });
    dropped = count - SafetyFilter::kMaxPoints;
    count = SafetyFilter::kMaxPoints;
  }
};

struct ConeAnswer {
  bool feasible = false;
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  double cost = kInfinity;
  double direction = 1.0;  // the cone: +1 forwards, −1 in reverse
};

// The bearing of the row of smallest h among `rows` for which `counts` holds.
template <typename Counts>
double BindingBearing(const BarrierRow* rows, int count, Counts counts) {
  const BarrierRow* binding = nullptr;
  for (int k = 0; k < count; ++k) {
    if (counts(k) && (binding == nullptr || rows[k].h < binding->h)) binding = &rows[k];
  }
  return binding != nullptr ? std::atan2(binding->point.y(), binding->point.x())
                            : std::numeric_limits<double>::quiet_NaN();
}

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
  const Eigen::Vector2d u_nominal(nominal.v, d * nominal.omega);

  // Barrier rows of the leading point of each direction of travel (header
  // comment): P = (d, 0) forwards, P' = (−d, 0) in reverse, whose velocity
  // is (u1, −u2). For P_s = (s d, 0), M_s = diag(1, s):
  //   2 M_s (p_s − q) · u ≥ −γ h + 2 (p_s − q) · w.
  // The rows of P' are built only when a reversing command is judged: the
  // nominal's, or the reverse cone's QP (most frames pass forwards).
  RowSet front, rear;
  const auto build_rows = [&](double s, RowSet* set) {
    for (int k = 0; k < std::max(count, 0); ++k) {
      const PerceivedPoint& point = points[k];
      if (!point.position.allFinite() || !point.velocity.allFinite()) {
        if (s > 0) ++report.ignored_points;
        continue;
      }
      const double distance =
          point.kind == PerceivedKind::kTeammate ? params_.min_distance : params_.obstacle_min_distance;
      const Eigen::Vector2d difference = Eigen::Vector2d(s * d, 0.0) - point.position;
      const double separation = difference.norm();
      if (s > 0) report.min_clearance_m = std::min(report.min_clearance_m, separation - distance);
      // A point at P itself gives h no gradient: no direction is known to
      // lead out, so the one defined answer is a stop. A point at P' rules
      // out reversing (the reverse cone is not solved).
      if (separation < kPointAtOffset) set->point_at_reference = true;
      BarrierRow row;
      row.h = difference.squaredNorm() - distance * distance;
      row.a = 2.0 * Eigen::Vector2d(difference.x(), s * difference.y());
      row.relaxed_b = 2.0 * difference.dot(point.velocity);
      row.b = -params_.gamma * row.h + row.relaxed_b;
      row.point = point.position;
      // |a · u| ≤ |a| max|u| for every command the truck can take: a row
      // whose b is below −|a| max|u| never binds.
      if (row.b < -row.a.norm() * max_point_speed_) continue;
      set->Add(row);
    }
    set->Finish();
  };
  build_rows(1.0, &front);
  if (front.point_at_reference) {
    report.binding_bearing = 0.0;  // P, straight ahead of the centre
    return stop();
  }
  report.constraints = front.count;
  report.dropped_points = front.dropped;

  // The rows of a direction of travel: P's always (a reversing truck's P
  // still moves), P''s in reverse.
  const auto safe = [](const RowSet& set, const Eigen::Vector2d& u) {
    for (int k = 0; k < set.count; ++k) {
      if (set.data[k].a.dot(u) < set.data[k].b) return false;
    }
    return true;
  };
  if (u_nominal.x() < 0.0) build_rows(-1.0, &rear);
  if (safe(front, u_nominal) && (u_nominal.x() >= 0.0 || safe(rear, u_nominal))) return report;  // kPassed
  if (u_nominal.x() >= 0.0) build_rows(-1.0, &rear);

  // The QP on each cone of the curvature limit (header comment).
  const double slope = d * max_curvature_;
  const double v_max = params_.limits.max_speed;
  std::array<LinearConstraint, 2 * kMaxPoints + 3> qp;
  PlanarQpParams qp_params;
  qp_params.least_violating = false;  // the filter's fallbacks are its own (header)
  // Fills qp with the cone's barrier rows (relaxed inside to ḣ ≥ 0 when
  // asked), then its three limits; returns the row count.
  const auto build = [&](double direction, bool relax_inside) {
    int n = 0;
    for (const RowSet* set : {&front, &rear}) {
      if (set == &rear && direction > 0) break;
      for (int k = 0; k < set->count; ++k) {
        LinearConstraint c{set->data[k].a, set->data[k].b};
        if (relax_inside && set->data[k].h < 0.0) c.b = set->data[k].relaxed_b;
        qp[static_cast<std::size_t>(n++)] = c;
      }
    }
    LinearConstraint* limits = qp.data() + n;
    limits[0] = {Eigen::Vector2d(-direction, 0.0), -v_max};       // ±u1 ≤ v_max
    limits[1] = {Eigen::Vector2d(direction * slope, -1.0), 0.0};  // u2 ≤ ±dκ u1
    limits[2] = {Eigen::Vector2d(direction * slope, 1.0), 0.0};   // −u2 ≤ ±dκ u1
    return n;
  };
  const auto solve = [&](bool relax_inside) {
    ConeAnswer best;
    // The nominal's own cone first; the other is solved only when the
    // distance to the cone alone (3 rows) could still beat the first answer.
    const double first = u_nominal.x() >= 0.0 ? 1.0 : -1.0;
    for (const double direction : {first, -first}) {
      if (direction < 0 && rear.point_at_reference) continue;
      const int n = build(direction, relax_inside);
      if (best.feasible && SolvePlanarQp(u_nominal, qp.data() + n, 3, qp_params).cost >= best.cost) continue;
      const PlanarQpResult result = SolvePlanarQp(u_nominal, qp.data(), n + 3, qp_params);
      if (result.status == PlanarQpStatus::kOptimal && result.cost < best.cost) {
        best = {true, result.u, result.cost, direction};
      }
    }
    return best;
  };
  bool relaxed = false;
  ConeAnswer answer = solve(false);
  report.outcome = SafetyOutcome::kFiltered;
  if (!answer.feasible) {
    relaxed = true;
    answer = solve(true);
    report.outcome = SafetyOutcome::kRecovering;
    report.infeasible = true;
  }
  if (!answer.feasible) {
    report.binding_bearing = BindingBearing(front.data, front.count, [](int) { return true; });
    return stop();
  }

  // The active rows of the answer's cone (its front rows first, as built).
  build(answer.direction, relaxed);
  const auto active = [&](int k) {
    const LinearConstraint& c = qp[static_cast<std::size_t>(k)];
    const double tolerance = 1e-9 * std::max({1.0, c.a.norm(), std::abs(c.b)});
    return std::abs(c.a.dot(answer.u) - c.b) <= tolerance;
  };
  for (int k = 0; k < front.count; ++k) {
    if (active(k)) ++report.active_constraints;
  }
  report.binding_bearing = BindingBearing(front.data, front.count, active);
  if (answer.direction < 0) {
    const auto rear_active = [&](int k) { return active(front.count + k); };
    for (int k = 0; k < rear.count; ++k) {
      if (rear_active(k)) ++report.active_constraints;
    }
    const double rear_binding = BindingBearing(rear.data, rear.count, rear_active);
    if (std::isnan(report.binding_bearing)) report.binding_bearing = rear_binding;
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
