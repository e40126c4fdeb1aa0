// LiveViewModel and LiveViewRenderer (live_view.h).
#include "omniform/report/live_view.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <set>
#include <stdexcept>
#include <utility>

#include "omniform/config/config_error.h"
#include "omniform/report/frame_image.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_series.h"

namespace omniform::report {

namespace {

bool Finite(double x, double y, double theta) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta); }

omniform_msgs::pose_truth_t TruthAt(double x, double y) {
  omniform_msgs::pose_truth_t truth{};
  truth.x = x;
  truth.y = y;
  return truth;
}

}  // namespace

LiveViewScene LiveViewSceneFromConfig(const config::ScenarioConfig& scenario) {
  LiveViewScene scene;
  scene.name = scenario.name;
  scene.options = ReportOptionsFromConfig(scenario);
  for (const auto& robot : scenario.robots) {
    scene.robots.push_back(robot.id);
    scene.starts.push_back({robot.start.x, robot.start.y, robot.start.theta});
  }
  std::sort(scene.robots.begin(), scene.robots.end());
  return scene;
}

// ---------------------------------------------------------------- LiveViewModel

LiveViewModel::LiveViewModel(std::shared_ptr<const LiveViewScene> scene) { SetScene(std::move(scene)); }

void LiveViewModel::SetScene(std::shared_ptr<const LiveViewScene> scene) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!scene) return;
  scene_ = std::move(scene);
  ++scene_version_;
  news_ = true;
  // Robots the scene does not have are not shown.
  for (auto it = slots_.begin(); it != slots_.end();) {
    const bool known = std::find(scene_->robots.begin(), scene_->robots.end(), it->first) != scene_->robots.end();
    it = known ? std::next(it) : slots_.erase(it);
  }
}

bool LiveViewModel::Accept(int robot, int channel_robot) {
  bool known = robot == channel_robot;
  if (known && scene_) {
    known = std::find(scene_->robots.begin(), scene_->robots.end(), robot) != scene_->robots.end();
  } else if (known) {
    known = robot >= 1 && robot <= kMaxLiveRobots;
  }
  if (!known) ++counters_.rejected;
  return known;
}

LiveViewModel::Slot& LiveViewModel::SlotOf(int robot) {
  Slot& slot = slots_[robot];
  slot.robot.id = robot;
  return slot;
}

void LiveViewModel::Refresh(bool* fresh) {
  if (*fresh) ++counters_.dropped;
  *fresh = true;
  ++counters_.received;
  news_ = true;
}

void LiveViewModel::See(int64_t utime) {
  // Without SIM.CLOCK the newest message time is the run's time.
  if (!clock_seen_) newest_utime_ = std::max(newest_utime_, utime);
}

void LiveViewModel::TakeTruth(const omniform_msgs::pose_truth_t& truth, int channel_robot) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!Accept(truth.robot, channel_robot)) return;
  if (!Finite(truth.x, truth.y, truth.theta)) {
    ++counters_.rejected;
    return;
  }
  Slot& slot = SlotOf(truth.robot);
  slot.has_truth = true;
  slot.robot.pose = controllers::Pose{truth.x, truth.y, truth.theta};
  slot.robot.pose_source = PoseSource::kTruth;
  slot.robot.pose_utime = truth.utime;
  Refresh(&slot.fresh_pose);
  See(truth.utime);
}

void LiveViewModel::TakeMode(const omniform_msgs::mode_t& mode, int channel_robot) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!Accept(mode.robot, channel_robot)) return;
  Slot& slot = SlotOf(mode.robot);
  slot.robot.mode = mode.mode;
  Refresh(&slot.fresh_mode);
  See(mode.utime);
}

void LiveViewModel::TakeFrame(std::shared_ptr<const omniform_msgs::frame_t> frame, int channel_robot) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!frame || !Accept(frame->robot, channel_robot)) {
    if (!frame) ++counters_.rejected;
    return;
  }
  Slot& slot = SlotOf(frame->robot);
  See(frame->utime);
  slot.robot.frame = std::move(frame);
  Refresh(&slot.fresh_frame);
}

