// WriteMetricsJson (run_metrics.h): the contract's JSON through JsonWriter.
#include <cctype>
#include <cmath>

#include "omniform/report/json_writer.h"
#include "omniform/report/run_metrics.h"

namespace omniform::report {

namespace {

// Keys of [A-Za-z0-9_ -] only, as the file has always had them (it was
// written by cv::FileStorage, which allows no other): any other character of a
// mode name becomes '_' ("formation/SBC" -> "formation_SBC"), so that the
// keys a sweep flattens them into stay what they were.
std::string JsonKey(const std::string& name) {
  std::string key = name.empty() ? std::string("unnamed") : name;
  for (char& c : key) {
    const bool allowed = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == ' ';
    if (!allowed) c = '_';
  }
  return key;
}

template <typename T>
void WriteIf(JsonWriter& json, const char* key, const std::optional<T>& value) {
  if (value) json.Member(key, *value);
}

// An optional metric that is not a finite number does not apply (a mean over
// nothing): omitted as the contract says, never null, which formation_sweep's
// reader (cv::FileStorage) refuses.
void WriteIf(JsonWriter& json, const char* key, const std::optional<double>& value) {
  if (value && std::isfinite(*value)) json.Member(key, *value);
}

void WriteLocalizerMode(JsonWriter& json, const char* key, const std::optional<LocalizerModeMetrics>& mode) {
  if (!mode) return;
  json.Key(key).BeginObject();
  json.Member("time_s", mode->time_s);
  WriteIf(json, "range_error_mean_pct", mode->range_error_mean_pct);
  json.EndObject();
}

void WriteRobot(JsonWriter& json, const RobotMetrics& robot) {
  json.BeginObject();
  json.Member("id", robot.id);
  WriteIf(json, "separation_tracking_error_mean_pct", robot.separation_tracking_error_mean_pct);
  WriteIf(json, "separation_estimate_error_mean_pct", robot.separation_estimate_error_mean_pct);
  WriteIf(json, "bearing_tracking_error_mean_deg", robot.bearing_tracking_error_mean_deg);
  WriteIf(json, "separation_error_moving_signed_mean_pct", robot.separation_error_moving_signed_mean_pct);
  WriteIf(json, "separation_tracking_error_nominal_mean_pct", robot.separation_tracking_error_nominal_mean_pct);
  WriteIf(json, "bearing_tracking_error_nominal_mean_deg", robot.bearing_tracking_error_nominal_mean_deg);
  WriteIf(json, "mode_switches", robot.mode_switches);
  if (!robot.time_in_mode_s.empty()) {
    json.Key("time_in_mode_s").BeginObject();
    for (const auto& [mode, seconds] : robot.time_in_mode_s) json.Member(JsonKey(mode), seconds);
    json.EndObject();
  }
  WriteIf(json, "formation_held_fraction", robot.formation_held_fraction);
  WriteIf(json, "planned_excursion_s", robot.planned_excursion_s);
  WriteIf(json, "final_separation_error_pct", robot.final_separation_error_pct);
  WriteIf(json, "longest_recovery_s", robot.longest_recovery_s);
  WriteIf(json, "acquisition_s", robot.acquisition_s);
  WriteIf(json, "reversing_s", robot.reversing_s);
  WriteIf(json, "fault_recovery_s", robot.fault_recovery_s);
  WriteIf(json, "fault_recovered", robot.fault_recovered);
  WriteIf(json, "safety_interventions", robot.safety_interventions);
  WriteIf(json, "lyapunov_switches_judged", robot.lyapunov_switches_judged);
  WriteIf(json, "lyapunov_switches_at_formation_change", robot.lyapunov_switches_at_formation_change);
  WriteIf(json, "lyapunov_rises_at_switches", robot.lyapunov_rises_at_switches);
  WriteIf(json, "lyapunov_rises_in_obstacles", robot.lyapunov_rises_in_obstacles);
  WriteIf(json, "lyapunov_rises_outside_obstacles", robot.lyapunov_rises_outside_obstacles);
  WriteIf(json, "lyapunov_largest_rise_outside_obstacles", robot.lyapunov_largest_rise_outside_obstacles);
  WriteIf(json, "obstacle_encounters", robot.obstacle_encounters);
  WriteIf(json, "obstacle_encounter_switches_max", robot.obstacle_encounter_switches_max);
  json.EndObject();
}

}  // namespace

bool WriteMetricsJson(const RunMetrics& metrics, const std::string& path) {
  JsonWriter json;
  json.BeginObject();
  json.Member("scenario", metrics.scenario);
  json.Member("duration_s", metrics.duration_s);
  WriteIf(json, "real_time_factor", metrics.real_time_factor);
  if (metrics.success) {
    json.Member("success", *metrics.success);
    json.Member("verdict", metrics.verdict);
  }
  if (metrics.collisions_robot_robot || metrics.collisions_robot_obstacle || metrics.collisions_robot_object) {
    json.Key("collisions").BeginObject();
    WriteIf(json, "robot_robot", metrics.collisions_robot_robot);
    WriteIf(json, "robot_obstacle", metrics.collisions_robot_obstacle);
    WriteIf(json, "robot_object", metrics.collisions_robot_object);
    json.EndObject();
  }
  if (metrics.frames_rendered || metrics.frames_corrupted || metrics.frames_rejected) {
    json.Key("frames").BeginObject();
    WriteIf(json, "rendered", metrics.frames_rendered);
    WriteIf(json, "corrupted", metrics.frames_corrupted);
    WriteIf(json, "rejected", metrics.frames_rejected);
    WriteIf(json, "rejected_of_corrupted_pct", metrics.frames_rejected_of_corrupted_pct);
    WriteIf(json, "clean_rejected_pct", metrics.frames_clean_rejected_pct);
    json.EndObject();
  }
  if (!metrics.robots.empty()) {
    json.Key("robots").BeginArray();
    for (const RobotMetrics& robot : metrics.robots) WriteRobot(json, robot);
    json.EndArray();
  }
  if (!metrics.formation_changes.empty()) {
    json.Key("formation_changes").BeginArray();
    for (const FormationChange& change : metrics.formation_changes) {
      json.BeginObject();
      json.Member("t_s", change.t);
      json.Member("formation", change.formation);
      json.EndObject();
    }
    json.EndArray();
  }
  if (metrics.triangulation || metrics.pairwise) {
    json.Key("localizer").BeginObject();
    WriteLocalizerMode(json, "triangulation", metrics.triangulation);
    WriteLocalizerMode(json, "pairwise", metrics.pairwise);
    json.EndObject();
  }
  if (!metrics.leader_velocity.empty()) {
    json.Key("leader_velocity").BeginArray();
    for (const LeaderVelocityMetrics& entry : metrics.leader_velocity) {
      json.BeginObject();
      json.Member("follower", entry.follower);
      WriteIf(json, "v_error_mean_pct", entry.v_error_mean_pct);
      WriteIf(json, "omega_error_mean_pct", entry.omega_error_mean_pct);
      WriteIf(json, "v_error_nominal_mean_pct", entry.v_error_nominal_mean_pct);
      WriteIf(json, "omega_error_nominal_mean_pct", entry.omega_error_nominal_mean_pct);
      json.EndObject();
    }
    json.EndArray();
  }
  if (metrics.object_contact_fraction || metrics.object_path_error_max_m) {
    json.Key("object").BeginObject();
    WriteIf(json, "contact_fraction", metrics.object_contact_fraction);
    WriteIf(json, "contact_all_fraction", metrics.object_contact_all_fraction);
    WriteIf(json, "path_error_max_m", metrics.object_path_error_max_m);
    json.EndObject();
  }
  json.EndObject();
  return WriteJsonFile(json, path);
}

}  // namespace omniform::report
