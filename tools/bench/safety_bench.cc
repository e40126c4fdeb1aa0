// The safety filter's cost per robot-step (safety/safety_filter.h), on the
// perception of a crowded team: 7 teammates and an obstacle point round the
// robot, about half the steps filtered.
//
// Ours: SafetyFilter::Filter — barrier rows, the exact planar QP on each cone
// of the curvature limit (safety/planar_qp.h).
// Peer: the same problem solved by brute force, the least-cost point of a
// 201 × 201 grid over the truck's (v, ω) set (|v| ≤ v_max, |ω| ≤ κ |v|)
// that keeps every barrier row — what a filter without a dedicated solver
// could do in a fixed time. Its answers must agree with ours to the grid's
// resolution, or the bench fails. A second row puts the filter beside the
// unfiltered command path (SaturateCommand alone): what safety.enabled adds
// to a step.
#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/benchmark.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/safety/safety_filter.h"

namespace omniform::bench {
namespace {

using controllers::VelocityCommand;
using Steady = std::chrono::steady_clock;

constexpr double kPi = 3.14159265358979323846;

struct Case {
  VelocityCommand nominal;
  std::vector<safety::PerceivedPoint> points;
};

template <typename Fn>
double BestMicroseconds(Fn fn, int repeats) {
  double best = 1e300;
  for (int round = 0; round < 7; ++round) {
    const auto start = Steady::now();
    for (int i = 0; i < repeats; ++i) fn();
    best = std::min(best, std::chrono::duration<double, std::micro>(Steady::now() - start).count() / repeats);
  }
  return best;
}

volatile double g_sink = 0;

// The grid solve: every (v, ω) of the grid within the truck's set that keeps
// every barrier row — of P, and in reverse of the rear point P' = (−d, 0)
// too (safety_filter.h) — the one closest to the nominal in u = (v, d ω).
VelocityCommand GridSolve(const safety::SafetyFilterParams& params, const Case& c) {
  constexpr int kSteps = 100;  // 201 values of v, 201 of ω / (κ |v|)
  const double d = params.offset, kappa = params.limits.MaxCurvature(), v_max = params.limits.max_speed;
  const Eigen::Vector2d u0(c.nominal.v, d * c.nominal.omega);
  Eigen::Vector2d a[2][32];
  double b[2][32];
  int rows = 0;
  for (const safety::PerceivedPoint& q : c.points) {
    const double distance =
        q.kind == safety::PerceivedKind::kTeammate ? params.min_distance : params.obstacle_min_distance;
    for (int end = 0; end < 2; ++end) {
      const double s = end == 0 ? 1.0 : -1.0;
      const Eigen::Vector2d difference = Eigen::Vector2d(s * d, 0.0) - q.position;
      a[end][rows] = 2.0 * Eigen::Vector2d(difference.x(), s * difference.y());
      b[end][rows] = -params.gamma * (difference.squaredNorm() - distance * distance) + 2.0 * difference.dot(q.velocity);
    }
    ++rows;
  }
  const auto keeps = [&](const Eigen::Vector2d& u) {
    for (int end = 0; end < (u.x() < 0.0 ? 2 : 1); ++end) {
      for (int k = 0; k < rows; ++k) {
        if (a[end][k].dot(u) < b[end][k]) return false;
      }
    }
    return true;
  };
  if (keeps(u0)) return c.nominal;
  double best = std::numeric_limits<double>::infinity();
  VelocityCommand answer;
  for (int i = -kSteps; i <= kSteps; ++i) {
    const double v = v_max * i / kSteps;
    for (int j = -kSteps; j <= kSteps; ++j) {
      const Eigen::Vector2d u(v, d * kappa * std::abs(v) * j / kSteps);
      const double cost = (u - u0).squaredNorm();
      if (cost >= best || !keeps(u)) continue;
      best = cost;
      answer = {u.x(), u.y() / d};
    }
  }
  return answer;
}

std::vector<Result> SafetyBenchmarks() {
  safety::SafetyFilterParams params;
  params.min_distance = 0.6;
  params.obstacle_min_distance = 0.4;
  params.gamma = 1.0;
  params.offset = 0.1;
  const safety::SafetyFilter filter(params);
  std::mt19937_64 rng(19000);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Case> cases(1024);
  for (Case& c : cases) {
    const double v = 0.6 * unit(rng);
    c.nominal = {v, std::abs(v) * params.limits.MaxCurvature() * unit(rng)};
    for (int k = 0; k < 7; ++k) {
      const double bearing = kPi * unit(rng), range = 1.8 + 0.9 * unit(rng);  // P outside D_s
      c.points.push_back({range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)),
                          0.2 * Eigen::Vector2d(unit(rng), unit(rng)), safety::PerceivedKind::kTeammate, k + 2});
    }
    const double bearing = kPi * unit(rng), range = 1.0 + 0.4 * unit(rng);
    c.points.push_back({range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)), Eigen::Vector2d::Zero(),
                        safety::PerceivedKind::kObstacle, 0});
  }
  // Same answers: the grid's point is within its resolution of ours.
  int filtered = 0, infeasible = 0;
  const double grid_step_v = params.limits.max_speed / 100.0;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const safety::SafetyReport ours = filter.Filter(cases[k].nominal, cases[k].points);
    if (ours.intervened) ++filtered;
    // A teammate coming at the robot may leave no answer (recovering): the
    // grid solves the unrelaxed problem, so it is compared on the others.
    if (ours.infeasible) ++infeasible;
    if (k % 8 != 0 || ours.infeasible) continue;  // the grid is slow: every 8th case
    const VelocityCommand peer = GridSolve(params, cases[k]);
    const double gap = std::hypot(ours.command.v - peer.v, params.offset * (ours.command.omega - peer.omega));
    if (gap > 5 * grid_step_v) {
      throw std::runtime_error("safety_filter: the grid's answer differs in case " + std::to_string(k) + ": (" +
                               std::to_string(ours.command.v) + ", " + std::to_string(ours.command.omega) + ") vs (" +
                               std::to_string(peer.v) + ", " + std::to_string(peer.omega) + ")");
    }
  }
  if (infeasible > 32) throw std::runtime_error("safety_filter: " + std::to_string(infeasible) + " cases infeasible");
  if (filtered < 100) throw std::runtime_error("safety_filter: too few cases filtered to measure the QP");

  std::vector<Result> results;
  const double ours = BestMicroseconds(
                          [&] {
                            double sum = 0;
                            for (const Case& c : cases) sum += filter.Filter(c.nominal, c.points).command.v;
                            g_sink = sum;
                          },
                          20) /
                      static_cast<double>(cases.size());
  const double grid = BestMicroseconds(
                          [&] {
                            double sum = 0;
                            for (std::size_t k = 0; k < cases.size(); k += 8) sum += GridSolve(params, cases[k]).v;
                            g_sink = sum;
                          },
                          1) /
                      static_cast<double>(cases.size() / 8);
  results.push_back({"safety_filter_step", ours, grid, "brute-force 201x201 grid over the truck's (v, w) set",
                     "us per robot-step, 8 perceived points, " + std::to_string(100 * filtered / 1024) + " % filtered"});
  const double unfiltered = BestMicroseconds(
                                [&] {
                                  double sum = 0;
                                  for (const Case& c : cases) {
                                    sum += controllers::SaturateCommand(c.nominal, params.limits, 0.0, 0.05).command.v;
                                  }
                                  g_sink = sum;
                                },
                                20) /
                            static_cast<double>(cases.size());
  // The worst a step can cost: kMaxPoints points, all near enough to bind.
  std::vector<Case> crowded(256);
  int crowded_filtered = 0;
  for (Case& c : crowded) {
    c.nominal = {0.3 + 0.3 * unit(rng), 0.2 * unit(rng)};
    for (int k = 0; k < safety::SafetyFilter::kMaxPoints; ++k) {
      const double bearing = kPi * unit(rng), range = 1.0 + 0.2 * unit(rng);
      c.points.push_back({range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)), Eigen::Vector2d::Zero(),
                          safety::PerceivedKind::kTeammate, k + 2});
    }
    const safety::SafetyReport report = filter.Filter(c.nominal, c.points);
    if (report.constraints != safety::SafetyFilter::kMaxPoints) throw std::runtime_error("safety_filter: rows pruned");
    if (report.intervened) ++crowded_filtered;
  }
  const double ours_crowded = BestMicroseconds(
                                  [&] {
                                    double sum = 0;
                                    for (const Case& c : crowded) sum += filter.Filter(c.nominal, c.points).command.v;
                                    g_sink = sum;
                                  },
                                  10) /
                              static_cast<double>(crowded.size());
  const double grid_crowded = BestMicroseconds(
                                  [&] {
                                    double sum = 0;
                                    for (std::size_t k = 0; k < crowded.size(); k += 16) sum += GridSolve(params, crowded[k]).v;
                                    g_sink = sum;
                                  },
                                  1) /
                              static_cast<double>(crowded.size() / 16);
  results.push_back({"safety_filter_step_28", ours_crowded, grid_crowded,
                     "brute-force 201x201 grid over the truck's (v, w) set",
                     "us per robot-step, 28 binding rows (the cap), " + std::to_string(100 * crowded_filtered / 256) +
                         " % filtered"});
  results.push_back({"safety_filter_overhead", ours, unfiltered, "the unfiltered command path (SaturateCommand)",
                     "us per robot-step; ratio < 1: what safety.enabled adds"});
  return results;
}

const Registrar kRegistrar("safety", SafetyBenchmarks);

}  // namespace
}  // namespace omniform::bench
