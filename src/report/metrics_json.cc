// WriteMetricsJson (run_metrics.h): the contract's JSON through cv::FileStorage.
#include <opencv2/core/persistence.hpp>

#include <cctype>

#include "omniform/report/run_metrics.h"

namespace omniform::report {

namespace {

// cv::FileStorage takes keys of [A-Za-z0-9_ -] only; any other character of a
// mode name becomes '_' ("formation/SBC" -> "formation_SBC").
std::string JsonKey(const std::string& name) {
  std::string key = name.empty() ? std::string("unnamed") : name;
  for (char& c : key) {
    const bool allowed = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == ' ';
    if (!allowed) c = '_';
  }
  return key;
}

template <typename T>
void WriteIf(cv::FileStorage& fs, const char* key, const std::optional<T>& value) {
  if (value) fs << key << *value;
}

void WriteLocalizerMode(cv::FileStorage& fs, const char* key, const std::optional<LocalizerModeMetrics>& mode) {
  if (!mode) return;
  fs << key << "{";
  fs << "time_s" << mode->time_s;
  WriteIf(fs, "range_error_mean_pct", mode->range_error_mean_pct);
  fs << "}";
}

void WriteRobot(cv::FileStorage& fs, const RobotMetrics& robot) {
  fs << "{";
  fs << "id" << robot.id;
  WriteIf(fs, "separation_tracking_error_mean_pct", robot.separation_tracking_error_mean_pct);
  WriteIf(fs, "separation_estimate_error_mean_pct", robot.separation_estimate_error_mean_pct);
  WriteIf(fs, "bearing_tracking_error_mean_deg", robot.bearing_tracking_error_mean_deg);
  WriteIf(fs, "separation_tracking_error_nominal_mean_pct", robot.separation_tracking_error_nominal_mean_pct);
  WriteIf(fs, "bearing_tracking_error_nominal_mean_deg", robot.bearing_tracking_error_nominal_mean_deg);
  WriteIf(fs, "mode_switches", robot.mode_switches);
  if (!robot.time_in_mode_s.empty()) {
    fs << "time_in_mode_s" << "{";
    for (const auto& [mode, seconds] : robot.time_in_mode_s) fs.write(JsonKey(mode), seconds);
    fs << "}";
  }
  WriteIf(fs, "formation_held_fraction", robot.formation_held_fraction);
  WriteIf(fs, "planned_excursion_s", robot.planned_excursion_s);
  WriteIf(fs, "final_separation_error_pct", robot.final_separation_error_pct);
  WriteIf(fs, "longest_recovery_s", robot.longest_recovery_s);
  WriteIf(fs, "fault_recovery_s", robot.fault_recovery_s);
  if (robot.fault_recovered) fs << "fault_recovered" << (*robot.fault_recovered ? 1 : 0);
  fs << "}";
}

}  // namespace

bool WriteMetricsJson(const RunMetrics& metrics, const std::string& path) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    if (!fs.isOpened()) return false;
    fs << "scenario" << metrics.scenario;
    fs << "duration_s" << metrics.duration_s;
    WriteIf(fs, "real_time_factor", metrics.real_time_factor);
    if (metrics.success) {
      fs << "success" << (*metrics.success ? 1 : 0);  // cv::FileStorage has no boolean
      fs << "verdict" << metrics.verdict;
    }
    if (metrics.collisions_robot_robot || metrics.collisions_robot_obstacle) {
      fs << "collisions" << "{";
      WriteIf(fs, "robot_robot", metrics.collisions_robot_robot);
      WriteIf(fs, "robot_obstacle", metrics.collisions_robot_obstacle);
      fs << "}";
    }
    if (metrics.frames_rendered || metrics.frames_corrupted || metrics.frames_rejected) {
      fs << "frames" << "{";
      WriteIf(fs, "rendered", metrics.frames_rendered);
      WriteIf(fs, "corrupted", metrics.frames_corrupted);
      WriteIf(fs, "rejected", metrics.frames_rejected);
      WriteIf(fs, "rejected_of_corrupted_pct", metrics.frames_rejected_of_corrupted_pct);
      WriteIf(fs, "clean_rejected_pct", metrics.frames_clean_rejected_pct);
      fs << "}";
    }
    if (!metrics.robots.empty()) {
      fs << "robots" << "[";
      for (const RobotMetrics& robot : metrics.robots) WriteRobot(fs, robot);
      fs << "]";
    }
    if (metrics.triangulation || metrics.pairwise) {
      fs << "localizer" << "{";
      WriteLocalizerMode(fs, "triangulation", metrics.triangulation);
      WriteLocalizerMode(fs, "pairwise", metrics.pairwise);
      fs << "}";
    }
    if (!metrics.leader_velocity.empty()) {
      fs << "leader_velocity" << "[";
      for (const LeaderVelocityMetrics& entry : metrics.leader_velocity) {
        fs << "{";
        fs << "follower" << entry.follower;
        WriteIf(fs, "v_error_mean_pct", entry.v_error_mean_pct);
        WriteIf(fs, "omega_error_mean_pct", entry.omega_error_mean_pct);
        WriteIf(fs, "v_error_nominal_mean_pct", entry.v_error_nominal_mean_pct);
        WriteIf(fs, "omega_error_nominal_mean_pct", entry.omega_error_nominal_mean_pct);
        fs << "}";
      }
      fs << "]";
    }
    if (metrics.object_contact_fraction || metrics.object_path_error_max_m) {
      fs << "object" << "{";
      WriteIf(fs, "contact_fraction", metrics.object_contact_fraction);
      WriteIf(fs, "path_error_max_m", metrics.object_path_error_max_m);
      fs << "}";
    }
    fs.release();
    return true;
  } catch (const cv::Exception&) {
    return false;
  }
}

}  // namespace omniform::report
