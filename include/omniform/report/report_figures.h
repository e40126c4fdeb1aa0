#pragma once
// The report's PNG figures (formation_report --plots), mirroring the paper's:
//
//   trajectories.png                 every robot's truth path, start poses
//                                    circled, obstacles filled (Figs. 11, 14, 19)
//   mode_timeline.png                each robot's active mode over time (Fig. 12)
//   lyapunov.png                     each follower's V (eq. 8 / eq. 23's V3) from the
//                                    truth with its mode switches (§IV-B; lyapunov_monitor.h)
//   separation_<i>_<j>.png           l_ij truth vs. estimate vs. desired (Figs. 15, 20)
//   leader_velocity_<i>_<j>.png      follower j's estimate of leader i's v and ω
//                                    vs. the truth (Fig. 16)
//   separation_bearing_<i>_<j>.png   l_ij and ψ_ij over time, truth and desired (Fig. 17)
//
// i is the leader, j the follower, as in the paper's l_ij. ψ is drawn in
// degrees in [0, 360) so that "behind" (180°) does not wrap. A figure without
// data (no mode messages, no estimate) is not written.
#include <string>
#include <vector>

#include "omniform/config/world_config.h"
#include "omniform/messages/messages.h"
#include "omniform/report/run_series.h"

namespace omniform::report {

/// Writes the figures of `series` into the existing directory `dir`; draws
/// `obstacles` on the trajectories, and the path of each movable object's
/// centre from `objects` (SIM.OBJECT_TRUTH, the box of §VI-B.4, Fig. 21),
/// dashed. Returns the paths written. Throws std::runtime_error naming the
/// file that cv::imwrite could not write.
std::vector<std::string> WriteReportFigures(const RunSeries& series,
                                            const std::vector<config::ObstacleConfig>& obstacles,
                                            const std::string& dir,
                                            const std::vector<omniform_msgs::object_truth_t>& objects = {});

}  // namespace omniform::report
