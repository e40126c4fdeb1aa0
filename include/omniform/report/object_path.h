#pragma once
// The path a movable object should follow, for the metric
// object.path_error_max_m (DESIGN.md "Contract of the tools"; run_metrics.h)
// and for the video's top view.
//
// Definition. The team pushes the object along the lead robot's reference
// g(t) (§IV-A, F = (g, r, H)), the object ahead of the formation at the
// offset it had from robot 1 at the start. That offset is taken in robot 1's
// start frame, o = R(−θ₁(0)) · (c_obj(0) − p₁(0)) from the config's
// `objects[k]` and `robots[0].start`, and carried with g's heading:
//
//   path_k = { p_g(s) + R(θ_g(s)) · o  :  s ∈ [0, T_g] }
//
// For a straight g this is g translated by the object's initial offset; on a
// curve the offset turns with the reference, as a box held ahead of a
// formation that turns does. The path error at one instant is the distance
// of the object's centre to the nearest point of path_k (not to the point
// of time t: a box that lags behind along the path is not off it).
//
// g is sampled every kPathSampleStep (≤ 1 cm between samples at the
// trucks' ≤ 1 m/s); the distance is to the polyline through the samples, so
// on a line it is exact and on an arc of radius R ≥ 0.5 m the chord is within
// (1 cm)² / (8R) ≤ 25 µm of the curve. Units: metres, radians, world frame.
// Pure: no I/O.
#include <vector>

#include "omniform/config/world_config.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/leader_reference.h"

namespace omniform::report {

/// [s] time between samples of g.
inline constexpr double kPathSampleStep = 0.01;

/// g(s) at s = 0, step, 2·step, …, and at Duration(); at most 1e6 samples
/// (the step grows for longer references). `step` > 0.
std::vector<controllers::Pose> SampleLeaderReference(const controllers::LeaderReference& reference,
                                                     double step = kPathSampleStep);

/// path_k above, from the sampled g, robot 1's start pose and the object's config.
std::vector<controllers::BodyPoint> ObjectReferencePath(const std::vector<controllers::Pose>& sampled_reference,
                                                        const controllers::Pose& leader_start,
                                                        const config::ObjectConfig& object);

/// Distance [m] from `point` to the polyline (to the point itself when it has
/// one vertex). Precondition: `polyline` is not empty.
double DistanceToPolyline(const controllers::BodyPoint& point, const std::vector<controllers::BodyPoint>& polyline);

}  // namespace omniform::report
