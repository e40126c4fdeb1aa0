#include "omniform/estimators/team_localizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omniform/estimators/angles.h"

namespace omniform::estimators {
namespace {

void Require(bool ok, const char* field, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(std::string("TeamLocalizerParams.") + field + " = " + std::to_string(value) +
                                ": expected " + expected);
  }
}

RelativePose Inverse(const RelativePose& pose) {
  RelativePose inverse = pose;
  inverse.rotation = pose.rotation.transpose();
  inverse.translation = -(inverse.rotation * pose.translation);
  return inverse;
}

}  // namespace

void TeamLocalizerParams::Validate() const {
  Require(std::isfinite(min_interior_angle) && min_interior_angle > 0 && min_interior_angle < kPi / 3,
          "min_interior_angle", min_interior_angle, "a value in (0, pi/3) rad");
  Require(std::isfinite(angle_hysteresis) && angle_hysteresis > 0 && min_interior_angle + angle_hysteresis < kPi / 3,
          "angle_hysteresis", angle_hysteresis, "a value > 0 rad with min_interior_angle + angle_hysteresis < pi/3");
  Require(visibility_dwell >= 1, "visibility_dwell", visibility_dwell, "an integer >= 1 [frames]");
  Require(std::isfinite(pairwise_edge_cost) && pairwise_edge_cost >= 1, "pairwise_edge_cost", pairwise_edge_cost,
          "a finite value >= 1");
  Require(std::isfinite(triangle.max_angle_sum_error) && triangle.max_angle_sum_error > 0,
          "triangle.max_angle_sum_error", triangle.max_angle_sum_error, "a finite value > 0 rad");
  Require(std::isfinite(triangle.max_rotation_residual) && triangle.max_rotation_residual > 0,
          "triangle.max_rotation_residual", triangle.max_rotation_residual, "a finite value > 0");
}

TeamLocalizer::TeamLocalizer(const TeamLocalizerParams& params) : params_(params) {
  params_.Validate();
  Reset();
}

void TeamLocalizer::Reset() {
  triples_.clear();
  triples_.reserve(kMaxTeamSize * kMaxTeamSize * kMaxTeamSize);
  for (int index = 0; index < kMaxTeamSize * kMaxTeamSize * kMaxTeamSize; ++index) {
    triples_.push_back({hybrid::Hysteresis(params_.min_interior_angle,
                                           params_.min_interior_angle + params_.angle_hysteresis,
                                           hybrid::HysteresisSense::kOnAboveHigh, true),
                        params_.visibility_dwell});
  }
}

