#include "omniform/report/sweep_results.h"

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>

#include "omniform/report/json_writer.h"
#include "omniform/report/plot_canvas.h"
#include "omniform/report/run_metrics.h"

namespace omniform::report {

namespace {

/// The main metrics of the summary, and which end of their range is the worst.
struct SummaryMetric {
  const char* key;
  bool higher_is_worse;
};
constexpr SummaryMetric kSummaryMetrics[] = {
    {"final_separation_error_pct", true},
    {"formation_held_fraction", false},
    {"longest_recovery_s", true},
    {"acquisition_s", true},
    {"reversing_s", true},
    {"planned_excursion_s", true},
    {"separation_tracking_error_mean_pct", true},
    {"separation_tracking_error_nominal_mean_pct", true},
    {"bearing_tracking_error_mean_deg", true},
    {"bearing_tracking_error_nominal_mean_deg", true},
    {"separation_estimate_error_mean_pct", true},
    {"separation_error_moving_signed_mean_pct", true},
    {"fault_recovery_s", true},
    {"fault_recovered", false},
    {"lyapunov_rises_at_switches", true},
    {"lyapunov_rises_outside_obstacles", true},
    {"obstacle_encounter_switches_max", true},
    {"leader_velocity_v_error_mean_pct", true},
    {"leader_velocity_v_error_nominal_mean_pct", true},
    {"leader_velocity_omega_error_mean_pct", true},
    {"leader_velocity_omega_error_nominal_mean_pct", true},
};
constexpr const char* kLeaderVelocityPrefix = "leader_velocity_";

/// cv::FileStorage reads a JSON boolean as the integer 1 or 0: the metrics
/// contract's booleans are known by their keys.
bool IsBooleanKey(const std::string& key) {
  for (const char* boolean : kMetricsBooleanKeys) {
    if (key == boolean) return true;
  }
  return false;
}

std::string Join(const std::string& prefix, const std::string& name) {
  return prefix.empty() ? name : prefix + "_" + name;
}

/// "R<id>" for an element of "robots" ("id") or "leader_velocity" ("follower"), else its index.
std::string ElementName(const cv::FileNode& element, size_t index, const char** id_key) {
  *id_key = nullptr;
  for (const char* key : {"id", "follower"}) {
    if (element.isMap() && element[key].isInt()) {
      *id_key = key;
      return "R" + std::to_string(static_cast<int>(element[key]));
    }
  }
  return std::to_string(index);
}

void Flatten(const cv::FileNode& node, const std::string& prefix, SweepRun* run, const char* skip = nullptr) {
  if (node.isMap()) {
    for (const cv::FileNode child : node) {
      if (skip != nullptr && child.name() == skip) continue;
      Flatten(child, Join(prefix, child.name()), run);
    }
  } else if (node.isSeq()) {
    for (size_t k = 0; k < node.size(); ++k) {
      const char* id_key = nullptr;
      const std::string name = ElementName(node[static_cast<int>(k)], k, &id_key);
      // A robot's keys are "R<id>_…", not "robots_R<id>_…".
      Flatten(node[static_cast<int>(k)], prefix == "robots" ? name : Join(prefix, name), run, id_key);
    }
  } else if (node.isInt() || node.isReal()) {
    SweepValue value;
    value.is_integer = node.isInt();
    value.is_boolean = node.isInt() && IsBooleanKey(node.name());
    value.number = node.isInt() ? static_cast<double>(static_cast<int>(node)) : static_cast<double>(node);
    run->values.emplace_back(prefix, value);
  } else if (node.isString()) {
    SweepValue value;
    value.is_text = true;
    value.text = static_cast<std::string>(node);
    run->values.emplace_back(prefix, value);
  }
}

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

/// A CSV field as RFC 4180 quotes it.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

/// Every flattened key of every run, first-seen order.
std::vector<std::string> AllKeys(const SweepResults& results) {
  std::vector<std::string> keys;
  std::set<std::string> seen;
  for (const SweepRun& run : results.runs) {
    for (const auto& [key, value] : run.values) {
      if (seen.insert(key).second) keys.push_back(key);
    }
  }
  return keys;
}

std::set<int> FollowerIds(const SweepResults& results) {
  std::set<int> ids;
  for (const SweepRun& run : results.runs) {
    for (const auto& [id, metrics] : run.followers) ids.insert(id);
  }
  return ids;
}

/// The values of one follower's metric over the runs that have it, with their seeds.
std::vector<std::pair<int, double>> ValuesOf(const SweepResults& results, int follower, const std::string& key) {
  std::vector<std::pair<int, double>> values;
  for (const SweepRun& run : results.runs) {
    const auto robot = run.followers.find(follower);
    if (!run.ran || robot == run.followers.end()) continue;
    const auto value = robot->second.find(key);
    if (value != robot->second.end()) values.emplace_back(run.seed, value->second);
  }
  return values;
}

std::string SuccessText(const SweepResults& results) {
  char text[96];
  std::snprintf(text, sizeof(text), "%d of %zu runs succeeded (%.0f %%)", results.Successes(), results.runs.size(),
                100.0 * results.SuccessFraction());
  return text;
}

}  // namespace

int SweepResults::Successes() const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(),
                                        [](const SweepRun& run) { return run.ran && run.success.value_or(false); }));
}