void LiveViewModel::TakeFormation(const omniform_msgs::formation_t& formation) {
  auto kept = std::make_shared<const omniform_msgs::formation_t>(formation);
  const std::lock_guard<std::mutex> lock(mutex_);
  formation_ = std::move(kept);
  news_ = true;
  See(formation.utime);
}

void LiveViewModel::TakeTeamPose(const omniform_msgs::team_pose_t& team) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const size_t count = std::min(static_cast<size_t>(std::max<int16_t>(team.num_robots, 0)), team.poses.size());
  for (size_t k = 0; k < count; ++k) {
    const omniform_msgs::robot_pose_t& pose = team.poses[k];
    if (!pose.valid) continue;
    if (!Finite(pose.x, pose.y, pose.theta)) {
      ++counters_.rejected;
      continue;
    }
    if (!Accept(pose.robot, pose.robot)) continue;
    Slot& slot = SlotOf(pose.robot);
    if (slot.has_truth) continue;
    slot.robot.pose = controllers::Pose{pose.x, pose.y, pose.theta};
    slot.robot.pose_source = PoseSource::kTeamPose;
    slot.robot.pose_utime = team.utime;
    Refresh(&slot.fresh_pose);
  }
  See(team.utime);
}

void LiveViewModel::TakeClock(const omniform_msgs::sim_clock_t& clock) {
  const std::lock_guard<std::mutex> lock(mutex_);
  ++clocks_;
  clock_seen_ = true;
  newest_utime_ = std::max(newest_utime_, clock.utime);
  if (!clock.running) ended_ = true;
  news_ = true;
}

void LiveViewModel::TakeRunInfo(const omniform_msgs::run_info_t& info) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (run_info_seen_) return;
    run_info_seen_ = true;
    if (scene_) return;
  }
  std::shared_ptr<const LiveViewScene> scene;
  try {
    const std::string name = info.config_path.empty() ? "SIM.RUN_INFO" : info.config_path;
    scene = std::make_shared<const LiveViewScene>(
        LiveViewSceneFromConfig(config::LoadScenarioConfigFromString(info.config_text, name)));
  } catch (const std::exception&) {
    // A config that does not load (ConfigError, a bad leader segment): the
    // view goes on without a scene.
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counters_.rejected;
    return;
  }
  SetScene(std::move(scene));
}

void LiveViewModel::CountDropped(uint64_t count) {
  const std::lock_guard<std::mutex> lock(mutex_);
  counters_.received += count;
  counters_.dropped += count;
}

LiveViewSnapshot LiveViewModel::Take() {
  const std::lock_guard<std::mutex> lock(mutex_);
  LiveViewSnapshot snapshot;
  snapshot.scene = scene_;
  snapshot.scene_version = scene_version_;
  snapshot.t = 1e-6 * static_cast<double>(newest_utime_);
  snapshot.news = news_;
  news_ = false;
  std::set<int> ids;
  if (scene_) ids.insert(scene_->robots.begin(), scene_->robots.end());
  for (const auto& [id, slot] : slots_) ids.insert(id);
  for (const int id : ids) {
    const auto it = slots_.find(id);
    if (it == slots_.end()) {
      LiveRobot robot;
      robot.id = id;
      snapshot.robots.push_back(robot);
      continue;
    }
    Slot& slot = it->second;
    for (bool* fresh : {&slot.fresh_pose, &slot.fresh_mode, &slot.fresh_frame}) {
      if (*fresh) ++counters_.drawn;
      *fresh = false;
    }
    snapshot.robots.push_back(slot.robot);
  }
  snapshot.formation = formation_;
  snapshot.counters = counters_;
  return snapshot;
}

LiveViewCounters LiveViewModel::counters() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

bool LiveViewModel::Ended() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return ended_;
}

uint64_t LiveViewModel::clocks() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return clocks_;
}

// ---------------------------------------------------------------- LiveViewRenderer

LiveViewRenderer::LiveViewRenderer(double scale) : scale_(scale) {
  if (!(scale > 0.0 && scale <= 4.0)) throw std::invalid_argument("live view: scale must be in (0, 4], got " + std::to_string(scale));
}