TeamPoseEstimate TeamLocalizer::Solve(const TeamObservations& observations) {
  const int n = observations.num_robots();
  if (n != num_robots_) {
    Reset();
    num_robots_ = n;
  }
  TeamPoseEstimate estimate;
  estimate.num_robots = n;
  estimate.invalid_observations = observations.CountInvalid();
  const bool allow_triangulation = params_.mode_request != LocalizerModeRequest::kPairwiseOnly;
  const bool allow_pairwise = params_.mode_request != LocalizerModeRequest::kTriangulationOnly;

  // 1–2. Triangulated edges from active triples.
  auto edge = [this](int a, int b) -> std::optional<Edge>& { return edges_[static_cast<size_t>(a * kMaxTeamSize + b)]; };
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) edge(a, b).reset();
  }
  double min_angle = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      for (int k = j + 1; k < n; ++k) {
        TripleState& state = triples_[static_cast<size_t>(TripleIndex(i, j, k))];
        const int members[3] = {i, j, k};
        bool all_seen = true;
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) {
            if (a != b && !observations.at(members[a], members[b]).seen) all_seen = false;
          }
        }
        if (!all_seen) {
          state.visible_streak = 0;
          continue;
        }
        state.visible_streak = std::min(state.visible_streak + 1, params_.visibility_dwell);
        const TriangleSolution triangle = SolveTriangle(observations, i, j, k, params_.triangle);
        if (triangle.status == RelativePoseStatus::kInvalidInput) {
          ++estimate.degenerate_triples;
          continue;
        }
        // A degenerate (collinear) triple still has angles: it turns the trigger off.
        const bool well_conditioned = state.well_conditioned.Update(triangle.min_interior_angle);
        if (std::isfinite(triangle.min_interior_angle)) min_angle = std::min(min_angle, triangle.min_interior_angle);
        if (triangle.status != RelativePoseStatus::kOk) {
          ++estimate.degenerate_triples;
          continue;
        }
        if (!allow_triangulation || !well_conditioned || state.visible_streak < params_.visibility_dwell) continue;
        bool solved = true;
        for (int a = 0; a < 3; ++a) {
          for (int b = a + 1; b < 3; ++b) {
            std::optional<Edge>& forward = edge(members[a], members[b]);
            if (forward && forward->triangulated && forward->quality >= triangle.min_interior_angle) continue;
            const RelativePose pose = TriangleEdgePose(triangle, a, b, params_.triangle);
            if (pose.status != RelativePoseStatus::kOk) {
              solved = false;
              continue;
            }
            forward = Edge{true, triangle.min_interior_angle, triangle.scale, pose};
            edge(members[b], members[a]) = Edge{true, triangle.min_interior_angle, triangle.scale, Inverse(pose)};
          }
        }
        // Active even if better-conditioned triples gave all its edges.
        if (solved) {
          ++estimate.active_triples;
        } else {
          ++estimate.degenerate_triples;
        }
      }
    }
  }
  estimate.min_interior_angle = std::isfinite(min_angle) ? min_angle : 0.0;

  // 2. Pair-wise edges where no triangulated one exists.
  if (allow_pairwise) {
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        if (edge(a, b) && edge(a, b)->triangulated) continue;
        const RelativePose pose = SolvePair(observations, a, b);
        if (pose.status != RelativePoseStatus::kOk) continue;
        edge(a, b) = Edge{false, 0.0, 0.0, pose};
        edge(b, a) = Edge{false, 0.0, 0.0, Inverse(pose)};
      }
    }
  }

  // 3. Cheapest paths from R1 (Dijkstra on at most kMaxTeamSize nodes).
  std::array<double, kMaxTeamSize> cost;
  cost.fill(std::numeric_limits<double>::infinity());
  std::array<bool, kMaxTeamSize> settled{};
  std::array<bool, kMaxTeamSize> via_pairwise{};
  std::array<double, kMaxTeamSize> heading_variance{};
  cost[0] = 0;
  LocalizedRobot& reference = estimate.robots[0];
  reference.valid = true;
  reference.by = LocalizedBy::kReference;
  int localized = 1;
  bool scale_set = false;
  for (int round = 0; round < n; ++round) {
    int best = -1;
    for (int v = 0; v < n; ++v) {
      if (!settled[static_cast<size_t>(v)] && std::isfinite(cost[static_cast<size_t>(v)]) &&
          (best < 0 || cost[static_cast<size_t>(v)] < cost[static_cast<size_t>(best)])) {
        best = v;
      }
    }
    if (best < 0) break;
    settled[static_cast<size_t>(best)] = true;
    LocalizedRobot& robot = estimate.robots[static_cast<size_t>(best)];
    if (best != 0) {
      // 4. Compose along the parent edge.
      const LocalizedRobot& parent = estimate.robots[static_cast<size_t>(robot.parent)];
      const Edge& used = *edge(robot.parent, best);  // set with robot.parent below
      robot.rotation = parent.rotation * used.pose.rotation;
      robot.position = parent.position + parent.rotation * used.pose.translation;
      robot.by = used.triangulated ? LocalizedBy::kTriangulation : LocalizedBy::kPairwise;
      via_pairwise[static_cast<size_t>(best)] = via_pairwise[static_cast<size_t>(robot.parent)] || !used.triangulated;
      const double parent_heading_variance = heading_variance[static_cast<size_t>(robot.parent)];
      heading_variance[static_cast<size_t>(best)] =
          parent_heading_variance + used.pose.heading_sigma * used.pose.heading_sigma;
      robot.sigma_xy = std::sqrt(parent.sigma_xy * parent.sigma_xy +
                                 used.pose.position_sigma * used.pose.position_sigma +
                                 used.pose.translation.squaredNorm() * parent_heading_variance);
      robot.x = robot.position.x();
      robot.y = robot.position.y();
      robot.theta = std::atan2(robot.rotation(1, 0), robot.rotation(0, 0));
      robot.valid = robot.rotation.allFinite() && robot.position.allFinite() && std::isfinite(robot.sigma_xy);
      if (!robot.valid) {
        robot = LocalizedRobot{};
        continue;
      }
      ++localized;
      if (!scale_set && robot.parent == 0 && used.triangulated) {
        estimate.scale = used.scale;
        scale_set = true;
      }
    }
    for (int next = 0; next < n; ++next) {
      const std::optional<Edge>& candidate = edge(best, next);
      if (settled[static_cast<size_t>(next)] || !candidate) continue;
      const double through =
          cost[static_cast<size_t>(best)] + (candidate->triangulated ? 1.0 : params_.pairwise_edge_cost);
      if (through < cost[static_cast<size_t>(next)]) {
        cost[static_cast<size_t>(next)] = through;
        estimate.robots[static_cast<size_t>(next)].parent = best;
      }
    }
  }
  for (int v = 0; v < n; ++v) {
    if (!estimate.robots[static_cast<size_t>(v)].valid) estimate.robots[static_cast<size_t>(v)].parent = -1;
  }

  estimate.status = localized == n   ? LocalizerStatus::kOk
                    : localized == 1 ? LocalizerStatus::kNoSolution
                                     : LocalizerStatus::kPartial;
  bool any_pairwise = false;
  for (int v = 1; v < n; ++v) {
    if (estimate.robots[static_cast<size_t>(v)].valid && via_pairwise[static_cast<size_t>(v)]) any_pairwise = true;
  }
  estimate.mode = localized == 1 ? LocalizerMode::kNone
                  : any_pairwise ? LocalizerMode::kPairwise
                                 : LocalizerMode::kTriangulation;
  return estimate;
}

}  // namespace omniform::estimators
