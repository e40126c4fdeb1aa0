#pragma once
// The one place where the controllers meet the validated scenario config
// (include/omniform/config/): the cores take plain structs and never depend
// on the YAML reader; these functions convert. Units are already SI and
// radians on both sides.

#include <vector>

#include "omniform/config/formation_config.h"
#include "omniform/config/leader_config.h"
#include "omniform/config/robot_config.h"
#include "omniform/config/scenario_config.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/grasp_pressure.h"
#include "omniform/controllers/leader_reference.h"
#include "omniform/controllers/path_segment.h"
#include "omniform/controllers/reactive_explorer.h"
#include "omniform/controllers/truck_limits.h"

namespace omniform::controllers {

TruckLimits TruckLimitsFromConfig(const config::TruckParams& truck);
ControllerGains GainsFromConfig(const config::GainsParams& gains);
Pose PoseFromConfig(const config::Pose2& pose);
SegmentSpec SegmentSpecFromConfig(const config::SegmentConfig& segment);
ReactiveExplorerParams ExplorerParamsFromConfig(const config::ExplorerParams& explorer);

/// g(t) of a `leader` with mode path, from the leader's start pose. Throws
/// std::invalid_argument when the mode is explorer (no path) or a segment is bad.
LeaderReference LeaderReferenceFromConfig(const config::LeaderConfig& leader, const Pose& start);

/// Robot `robot`'s grasp pressure (grasp_pressure.h) [m/s]: the sum over the
/// carried objects with a squeeze (`objects[k].squeeze_n`) of its offset,
/// who holds each object and from which side taken from the robots' start
/// footprints and the object's grasp region, its drive's stiffness
/// m/τ from its truck; 0 for a robot that holds none. Throws
/// std::invalid_argument for a robot the scenario does not have.
double GraspSpeedOffsetFromConfig(const config::ScenarioConfig& scenario, int robot);

}  // namespace omniform::controllers