int SweepResults::FailedToRun() const {
  return static_cast<int>(std::count_if(runs.begin(), runs.end(), [](const SweepRun& run) { return !run.ran; }));
}

double SweepResults::SuccessFraction() const {
  return runs.empty() ? 0.0 : static_cast<double>(Successes()) / static_cast<double>(runs.size());
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

bool ReadRunMetrics(const std::string& path, SweepRun* run, std::string* error) {
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
    if (!fs.isOpened()) {
      *error = path + ": cannot be read";
      return false;
    }
    const cv::FileNode root = fs.root();
    if (!root.isMap() || root["duration_s"].empty()) {
      *error = path + ": not a metrics JSON (no duration_s)";
      return false;
    }
    run->values.clear();
    run->followers.clear();
    Flatten(root, "", run, "scenario");
    if (root["success"].isInt()) run->success = static_cast<int>(root["success"]) != 0;
    if (root["verdict"].isString()) run->verdict = static_cast<std::string>(root["verdict"]);
    for (const cv::FileNode robot : root["robots"]) {
      if (robot["planned_excursion_s"].empty()) continue;  // not a follower
      auto& metrics = run->followers[static_cast<int>(robot["id"])];
      for (const cv::FileNode key : robot) {
        if (key.isReal() || key.isInt()) metrics[key.name()] = static_cast<double>(key);
      }
    }
    // A follower's estimates of its leaders' velocities (Fig. 16) are its own figures too.
    for (const cv::FileNode entry : root["leader_velocity"]) {
      if (!entry["follower"].isInt()) continue;
      const auto follower = run->followers.find(static_cast<int>(entry["follower"]));
      if (follower == run->followers.end()) continue;
      for (const cv::FileNode key : entry) {
        if ((key.isReal() || key.isInt()) && key.name() != "follower") {
          follower->second[kLeaderVelocityPrefix + key.name()] = static_cast<double>(key);
        }
      }
    }
    return true;
  } catch (const cv::Exception& e) {
    *error = path + ": " + e.what();
    return false;
  }
}

