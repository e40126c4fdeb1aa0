#include "omniform/report/csv_export.h"

#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>

namespace omniform::report {

namespace {

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

std::string Field(const std::optional<double>& value) { return value ? Number(*value) : std::string(); }

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

/// An angle or an angular rate in the file's unit, degrees, from radians.
std::string Degrees(double radians) { return Number(radians * kDegreesPerRadian); }
std::string Degrees(const std::optional<double>& radians) {
  return radians ? Degrees(*radians) : std::string();
}

std::string Quoted(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

std::string RobotCsvHeader(const RobotSeries& robot) {
  std::string header = "t_s,x_m,y_m,theta_deg,v_cmd_mps,omega_cmd_deg_s,mode";
  for (const int j : robot.leaders) {
    const std::string n = std::to_string(j);
    header += ",l_" + n + "_m,psi_" + n + "_deg,l_" + n + "_est_m,psi_" + n + "_est_deg,l_" + n + "_des_m,psi_" + n +
              "_des_deg";
  }
  return header;
}

std::vector<std::string> WriteRobotCsvFiles(const RunSeries& series, const std::string& dir) {
  std::vector<std::string> written;
  for (const RobotSeries& robot : series.robots) {
    const std::string path = dir + "/robot_" + std::to_string(robot.id) + ".csv";
    std::ofstream out(path);
    if (!out) throw std::runtime_error(path + ": cannot be written");
    out << RobotCsvHeader(robot) << '\n';
    for (const RobotRow& row : robot.rows) {
      out << Number(row.t) << ',' << Number(row.pose.x) << ',' << Number(row.pose.y) << ','
          << Degrees(row.pose.theta) << ',' << Field(row.v_command) << ',' << Degrees(row.omega_command) << ','
          << Quoted(row.mode);
      for (const LeaderSample& leader : row.leaders) {
        out << ',' << Field(leader.separation) << ',' << Degrees(leader.bearing) << ','
            << Field(leader.separation_estimate) << ',' << Degrees(leader.bearing_estimate) << ','
            << Field(leader.separation_desired) << ',' << Degrees(leader.bearing_desired);
      }
      out << '\n';
    }
    out.close();
    if (!out) throw std::runtime_error(path + ": write failed");
    written.push_back(path);
  }
  return written;
}

}  // namespace omniform::report
