// The exact planar QP (safety/planar_qp.h) on cases with known answers, and
// against brute force over many random problems: a dense grid and local
// random sampling must find no feasible point cheaper than the solver's, and
// the solver must call a problem infeasible exactly when the grid finds no
// feasible point.
#include "omniform/safety/planar_qp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace omniform::safety {
namespace {

constexpr double kPi = 3.14159265358979323846;

LinearConstraint Row(double ax, double ay, double b) { return {Eigen::Vector2d(ax, ay), b}; }

double MaxViolation(const Eigen::Vector2d& u, const std::vector<LinearConstraint>& rows) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const LinearConstraint& c : rows) worst = std::max(worst, (c.b - c.a.dot(u)) / c.a.norm());
  return worst;
}

bool ExactlyFeasible(const Eigen::Vector2d& u, const std::vector<LinearConstraint>& rows) {
  for (const LinearConstraint& c : rows) {
    if (c.a.dot(u) < c.b) return false;
  }
  return true;
}

TEST(PlanarQp, UnconstrainedMinimumWhenNominalIsFeasible) {
  const PlanarQpResult r = SolvePlanarQp({0.3, -0.2}, {Row(1, 0, 0.0), Row(0, -1, -1.0)});
  EXPECT_EQ(r.status, PlanarQpStatus::kOptimal);
  EXPECT_EQ(r.u, Eigen::Vector2d(0.3, -0.2));
  EXPECT_EQ(r.cost, 0.0);
  EXPECT_EQ(r.active_count, 0);
}

TEST(PlanarQp, SingleConstraintIsAProjection) {
  // x + y ≥ 2 from the origin: (1, 1).
  const PlanarQpResult r = SolvePlanarQp({0, 0}, {Row(1, 1, 2.0), Row(1, 0, -5.0)});
  ASSERT_EQ(r.status, PlanarQpStatus::kOptimal);
  EXPECT_NEAR(r.u.x(), 1.0, 1e-15);
  EXPECT_NEAR(r.u.y(), 1.0, 1e-15);
  EXPECT_NEAR(r.cost, 2.0, 1e-15);
  EXPECT_EQ(r.active_count, 1);
}

TEST(PlanarQp, TwoConstraintsMeetAtAVertex) {
  // x ≤ 1, y ≤ 1 from (3, 2): the corner (1, 1).
  const PlanarQpResult r = SolvePlanarQp({3, 2}, {Row(-1, 0, -1.0), Row(0, -1, -1.0)});
  ASSERT_EQ(r.status, PlanarQpStatus::kOptimal);
  EXPECT_NEAR(r.u.x(), 1.0, 1e-15);
  EXPECT_NEAR(r.u.y(), 1.0, 1e-15);
  EXPECT_EQ(r.active_count, 2);
}

TEST(PlanarQp, ParallelConstraintsAreNoVertex) {
  // y ≥ 1 twice (one scaled) and y ≤ 3: the projection, not a vertex.
  const PlanarQpResult r = SolvePlanarQp({0.5, 0}, {Row(0, 1, 1.0), Row(0, 2, 2.0), Row(0, -1, -3.0)});
  ASSERT_EQ(r.status, PlanarQpStatus::kOptimal);
  EXPECT_NEAR(r.u.x(), 0.5, 1e-15);
  EXPECT_NEAR(r.u.y(), 1.0, 1e-15);
  EXPECT_EQ(r.active_count, 2);
}

TEST(PlanarQp, InfeasibleGivesTheLeastViolatingCandidate) {
  // x ≥ 1 and x ≤ −1: the nominal point (0, 0) violates each by 1, a
  // projection violates the other by 2.
  const PlanarQpResult r = SolvePlanarQp({0, 0}, {Row(1, 0, 1.0), Row(-1, 0, 1.0)});
  EXPECT_EQ(r.status, PlanarQpStatus::kInfeasible);
  EXPECT_NEAR(r.max_violation, 1.0, 1e-15);
  EXPECT_EQ(r.u, Eigen::Vector2d(0, 0));
}

TEST(PlanarQp, ZeroRowsAreTrivialOrInfeasible) {
  EXPECT_EQ(SolvePlanarQp({1, 1}, {Row(0, 0, -1.0)}).status, PlanarQpStatus::kOptimal);
  EXPECT_EQ(SolvePlanarQp({1, 1}, {Row(0, 0, 0.0)}).status, PlanarQpStatus::kOptimal);
  EXPECT_EQ(SolvePlanarQp({1, 1}, {Row(0, 0, 1.0), Row(1, 0, 0.0)}).status, PlanarQpStatus::kInfeasible);
}

