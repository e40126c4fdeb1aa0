#pragma once
// robot_<i>.csv (DESIGN.md "Contract of the tools", formation_report --csv):
// one file per robot with truth, one line per row of its RobotSeries:
//
//   t_s,x_m,y_m,theta_deg,v_cmd_mps,omega_cmd_deg_s,mode
//   then for each leader j:  l_<j>_m,psi_<j>_deg,l_<j>_est_m,psi_<j>_est_deg,l_<j>_des_m,psi_<j>_des_deg
//
// Units are in the column names, by the configs' convention (configs/README.md):
// _s seconds, _m metres, _deg degrees, _mps m/s, _deg_s degrees/s; a column
// without a suffix (mode) has no unit. Angles are in degrees, as in the configs
// and the figures, converted once here from the radians of run_series.h.
//
// t_s since the run's start; x_m, y_m and theta_deg the truth in the world
// frame (theta as the simulator gives it, not wrapped); v_cmd_mps,
// omega_cmd_deg_s the robot's latest command; mode its hybrid controller's
// active mode; l and psi as in run_series.h (truth, `_est` from the estimate
// the controller used, `_des` from the formation). A value not available at
// that time is an empty field, never NaN. Numbers with 9 significant digits;
// a mode holding a comma or a quote is quoted as RFC 4180 says.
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
