#pragma once
// TeamLocalizer: the centralized team observer of §V-B (Figs. 9–10). From all
// robots' direction (and range) observations of one frame it solves the pose
// of every robot in R1's frame (index 0), in closed form, and switches
// between triangulation and pair-wise localization. Pure core: no threads,
// no I/O, no clock; it keeps only the switching state between calls (and an
// edge table reused as scratch, which carries nothing from one call to the next).
// Units: metres, radians; poses are in R1's body frame.
//
// Strategy, for any n (2 … kMaxTeamSize):
//  1. Every triple whose six lines of sight are all seen is triangulated
//     (SolveTriangle: interior angles, sine rule, scale from its own ranges).
//     It is *active* if its smallest interior angle passes a Schmitt trigger
//     (off below min_interior_angle — 10° as in the paper — on again only
//     above min_interior_angle + angle_hysteresis) and it has been fully
//     visible for visibility_dwell consecutive frames (hysteresis in time
//     for a flickering occlusion). Occlusion turns it off at once.
//  2. Edges of a graph on the robots: (a, b) is a *triangulated* edge if an
//     active triple holds both (the best-conditioned one gives the pose,
//     eqs. 34–36), otherwise a *pair-wise* edge if a and b see each other and
//     at least one range is usable (SolvePair).
//  3. Each robot's pose is the composition along the cheapest path from R1
//     (Dijkstra; a triangulated edge costs 1, a pair-wise edge
//     pairwise_edge_cost; ties to the lower index). With three robots in
//     triangulation this is the paper's triangulation; with R1–R3 occluded
//     it is the paper's pair-wise chain R1 → R2 → R3.
//  4. The mode is kTriangulation when every localized robot was reached on
//     triangulated edges only, kPairwise when any pair-wise edge was used,
//     kNone when no robot but R1 was localized. The switch is internal: the
//     poses keep their meaning in every mode.
//
// Degenerate input — coincident robots, a zero or NaN direction, a bad range,
// inconsistent angles — never throws and never yields a NaN: the observation
// or triple is skipped, counted in invalid_observations, and a robot that
// cannot be reached is reported with valid = false (status kPartial).

#include <Eigen/Core>

#include <array>
#include <optional>
#include <vector>

#include "omniform/estimators/team_observations.h"
#include "omniform/estimators/triangle_solver.h"
#include "omniform/hybrid/hysteresis.h"

namespace omniform::estimators {

/// Values match team_pose_t's MODE_* constants.
enum class LocalizerMode : int { kNone = 0, kTriangulation = 1, kPairwise = 2 };

/// Which edges the localizer may use (kAuto in operation; the others for
/// comparisons and tests).
enum class LocalizerModeRequest { kAuto, kTriangulationOnly, kPairwiseOnly };

struct TeamLocalizerParams {
  double min_interior_angle = 0.17453292519943295;  ///< rad (10°, §V-B): below it, pair-wise
  double angle_hysteresis = 0.05235987755982988;    ///< rad (3°): back to triangulation above 13°
  int visibility_dwell = 3;             ///< frames a triple must stay fully visible to be used again
  double pairwise_edge_cost = 3.0;      ///< path cost of a pair-wise edge (a triangulated one costs 1)
  LocalizerModeRequest mode_request = LocalizerModeRequest::kAuto;
  TriangleParams triangle;

  /// Throws std::invalid_argument naming the first field out of range.
  void Validate() const;
};

enum class LocalizedBy { kNotLocalized, kReference, kTriangulation, kPairwise };

struct LocalizedRobot {
  bool valid = false;
  LocalizedBy by = LocalizedBy::kNotLocalized;  ///< the kind of the last edge on its path
  int parent = -1;                      ///< previous robot on the path from R1 (-1 for R1)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< ^1R_b
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< ^1T_b, m
  double x = 0, y = 0;                  ///< m, planar position in R1's frame
  double theta = 0;                     ///< rad, heading relative to R1 (rotation about z)
  double sigma_xy = 0;                  ///< m, approximate 1σ of the position
};

enum class LocalizerStatus {
  kOk,          ///< every robot localized
  kPartial,     ///< some robots could not be reached (valid = false)
  kNoSolution,  ///< only R1 (the reference) is known
};

struct TeamPoseEstimate {
  LocalizerStatus status = LocalizerStatus::kNoSolution;
  LocalizerMode mode = LocalizerMode::kNone;
  int num_robots = 0;
  std::array<LocalizedRobot, kMaxTeamSize> robots{};
  double scale = 0;                 ///< m per unit of the triangulated shape of the triple used for R1's
                                    ///< first edge; 0 when no triangulation was used
  double min_interior_angle = 0;    ///< rad, smallest over the fully visible triples (0 if none)
  int active_triples = 0;           ///< triples used for triangulation this frame
  int invalid_observations = 0;     ///< seen but unusable entries (zero/NaN direction, bad range)
  int degenerate_triples = 0;       ///< fully visible triples that could not be solved
};

class TeamLocalizer {
 public:
  /// Throws std::invalid_argument if params.Validate() does.
  explicit TeamLocalizer(const TeamLocalizerParams& params = {});

  /// Solves one frame. Keeps the switching state for the next call; a change
  /// of team size starts the switching state afresh.
  TeamPoseEstimate Solve(const TeamObservations& observations);

  /// Forgets the switching state.
  void Reset();
  const TeamLocalizerParams& params() const { return params_; }

 private:
  struct TripleState {
    hybrid::Hysteresis well_conditioned;
    int visible_streak;
  };
  // One directed edge of step 2: the pose of its target in its source's frame.
  struct Edge {
    bool triangulated = false;
    double quality = 0;  // smallest interior angle of the triple that gave it
    double scale = 0;    // that triple's scale
    RelativePose pose;
  };
  static int TripleIndex(int i, int j, int k) { return (i * kMaxTeamSize + j) * kMaxTeamSize + k; }

  TeamLocalizerParams params_;
  int num_robots_ = 0;
  std::vector<TripleState> triples_;  // by TripleIndex(i < j < k)
  // Solve's edge table, by a · kMaxTeamSize + b; only its n × n corner is
  // reset and used per frame (a member so that a frame does not construct
  // kMaxTeamSize² poses).
  std::array<std::optional<Edge>, kMaxTeamSize * kMaxTeamSize> edges_;
};

}  // namespace omniform::estimators