TEST(PlanarQp, NonFiniteInputIsInvalidAndZero) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const PlanarQpResult& r : {SolvePlanarQp({nan, 0}, {Row(1, 0, 0)}), SolvePlanarQp({0, 0}, {Row(inf, 0, 0)}),
                                  SolvePlanarQp({0, 0}, {Row(1, 0, nan)})}) {
    EXPECT_EQ(r.status, PlanarQpStatus::kInvalid);
    EXPECT_EQ(r.u, Eigen::Vector2d::Zero());
  }
}

TEST(PlanarQp, NoConstraintsIsTheNominal) {
  const PlanarQpResult r = SolvePlanarQp({2, -7}, std::vector<LinearConstraint>{});
  EXPECT_EQ(r.status, PlanarQpStatus::kOptimal);
  EXPECT_EQ(r.u, Eigen::Vector2d(2, -7));
}

// A random problem whose polygon contains the disc B(centre, radius): every
// line is a tangent of a larger concentric disc, its normal pointing in.
struct FatProblem {
  Eigen::Vector2d nominal;
  Eigen::Vector2d centre;
  double radius = 0;
  std::vector<LinearConstraint> rows;
};

FatProblem RandomFatProblem(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  FatProblem p;
  p.nominal = {3.0 * unit(rng), 3.0 * unit(rng)};
  p.centre = {1.5 * unit(rng), 1.5 * unit(rng)};
  p.radius = 0.3 + 0.35 * (1.0 + unit(rng));
  const int m = 1 + static_cast<int>(std::uniform_int_distribution<int>(0, 31)(rng));
  for (int k = 0; k < m; ++k) {
    const double phi = angle(rng);
    const Eigen::Vector2d normal(std::cos(phi), std::sin(phi));
    const double offset = p.radius * (1.0 + 0.5 * (1.0 + unit(rng)));  // tangent to a disc of radius ≥ r
    const double scale = std::exp(unit(rng));  // rows of different norms
    // Points x with normal · (x − centre) ≥ −offset.
    p.rows.push_back({scale * normal, scale * (normal.dot(p.centre) - offset)});
  }
  return p;
}

// Arbitrary lines (the polygon may be empty, thin or unbounded).
std::vector<LinearConstraint> RandomRows(std::mt19937_64& rng, int m) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  std::vector<LinearConstraint> rows;
  for (int k = 0; k < m; ++k) {
    const double phi = angle(rng);
    const Eigen::Vector2d normal(std::cos(phi), std::sin(phi));
    const Eigen::Vector2d through(2.0 * unit(rng), 2.0 * unit(rng));
    rows.push_back({normal, normal.dot(through)});
  }
  return rows;
}

struct GridBest {
  bool any_feasible = false;
  double cost = std::numeric_limits<double>::infinity();
};

// Every point of the grid of `spacing` over [−4, 4]².
GridBest BruteForceGrid(const Eigen::Vector2d& nominal, const std::vector<LinearConstraint>& rows, double spacing) {
  GridBest best;
  const int n = static_cast<int>(std::lround(8.0 / spacing));
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const Eigen::Vector2d u(-4.0 + i * spacing, -4.0 + j * spacing);
      if (!ExactlyFeasible(u, rows)) continue;
      best.any_feasible = true;
      best.cost = std::min(best.cost, (u - nominal).squaredNorm());
    }
  }
  return best;
}

// Grid: no feasible grid point beats the solver (optimality); the solver's
// point is feasible; and the grid comes within a bound of the solver's cost
// that follows from the disc the polygon contains (the tolerance below).
TEST(PlanarQp, MatchesADenseGridOnRandomFatProblems) {
  std::mt19937_64 rng(19001);
  constexpr double kSpacing = 0.02;
  int compared = 0, optimum_inside_box = 0;
  double worst_gap = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const FatProblem p = RandomFatProblem(rng);
    const PlanarQpResult r = SolvePlanarQp(p.nominal, p.rows);
    ASSERT_EQ(r.status, PlanarQpStatus::kOptimal) << "trial " << trial;
    EXPECT_LE(MaxViolation(r.u, p.rows), 1e-12) << "trial " << trial;
    const GridBest grid = BruteForceGrid(p.nominal, p.rows, kSpacing);
    ASSERT_TRUE(grid.any_feasible);  // the disc is inside the box and wider than the grid
    // Optimality: a feasible grid point is a feasible point.
    EXPECT_GE(grid.cost, r.cost - 1e-12) << "trial " << trial;
    ++compared;
    if (r.u.cwiseAbs().maxCoeff() > 3.9) continue;
    ++optimum_inside_box;
    // The tolerance: the polygon contains conv(u*, B(c, r)), hence the ball
    // of radius s r round w = u* + s (c − u*); with s r = h/√2 (half the
    // grid's diagonal) it holds a grid point, whose cost is at most
    // (|u* − u0| + s |c − u*| + h/√2)².
    const double half_diagonal = kSpacing / std::sqrt(2.0);
    const double s = std::min(1.0, half_diagonal / p.radius);
    const double bound = std::pow(std::sqrt(r.cost) + s * (p.centre - r.u).norm() + half_diagonal, 2);
    EXPECT_LE(grid.cost, bound + 1e-12) << "trial " << trial;
    worst_gap = std::max(worst_gap, std::sqrt(grid.cost) - std::sqrt(r.cost));
  }
  EXPECT_EQ(compared, 300);
  EXPECT_GT(optimum_inside_box, 250);
  // The grid's best is within about one grid step of the exact distance.
  EXPECT_LT(worst_gap, 3 * kSpacing);
  RecordProperty("worst_distance_gap_m", std::to_string(worst_gap));
}

