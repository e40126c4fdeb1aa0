#include "omniform/safety/planar_qp.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omniform::safety {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The per-constraint data every candidate test needs, computed once.
struct Row {
  Eigen::Vector2d a;
  double b = 0.0;
  double norm = 0.0;       // |a|
  double tolerance = 0.0;  // absolute slack of a · u ≥ b
};

double Cross(const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() * q.y() - p.y() * q.x(); }

bool Feasible(const Eigen::Vector2d& u, const Row* rows, int count) {
  for (int k = 0; k < count; ++k) {
    if (rows[k].a.dot(u) < rows[k].b - rows[k].tolerance) return false;
  }
  return true;
}

double MaxViolation(const Eigen::Vector2d& u, const Row* rows, int count) {
  double worst = -kInfinity;
  for (int k = 0; k < count; ++k) worst = std::max(worst, (rows[k].b - rows[k].a.dot(u)) / rows[k].norm);
  return count > 0 ? worst : 0.0;
}

// The vertex of lines i and j, or false when they are parallel.
bool Vertex(const Row& i, const Row& j, double parallel_tolerance, Eigen::Vector2d* u) {
  const double det = Cross(i.a, j.a);
  if (std::abs(det) <= parallel_tolerance * i.norm * j.norm) return false;
  // Cramer on [a_i; a_j] u = [b_i; b_j].
  *u = Eigen::Vector2d((i.b * j.a.y() - j.b * i.a.y()) / det, (i.a.x() * j.b - j.a.x() * i.b) / det);
  return true;
}

Eigen::Vector2d Projection(const Eigen::Vector2d& u0, const Row& row) {
  return u0 + (row.b - row.a.dot(u0)) / (row.norm * row.norm) * row.a;
}

PlanarQpResult Finish(PlanarQpStatus status, const Eigen::Vector2d& u, const Eigen::Vector2d& u0, const Row* rows,
                      int count) {
  PlanarQpResult result;
  result.status = status;
  result.u = u;
  result.cost = (u - u0).squaredNorm();
  for (int k = 0; k < count; ++k) {
    if (std::abs(rows[k].a.dot(u) - rows[k].b) <= rows[k].tolerance) ++result.active_count;
  }
  result.max_violation = MaxViolation(u, rows, count);
  return result;
}

// Infeasible: every candidate, the one of least worst violation.
PlanarQpResult LeastViolating(const Eigen::Vector2d& u0, const Row* rows, int count, const PlanarQpParams& params) {
  Eigen::Vector2d best = u0;
  double best_violation = MaxViolation(u0, rows, count);
  const auto consider = [&](const Eigen::Vector2d& u) {
    const double violation = MaxViolation(u, rows, count);
    if (violation < best_violation) {
      best_violation = violation;
      best = u;
    }
  };
  for (int i = 0; i < count; ++i) {
    consider(Projection(u0, rows[i]));
    for (int j = i + 1; j < count; ++j) {
      Eigen::Vector2d vertex;
      if (Vertex(rows[i], rows[j], params.parallel_tolerance, &vertex)) consider(vertex);
    }
  }
  return Finish(PlanarQpStatus::kInfeasible, best, u0, rows, count);
}

}  // namespace

PlanarQpResult SolvePlanarQp(const Eigen::Vector2d& u_nominal, const std::vector<LinearConstraint>& constraints,
                             const PlanarQpParams& params) {
  return SolvePlanarQp(u_nominal, constraints.data(), static_cast<int>(constraints.size()), params);
}

PlanarQpResult SolvePlanarQp(const Eigen::Vector2d& u_nominal, const LinearConstraint* constraints, int count,
                             const PlanarQpParams& params) {
  PlanarQpResult invalid;  // zero, kInvalid
  if (!u_nominal.allFinite() || count < 0 || (count > 0 && constraints == nullptr)) return invalid;
  // Small problems live on the stack; the filter never passes more than its
  // kMaxConstraints, a direct caller may pass any number.
  constexpr int kStackRows = 64;
  Row stack_rows[kStackRows];
  std::vector<Row> heap_rows;
  Row* rows = stack_rows;
  if (count > kStackRows) {
    heap_rows.resize(static_cast<std::size_t>(count));
    rows = heap_rows.data();
  }
  int m = 0;
  bool degenerate_infeasible = false;  // a row 0 · u ≥ b > 0
  for (int k = 0; k < count; ++k) {
    const LinearConstraint& c = constraints[k];
    if (!c.a.allFinite() || !std::isfinite(c.b)) return invalid;
    Row row;
    row.a = c.a;
    row.b = c.b;
    row.norm = c.a.norm();
    row.tolerance = params.feasibility_tolerance * std::max({1.0, row.norm, std::abs(c.b)});
    if (row.norm == 0.0) {
      if (c.b > row.tolerance) degenerate_infeasible = true;
      continue;  // 0 ≥ b holds: no constraint
    }
    rows[m++] = row;
  }
  const auto infeasible = [&] {
    if (params.least_violating) return LeastViolating(u_nominal, rows, m, params);
    return Finish(PlanarQpStatus::kInfeasible, u_nominal, u_nominal, rows, m);
  };
  if (degenerate_infeasible) return infeasible();

  // Active set ∅.
  if (Feasible(u_nominal, rows, m)) return Finish(PlanarQpStatus::kOptimal, u_nominal, u_nominal, rows, m);

  Eigen::Vector2d best = Eigen::Vector2d::Zero();
  double best_cost = kInfinity;
  // Active set {i}: a positive multiplier needs u_nominal to violate i.
  unsigned char violated_stack[kStackRows];
  std::vector<unsigned char> violated_heap;
  unsigned char* violated = violated_stack;
  if (m > kStackRows) {
    violated_heap.assign(static_cast<std::size_t>(m), 0);
    violated = violated_heap.data();
  }
  for (int i = 0; i < m; ++i) {
    violated[i] = rows[i].a.dot(u_nominal) < rows[i].b ? 1 : 0;
    if (!violated[i]) continue;
    const Eigen::Vector2d u = Projection(u_nominal, rows[i]);
    const double cost = (u - u_nominal).squaredNorm();
    if (cost < best_cost && Feasible(u, rows, m)) {
      best_cost = cost;
      best = u;
    }
  }
  // Active set {i, j}: the vertex, with u − u_nominal = λ_i a_i + λ_j a_j, λ ≥ 0.
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      if (!violated[i] && !violated[j]) continue;  // some active constraint is violated (header)
      Eigen::Vector2d u;
      if (!Vertex(rows[i], rows[j], params.parallel_tolerance, &u)) continue;
      const Eigen::Vector2d step = u - u_nominal;
      const double cost = step.squaredNorm();
      if (cost >= best_cost) continue;
      const double det = Cross(rows[i].a, rows[j].a);
      const double lambda_i = Cross(step, rows[j].a) / det;
      const double lambda_j = Cross(rows[i].a, step) / det;
      // A multiplier that is zero at the optimum may come out as −rounding;
      // the single projection covers that case anyway.
      const double slack = params.feasibility_tolerance * std::max(1.0, std::sqrt(cost));
      if (lambda_i * rows[i].norm < -slack || lambda_j * rows[j].norm < -slack) continue;
      if (Feasible(u, rows, m)) {
        best_cost = cost;
        best = u;
      }
    }
  }
  if (best_cost < kInfinity) return Finish(PlanarQpStatus::kOptimal, best, u_nominal, rows, m);
  return infeasible();
}

}  // namespace omniform::safety