bool WriteSweepJson(const SweepResults& results, const std::string& path) {
  JsonWriter json;
  json.BeginObject();
  json.Member("scenario", results.scenario);
  json.Member("config", results.config);
  json.Member("first_seed", results.first_seed);
  if (results.corruption) json.Member("corruption", *results.corruption);
  json.Key("seeds").BeginArray();
  for (const SweepRun& run : results.runs) json.Value(run.seed);
  json.EndArray();
  json.Member("runs_total", results.runs.size());
  json.Member("successes", results.Successes());
  json.Member("runs_failed_to_run", results.FailedToRun());
  json.Member("success_fraction", results.SuccessFraction());
  json.Key("runs").BeginArray();
  for (const SweepRun& run : results.runs) {
    json.BeginObject();
    json.Member("seed", run.seed);
    json.Member("ran", run.ran);
    json.Member("wall_s", run.wall_s);
    if (!run.ran) json.Member("error", run.error);
    for (const auto& [key, value] : run.values) {
      json.Key(key);
      if (value.is_text) {
        json.Value(value.text);
      } else if (value.is_boolean) {
        json.Value(value.number != 0.0);
      } else if (value.is_integer) {
        json.Value(static_cast<long long>(value.number));
      } else {
        json.Value(value.number);
      }
    }
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
  return WriteJsonFile(json, path);
}

bool WriteSweepCsv(const SweepResults& results, const std::string& path) {
  std::ofstream out(path);
  if (!out) return false;
  const std::vector<std::string> keys = AllKeys(results);
  out << "seed,ran,wall_s,error";
  for (const std::string& key : keys) out << ',' << CsvField(key);
  out << '\n';
  for (const SweepRun& run : results.runs) {
    out << run.seed << ',' << (run.ran ? 1 : 0) << ',' << Number(run.wall_s) << ',' << CsvField(run.error);
    std::map<std::string, const SweepValue*> by_key;
    for (const auto& [key, value] : run.values) by_key[key] = &value;
    for (const std::string& key : keys) {
      out << ',';
      const auto it = by_key.find(key);
      if (it == by_key.end()) continue;
      out << (it->second->is_text ? CsvField(it->second->text) : Number(it->second->number));
    }
    out << '\n';
  }
  return static_cast<bool>(out);
}

bool WriteSweepFigure(const SweepResults& results, const std::string& path) {
  PlotPanel final_error, held;
  const std::string success = SuccessText(results);
  final_error.title = results.scenario + ": " + success;
  final_error.x_label = "seed";
  final_error.y_label = "final_separation_error_pct [%]";
  held.title = "formation held fraction per seed (" + success + ")";
  held.x_label = "seed";
  held.y_label = "formation_held_fraction";
  const double first = results.runs.empty() ? 0.0 : results.runs.front().seed;
  const double last = results.runs.empty() ? 1.0 : results.runs.back().seed;
  for (const int id : FollowerIds(results)) {
    const cv::Scalar color = PaletteColor(id - 1);  // as in the report's figures
    for (const auto& [panel, key] : {std::pair<PlotPanel*, const char*>{&final_error, "final_separation_error_pct"},
                                     std::pair<PlotPanel*, const char*>{&held, "formation_held_fraction"}}) {
      const std::vector<std::pair<int, double>> values = ValuesOf(results, id, key);
      if (values.empty()) continue;
      PlotSeries dots;
      dots.color = color;
      std::vector<double> numbers;
      for (const auto& [seed, value] : values) {
        dots.marks.emplace_back(seed, value);
        numbers.push_back(value);
      }
      const double median = Median(numbers);
      char label[64];
      std::snprintf(label, sizeof(label), "R%d (median %.3g)", id, median);
      dots.label = label;
      dots.dashed = true;
      dots.thickness = 1;
      dots.segments = {{{first, median}, {last, median}}};
      panel->series.push_back(std::move(dots));
    }
  }
  PlotSeries threshold;
  threshold.label = "success: <= 5 %";
  threshold.color = cv::Scalar(0, 0, 200);
  threshold.thickness = 1;
  threshold.segments = {{{first, kSuccessMaxFinalSeparationErrorPct}, {last, kSuccessMaxFinalSeparationErrorPct}}};
  final_error.series.push_back(threshold);
  // Keep the whole [0, 1] range of a fraction in view.
  PlotSeries bounds;
  bounds.color = cv::Scalar(255, 255, 255);
  bounds.thickness = 1;
  bounds.segments = {{{first, 0.0}}, {{first, 1.0}}};
  held.series.push_back(bounds);
  try {
    return cv::imwrite(path, RenderPanels({final_error, held}));
  } catch (const cv::Exception&) {
    return false;
  }
}

std::string SweepSummary(const SweepResults& results) {
  std::string text;
  char line[256];
  std::snprintf(line, sizeof(line), "%-8s %-44s %10s %10s %6s\n", "follower", "metric", "median", "worst", "runs");
  text += line;
  for (const int id : FollowerIds(results)) {
    for (const SummaryMetric& metric : kSummaryMetrics) {
      std::vector<double> values;
      for (const auto& [seed, value] : ValuesOf(results, id, metric.key)) values.push_back(value);
      if (values.empty()) continue;
      const double worst = metric.higher_is_worse ? *std::max_element(values.begin(), values.end())
                                                  : *std::min_element(values.begin(), values.end());
      std::snprintf(line, sizeof(line), "R%-7d %-44s %10.3f %10.3f %6zu\n", id, metric.key, Median(values), worst,
                    values.size());
      text += line;
    }
  }
  std::snprintf(line, sizeof(line), "%-8s %-7s %s\n", "seed", "success", "verdict");
  text += line;
  for (const SweepRun& run : results.runs) {
    const char* success = !run.ran || !run.success ? "-" : (*run.success ? "1" : "0");
    const std::string verdict = !run.ran ? "did not run: " + run.error
                                         : (run.verdict.empty() ? std::string("no verdict") : run.verdict);
    std::snprintf(line, sizeof(line), "%-8d %-7s ", run.seed, success);
    text += line + verdict + "\n";
  }
  std::snprintf(line, sizeof(line), "%s: %s, %d failed to run\n", results.scenario.c_str(), SuccessText(results).c_str(),
                results.FailedToRun());
  text += line;
  return text;
}

}  // namespace omniform::report