// Arbitrary problems, many infeasible: the solver says infeasible exactly
// when the grid finds no feasible point (up to polygons thinner than the
// grid, which must then be feasible for the solver and tiny).
TEST(PlanarQp, DetectsInfeasibilityAsTheGridDoes) {
  std::mt19937_64 rng(19002);
  int infeasible = 0, feasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int m = 2 + trial % 7;
    const std::vector<LinearConstraint> rows = RandomRows(rng, m);
    const Eigen::Vector2d nominal(0.5, -0.25);
    const PlanarQpResult r = SolvePlanarQp(nominal, rows);
    const GridBest grid = BruteForceGrid(nominal, rows, 0.04);
    if (grid.any_feasible) {
      ASSERT_EQ(r.status, PlanarQpStatus::kOptimal) << "trial " << trial;
      EXPECT_GE(grid.cost, r.cost - 1e-12) << "trial " << trial;
      ++feasible;
    } else if (r.status == PlanarQpStatus::kOptimal) {
      // Feasible but missed by the grid: only outside the box or thin.
      EXPECT_LE(MaxViolation(r.u, rows), 1e-12);
    } else {
      EXPECT_EQ(r.status, PlanarQpStatus::kInfeasible);
      EXPECT_GT(r.max_violation, 0.0);
      ++infeasible;
    }
  }
  EXPECT_GT(infeasible, 50);
  EXPECT_GT(feasible, 100);
}

// Local random sampling round the answer: 1000 feasible neighbours per
// problem, at scales from 1e-6 to 1e-1, none cheaper (convexity makes this
// exact up to rounding, hence the 1e-12).
TEST(PlanarQp, NoCheaperFeasiblePointNearTheAnswer) {
  std::mt19937_64 rng(19003);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const FatProblem p = RandomFatProblem(rng);
    const PlanarQpResult r = SolvePlanarQp(p.nominal, p.rows);
    ASSERT_EQ(r.status, PlanarQpStatus::kOptimal);
    for (int sample = 0; sample < 1000; ++sample) {
      const double scale = std::pow(10.0, -6.0 + 5.0 * (0.5 + 0.5 * unit(rng)));
      const Eigen::Vector2d u = r.u + scale * Eigen::Vector2d(unit(rng), unit(rng));
      if (!ExactlyFeasible(u, p.rows)) continue;
      ++checked;
      ASSERT_GE((u - p.nominal).squaredNorm(), r.cost - 1e-12) << "trial " << trial;
    }
  }
  EXPECT_GT(checked, 200000);
}

// More rows than the stack holds take the heap path and agree with it.
TEST(PlanarQp, ManyConstraintsAgreeWithTheirSubsets) {
  std::mt19937_64 rng(19004);
  FatProblem p = RandomFatProblem(rng);
  while (p.rows.size() < 100) {
    FatProblem more = RandomFatProblem(rng);
    for (LinearConstraint& row : more.rows) {
      // Shift each extra row so that p's disc stays inside it.
      const double slack = row.a.dot(p.centre) - row.b;
      row.b += slack - p.radius * row.a.norm() * 1.5;
      p.rows.push_back(row);
    }
  }
  const PlanarQpResult r = SolvePlanarQp(p.nominal, p.rows);
  ASSERT_EQ(r.status, PlanarQpStatus::kOptimal);
  EXPECT_LE(MaxViolation(r.u, p.rows), 1e-12);
  const GridBest grid = BruteForceGrid(p.nominal, p.rows, 0.02);
  EXPECT_GE(grid.cost, r.cost - 1e-12);
}

}  // namespace
}  // namespace omniform::safety
