#include "omniform/report/report_figures.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>

#include "omniform/report/collision_counter.h"
#include "omniform/report/lyapunov_monitor.h"
#include "omniform/report/plot_canvas.h"

namespace omniform::report {

namespace {

constexpr double kRadiansToDegrees = 57.29577951308232;
const cv::Scalar kTruthColor(40, 40, 40), kEstimateColor(40, 39, 214), kDesiredColor(44, 160, 44);

std::optional<double> Degrees360(const std::optional<double>& radians) {
  if (!radians) return std::nullopt;
  const double degrees = std::fmod(*radians * kRadiansToDegrees, 360.0);
  return degrees < 0 ? degrees + 360.0 : degrees;
}

std::string Pair(int leader, int follower) { return std::to_string(leader) + "_" + std::to_string(follower); }

class FigureWriter {
 public:
  explicit FigureWriter(std::string dir) : dir_(std::move(dir)) {}

  void Write(const std::string& name, const std::vector<PlotPanel>& panels) {
    const std::string path = dir_ + "/" + name;
    bool ok = false;
    try {
      ok = cv::imwrite(path, RenderPanels(panels));
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw std::runtime_error(path + ": cannot be written");
    written_.push_back(path);
  }
  const std::vector<std::string>& written() const { return written_; }

 private:
  std::string dir_;
  std::vector<std::string> written_;
};

PlotPanel Trajectories(const RunSeries& series, const std::vector<config::ObstacleConfig>& obstacles,
                       const std::vector<omniform_msgs::object_truth_t>& objects) {
  PlotPanel panel{"Trajectories, truth (Figs. 11, 14, 19); circles: start", "x [m]", "y [m]", {}, {}, {}, true};
  for (const auto& obstacle : obstacles) {
    PlotPolygon polygon;
    for (const auto& p : CollisionCounter::ObstaclePolygon(obstacle)) polygon.points.emplace_back(p.x, p.y);
    panel.polygons.push_back(polygon);
  }
  for (const RobotSeries& robot : series.robots) {
    PlotSeries path;
    path.label = "R" + std::to_string(robot.id);
    path.color = PaletteColor(robot.id - 1);
    for (const RobotRow& row : robot.rows) path.Add(row.pose.x, row.pose.y);
    if (!robot.rows.empty()) path.marks.emplace_back(robot.rows.front().pose.x, robot.rows.front().pose.y);
    panel.series.push_back(path);
  }
  // Each object's centre, in the order of its samples; its start marked.
  std::map<int32_t, PlotSeries> object_paths;
  for (const omniform_msgs::object_truth_t& truth : objects) {
    if (!std::isfinite(truth.x) || !std::isfinite(truth.y)) continue;
    auto [it, added] = object_paths.try_emplace(truth.object);
    PlotSeries& path = it->second;
    if (added) {
      path.label = "object " + std::to_string(truth.object) + " centre";
      path.color = cv::Scalar(90, 90, 90);
      path.dashed = true;
      path.marks.emplace_back(truth.x, truth.y);
    }
    path.Add(truth.x, truth.y);
  }
  for (auto& [object, path] : object_paths) panel.series.push_back(std::move(path));
  return panel;
}

std::vector<PlotPanel> ModeTimeline(const RunSeries& series) {
  std::vector<PlotPanel> panels;
  for (const RobotSeries& robot : series.robots) {
    if (robot.modes.empty()) continue;
    PlotPanel panel;
    panel.title = "R" + std::to_string(robot.id) + " active mode (Fig. 12), " + std::to_string(robot.mode_switches) +
                  " switches";
    panel.x_label = "t [s]";
    PlotSeries steps;
    steps.color = PaletteColor(robot.id - 1);
    for (const ModeInterval& interval : robot.modes) {
      auto it = std::find(panel.y_categories.begin(), panel.y_categories.end(), interval.mode);
      if (it == panel.y_categories.end()) it = panel.y_categories.insert(panel.y_categories.end(), interval.mode);
      const double level = static_cast<double>(it - panel.y_categories.begin());
      steps.Add(interval.start, level);
      steps.Add(interval.end, level);
    }
    panel.series.push_back(steps);
    panels.push_back(panel);
  }
  return panels;
}

PlotSeries Line(const std::string& label, const cv::Scalar& color, bool dashed = false) {
  PlotSeries series;
  series.label = label;
  series.color = color;
  series.dashed = dashed;
  return series;
}

/// One panel per follower with R<i>.MODE: V(t) from the truth
/// (lyapunov_monitor.h), each mode switch a vertical line, the judged ones
/// marked at V before the switch (red: V rose), the unjudged ones at a
/// formation change dashed.
std::vector<PlotPanel> LyapunovPanels(const RunSeries& series) {
  std::vector<PlotPanel> panels;
  for (const FollowerLyapunov& monitor : MonitorLyapunov(series)) {
    PlotSeries v = Line("V", PaletteColor(monitor.id - 1));
    double top = 0.0;
    std::string functions;
    for (const LyapunovSample& sample : monitor.samples) {
      v.Add(sample.t, sample.v);
      if (sample.v) top = std::max(top, *sample.v);
      if (!sample.function.empty() && functions.find(sample.function) == std::string::npos) {
        functions += (functions.empty() ? "" : ", ") + sample.function;
      }
    }
    if (functions.empty()) continue;
    top = top > 0 ? top : 1.0;
    PlotSeries switches = Line("mode switch", cv::Scalar(120, 120, 120));
    PlotSeries formation = Line("formation change", cv::Scalar(120, 120, 120), true);
    PlotSeries held = Line("V did not rise", cv::Scalar(40, 40, 40));
    PlotSeries rose = Line("V rose", cv::Scalar(40, 39, 214));
    switches.thickness = formation.thickness = 1;
    for (const LyapunovSwitch& s : monitor.switches) {
      (s.at_formation_change ? formation : switches).segments.push_back({{s.t, 0.0}, {s.t, top}});
      if (s.judged) (s.rose ? rose : held).marks.emplace_back(s.t, *s.v_before);
    }
    PlotPanel panel;
    panel.title = "R" + std::to_string(monitor.id) + ": V (" + functions + ") from truth, " +
                  std::to_string(monitor.switches.size()) + " switches, " + std::to_string(monitor.rises) +
                  " rises (" + std::to_string(monitor.rises_outside_obstacles) + " outside obstacles)";
    panel.x_label = "t [s]";
    panel.y_label = "V";
    panel.series = {v, switches, formation, held, rose};
    panels.push_back(panel);
  }
  return panels;
}

/// Fig. 20: the centralized observer's mode over the run (§V-B: triangulation,
/// pair-wise below the interior-angle threshold or on occlusion) and its mean
/// relative range error against the truth. Empty without TEAM.POSE.
std::vector<PlotPanel> LocalizerPanels(const RunSeries& series) {
  if (series.localizer.empty()) return {};
  PlotPanel mode;
  mode.title = "Centralized observer mode (Fig. 20)";
  mode.x_label = "t [s]";
  mode.y_categories = {"none", "triangulation", "pair-wise"};
  PlotSeries steps = Line("", kEstimateColor);
  PlotSeries error = Line("mean range error", kEstimateColor);
  for (const LocalizerSample& sample : series.localizer) {
    const int level = sample.mode == omniform_msgs::team_pose_t::MODE_TRIANGULATION ? 1
                      : sample.mode == omniform_msgs::team_pose_t::MODE_PAIRWISE  ? 2
                                                                                   : 0;
    steps.Add(sample.t, level);
    steps.Add(sample.t + sample.duration, level);
    error.Add(sample.t, sample.range_error_fraction
                            ? std::optional<double>(100.0 * *sample.range_error_fraction)
                            : std::nullopt);
  }
  mode.series = {steps};
  PlotPanel range{"Centralized observer: mean relative range error vs truth (sec. V-B)", "t [s]", "error [%]",
                  {error}, {}, {}, false};
  return {mode, range};
}

}  // namespace

std::vector<std::string> WriteReportFigures(const RunSeries& series,
                                            const std::vector<config::ObstacleConfig>& obstacles,
                                            const std::string& dir,
                                            const std::vector<omniform_msgs::object_truth_t>& objects) {
  FigureWriter writer(dir);
  if (!series.robots.empty()) writer.Write("trajectories.png", {Trajectories(series, obstacles, objects)});
  const std::vector<PlotPanel> modes = ModeTimeline(series);
  if (!modes.empty()) writer.Write("mode_timeline.png", modes);
  const std::vector<PlotPanel> lyapunov = LyapunovPanels(series);
  if (!lyapunov.empty()) writer.Write("lyapunov.png", lyapunov);
  const std::vector<PlotPanel> localizer = LocalizerPanels(series);
  if (!localizer.empty()) writer.Write("localizer.png", localizer);

  for (const RobotSeries& robot : series.robots) {
    for (size_t k = 0; k < robot.leaders.size(); ++k) {
      const int leader = robot.leaders[k];
      const std::string ij = std::to_string(leader) + std::to_string(robot.id);
      PlotSeries l = Line("l" + ij + " truth", kTruthColor), l_est = Line("l" + ij + " estimate", kEstimateColor),
                 l_des = Line("l" + ij + " desired", kDesiredColor, true);
      PlotSeries psi = Line("psi" + ij + " truth", kTruthColor), psi_des = Line("psi" + ij + " desired", kDesiredColor, true);
      bool any_truth = false;
      for (const RobotRow& row : robot.rows) {
        const LeaderSample& s = row.leaders[k];
        l.Add(row.t, s.separation);
        l_est.Add(row.t, s.separation_estimate);
        l_des.Add(row.t, s.separation_desired);
        psi.Add(row.t, Degrees360(s.bearing));
        psi_des.Add(row.t, Degrees360(s.bearing_desired));
        any_truth = any_truth || s.separation.has_value();
      }
      if (!any_truth) continue;
      const std::string title = "R" + std::to_string(leader) + " -> R" + std::to_string(robot.id);
      writer.Write("separation_" + Pair(leader, robot.id) + ".png",
                   {PlotPanel{title + ": separation l" + ij + ", truth vs. estimate (Figs. 15, 20)", "t [s]", "l [m]",
                              {l, l_est, l_des}, {}, {}, false}});
      writer.Write("separation_bearing_" + Pair(leader, robot.id) + ".png",
                   {PlotPanel{title + ": separation (Fig. 17)", "t [s]", "l [m]", {l, l_des}, {}, {}, false},
                    PlotPanel{title + ": bearing (Fig. 17)", "t [s]", "psi [deg]", {psi, psi_des}, {}, {}, false}});
    }
  }
  for (const LeaderVelocitySeries& pair : series.leader_velocity) {
    PlotSeries v = Line("v true", kTruthColor), v_est = Line("v estimate", kEstimateColor);
    PlotSeries w = Line("omega true", kTruthColor), w_est = Line("omega estimate", kEstimateColor);
    for (const LeaderVelocitySample& s : pair.samples) {
      v.Add(s.t, s.v_true);
      v_est.Add(s.t, s.v_estimate);
      w.Add(s.t, s.omega_true);
      w_est.Add(s.t, s.omega_estimate);
    }
    const std::string title = "R" + std::to_string(pair.follower) + "'s estimate of R" + std::to_string(pair.leader);
    writer.Write("leader_velocity_" + Pair(pair.leader, pair.follower) + ".png",
                 {PlotPanel{title + ": linear velocity (Fig. 16)", "t [s]", "v [m/s]", {v, v_est}, {}, {}, false},
                  PlotPanel{title + ": angular velocity (Fig. 16)", "t [s]", "omega [rad/s]", {w, w_est}, {}, {}, false}});
  }
  return writer.written();
}

}  // namespace omniform::report
