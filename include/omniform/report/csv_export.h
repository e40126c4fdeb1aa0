#pragma once
// robot_<i>.csv (DESIGN.md "Contract of the tools", formation_report --csv):
// one file per robot with truth, one line per row of its RobotSeries:
//
//   t,x,y,theta,v_cmd,omega_cmd,mode
//   then for each leader j:  l_<j>,psi_<j>,l_<j>_est,psi_<j>_est,l_<j>_des,psi_<j>_des
//
// t [s] since the run's start; x, y [m] and theta [rad] the truth in the world
// frame; v_cmd [m/s], omega_cmd [rad/s] the robot's latest command; mode its
// hybrid controller's active mode; l [m] and psi [rad] as in run_series.h
// (truth, `_est` from the estimate the controller used, `_des` from the
// formation). A value not available at that time is an empty field, never
// NaN. Numbers with 9 significant digits; a mode holding a comma or a quote
// is quoted as RFC 4180 says.
#include <string>
#include <vector>

#include "omniform/report/run_series.h"

namespace omniform::report {

/// The header line (without the newline) of `robot`'s file.
std::string RobotCsvHeader(const RobotSeries& robot);

/// Writes `dir`/robot_<id>.csv for every robot of `series`; `dir` must exist.
/// Returns the paths written. Throws std::runtime_error naming the file that
/// could not be written.
std::vector<std::string> WriteRobotCsvFiles(const RunSeries& series, const std::string& dir);

}  // namespace omniform::report