void LiveViewRenderer::Rebuild(const LiveViewSnapshot& snapshot, const std::vector<int>& robots) {
  // The region: VideoWorldBounds over the scene and the poses (as truths),
  // and the region shown so far, so that a rebuilt view does not jump back.
  RunLog points;
  ReportOptions options;
  if (snapshot.scene) {
    options = snapshot.scene->options;
    for (const auto& start : snapshot.scene->starts) points.truths.push_back(TruthAt(start.x, start.y));
  }
  for (const LiveRobot& robot : snapshot.robots) {
    if (robot.pose) points.truths.push_back(TruthAt(robot.pose->x, robot.pose->y));
  }
  if (canvas_ && scene_version_ == snapshot.scene_version) {
    points.truths.push_back(TruthAt(world_.x, world_.y));
    points.truths.push_back(TruthAt(world_.x + world_.width, world_.y + world_.height));
  }
  world_ = VideoWorldBounds(points, options);
  robots_ = robots;
  scene_version_ = snapshot.scene_version;
  canvas_.emplace(options, robots_, world_, scale_);
  inset_of_.clear();
  insets_.clear();
}

cv::Mat LiveViewRenderer::Draw(const LiveViewSnapshot& snapshot) {
  std::vector<int> robots;
  for (const LiveRobot& robot : snapshot.robots) robots.push_back(robot.id);
  if (robots.empty()) {
    const VideoCanvas probe(ReportOptions{}, {1}, cv::Rect2d(-1, -1, 2, 2), scale_);
    cv::Mat waiting(probe.size(), CV_8UC3, cv::Scalar(70, 70, 70));
    cv::putText(waiting, "waiting for the run", {20, waiting.rows / 2}, cv::FONT_HERSHEY_SIMPLEX,
                std::max(0.4, 0.8 * scale_), cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    return waiting;
  }
  bool rebuild = !canvas_ || robots != robots_ || scene_version_ != snapshot.scene_version;
  if (!rebuild && !snapshot.scene) {
    // Without a scene the region follows the robots.
    for (const LiveRobot& robot : snapshot.robots) {
      if (robot.pose && !world_.contains(cv::Point2d(robot.pose->x, robot.pose->y))) rebuild = true;
    }
  }
  if (rebuild) Rebuild(snapshot, robots);

  const int64_t now = static_cast<int64_t>(std::llround(snapshot.t * 1e6));
  const auto max_age = static_cast<int64_t>(kMaxSampleAge * 1e6);
  VideoState state;
  state.t = snapshot.t;
  std::vector<cv::Mat> insets;
  bool team_poses = false;
  for (const LiveRobot& robot : snapshot.robots) {
    VideoRobotState drawn;
    drawn.id = robot.id;
    drawn.mode = robot.mode;
    // A pose older than the report's sample age (a killed link) is not drawn.
    if (robot.pose && now - robot.pose_utime <= max_age) {
      drawn.pose = robot.pose;
      canvas_->ExtendTrail(robot.id, *robot.pose);
      team_poses = team_poses || robot.pose_source == PoseSource::kTeamPose;
    }
    state.robots.push_back(drawn);
    cv::Mat inset;
    if (robot.frame && now - robot.frame->utime <= max_age) {
      if (inset_of_[robot.id] != robot.frame) {
        insets_[robot.id] = canvas_->FitInset(FrameToBgr(*robot.frame));
        inset_of_[robot.id] = robot.frame;
      }
      inset = insets_[robot.id];
    }
    insets.push_back(inset);
  }
  // The formation's desired places where the leader's pose is drawn (the
  // crosses of formation_report's video).
  if (snapshot.formation) {
    for (const VideoRobotState& robot : state.robots) {
      if (robot.id == 1 && robot.pose) {
        SetDesiredPositions(*snapshot.formation, *robot.pose, &state);
        break;
      }
    }
  }
  cv::Mat image = canvas_->Draw(state, insets);
  if (team_poses) {
    const cv::Rect top = canvas_->TopViewRect();
    cv::putText(image, "poses: TEAM.POSE, in R1's frame (no truth)", {8, top.height - 28}, cv::FONT_HERSHEY_SIMPLEX,
                std::max(0.3, 0.45 * scale_), cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  }
  return image;
}

}  // namespace omniform::report
