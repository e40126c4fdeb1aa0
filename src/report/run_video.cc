// WriteRunVideo (run_video.h): the metrics pass's state plus a streaming pass
// over the log's frames, one MJPG video frame per chosen truth tick, written
// by VideoFileWriter (FFmpeg).
#include "omniform/report/run_video.h"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <vector>

#include "omniform/report/frame_image.h"
#include "omniform/report/video_canvas.h"
#include "omniform/report/video_file_writer.h"

namespace omniform::report {

namespace {

constexpr double kDefaultFps = 20.0;
constexpr double kMaxFps = 240.0;
/// Insets waiting for a video frame whose other insets are not read yet: past
/// this many (a log whose robots' frames are far apart), the frame is written
/// with what it has.
constexpr size_t kMaxPendingInsets = 64;

int64_t ToMicros(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }

/// The ordinal (among the robot's frames in log order) of each target's frame, -1 for none.
std::vector<int64_t> FramesNeeded(const std::vector<FrameRecord>& frames, int robot, const std::vector<int64_t>& targets) {
  std::vector<std::pair<int64_t, int64_t>> by_time;  // (utime, ordinal)
  for (const FrameRecord& frame : frames) {
    if (frame.robot == robot) by_time.emplace_back(frame.utime, static_cast<int64_t>(by_time.size()));
  }
  std::stable_sort(by_time.begin(), by_time.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<int64_t> needed;
  needed.reserve(targets.size());
  const int64_t max_age = ToMicros(kMaxSampleAge);
  for (const int64_t target : targets) {
    const auto it = std::upper_bound(by_time.begin(), by_time.end(), target,
                                     [](int64_t t, const auto& entry) { return t < entry.first; });
    if (it == by_time.begin() || target - std::prev(it)->first > max_age) {
      needed.push_back(-1);
    } else {
      needed.push_back(std::prev(it)->second);
    }
  }
  return needed;
}

/// The latest sample at or before a time, for streams sorted by time.
template <typename Sample, typename Time>
class Cursor {
 public:
  Cursor(const std::vector<Sample>& samples, Time time) : samples_(samples), time_(time) {}
  const Sample* At(int64_t utime) {
    while (next_ < samples_.size() && time_(samples_[next_]) <= utime) ++next_;
    return next_ == 0 ? nullptr : &samples_[next_ - 1];
  }

 private:
  const std::vector<Sample>& samples_;
  Time time_;
  size_t next_ = 0;
};

class VideoPass {
 public:
  VideoPass(const RunLog& log, const RunSeries& series, const ReportOptions& options, const VideoOptions& video,
            std::vector<int> robots, std::vector<int64_t> targets)
      : series_(series), robots_(std::move(robots)), targets_(std::move(targets)),
        canvas_(options, robots_, VideoWorldBounds(log, options), video.scale),
        formations_(log.formations, [](const omniform_msgs::formation_t& f) { return f.utime; }) {
    for (const int robot : robots_) {
      needed_.push_back(FramesNeeded(log.frames, robot, targets_));
      std::map<int64_t, size_t> last_use;
      for (size_t n = 0; n < targets_.size(); ++n) {
        if (needed_.back()[n] >= 0) last_use[needed_.back()[n]] = n;
      }
      last_use_.push_back(std::move(last_use));
      read_.push_back(0);
      cache_.emplace_back();
      row_cursor_.push_back(0);
    }
    for (const auto& object : log.object_truths) objects_[object.object].push_back(object);
    video_.fps = video.fps > 0 ? video.fps : DefaultFps();
    writer_ = std::make_unique<VideoFileWriter>(video.path, video_.fps, canvas_.size());
    video_.backend = writer_->backend();
  }

  void Take(const lcm::LogEvent& event) {
    int robot = 0;
    std::string suffix;
    if (!ParseRobotChannel(event.channel, &robot, &suffix) || suffix != messages::kImage) return;
    const auto index = static_cast<size_t>(std::find(robots_.begin(), robots_.end(), robot) - robots_.begin());
    if (index == robots_.size() || !DecodeFrameEvent(event.data, event.datalen, robot, &frame_)) return;
    const int64_t ordinal = read_[index]++;
    if (last_use_[index].count(ordinal) != 0) {
      cv::Mat inset = canvas_.FitInset(FrameToBgr(frame_));
      if (inset.empty()) ++video_.frames_undecodable;
      cache_[index][ordinal] = std::move(inset);
      ++pending_;
    }
    while (next_ < targets_.size() && (Ready(next_) || pending_ > kMaxPendingInsets)) Render(next_++);
  }

  VideoSummary Finish() {
    while (next_ < targets_.size()) Render(next_++);
    writer_->Release();
    return video_;
  }

 private:
  /// Real time: one video frame per target spacing (the median, against the odd gap).
  double DefaultFps() const {
    std::vector<int64_t> steps;
    for (size_t n = 1; n < targets_.size(); ++n) steps.push_back(targets_[n] - targets_[n - 1]);
    if (steps.empty()) return kDefaultFps;
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    const int64_t median = steps[steps.size() / 2];
    return median > 0 ? std::clamp(1e6 / static_cast<double>(median), 0.5, kMaxFps) : kDefaultFps;
  }

  bool Ready(size_t n) const {
    for (size_t i = 0; i < robots_.size(); ++i) {
      if (needed_[i][n] >= read_[i]) return false;
    }
    return true;
  }

  void Render(size_t n) {
    const int64_t utime = targets_[n];
    VideoState state;
    state.t = 1e-6 * static_cast<double>(utime - series_.start_utime);
    const controllers::Pose* leader_pose = nullptr;
    for (size_t i = 0; i < robots_.size(); ++i) {
      VideoRobotState robot;
      robot.id = robots_[i];
      if (const RobotSeries* rows = FindRobot(series_, robot.id)) {
        size_t& cursor = row_cursor_[i];
        while (cursor < rows->rows.size() && rows->rows[cursor].t <= state.t + 1e-9) {
          canvas_.ExtendTrail(robot.id, rows->rows[cursor].pose);
          ++cursor;
        }
        if (cursor > 0 && state.t - rows->rows[cursor - 1].t <= kMaxSampleAge) {
          robot.pose = rows->rows[cursor - 1].pose;
          robot.mode = rows->rows[cursor - 1].mode;
        }
      }
      state.robots.push_back(robot);
    }
    for (const VideoRobotState& robot : state.robots) {
      if (robot.id == 1 && robot.pose) leader_pose = &*robot.pose;
    }
    if (const auto* formation = formations_.At(utime); formation != nullptr && leader_pose != nullptr) {
      SetDesiredPositions(*formation, *leader_pose, &state);
    }
    for (auto& [index, samples] : objects_) {
      auto& cursor = object_cursor_[index];
      while (cursor < samples.size() && samples[cursor].utime <= utime) ++cursor;
      if (cursor == 0 || utime - samples[cursor - 1].utime > ToMicros(kMaxSampleAge)) continue;
      const auto& sample = samples[cursor - 1];
      state.objects.push_back({index, {sample.x, sample.y, sample.theta}, sample.in_contact != 0});
    }
    std::vector<cv::Mat> insets(robots_.size());
    for (size_t i = 0; i < robots_.size(); ++i) {
      const int64_t ordinal = needed_[i][n];
      const auto it = ordinal >= 0 ? cache_[i].find(ordinal) : cache_[i].end();
      if (it != cache_[i].end()) insets[i] = it->second;
      (insets[i].empty() ? video_.insets_without_frame : video_.insets_shown) += 1;
    }
    writer_->Write(canvas_.Draw(state, insets));
    ++video_.frames_written;
    Evict(n);
  }

  /// Drops the insets no later video frame needs.
  void Evict(size_t rendered) {
    for (size_t i = 0; i < robots_.size(); ++i) {
      for (auto it = cache_[i].begin(); it != cache_[i].end();) {
        const auto use = last_use_[i].find(it->first);
        if (use == last_use_[i].end() || use->second <= rendered) {
          it = cache_[i].erase(it);
          --pending_;
        } else {
          ++it;
        }
      }
    }
  }

  const RunSeries& series_;
  std::vector<int> robots_;
  std::vector<int64_t> targets_;
  VideoCanvas canvas_;
  std::unique_ptr<VideoFileWriter> writer_;
  VideoSummary video_;
  std::vector<std::vector<int64_t>> needed_;           // [robot index][target] ordinal or -1
  std::vector<std::map<int64_t, size_t>> last_use_;    // [robot index] ordinal → last target needing it
  std::vector<int64_t> read_;                          // [robot index] frames read so far
  std::vector<std::map<int64_t, cv::Mat>> cache_;      // [robot index] ordinal → inset
  size_t pending_ = 0;                                 // insets in cache_
  std::vector<size_t> row_cursor_;
  std::map<int, std::vector<omniform_msgs::object_truth_t>> objects_;
  std::map<int, size_t> object_cursor_;
  Cursor<omniform_msgs::formation_t, int64_t (*)(const omniform_msgs::formation_t&)> formations_;
  omniform_msgs::frame_t frame_;  // reused: frames are large
  size_t next_ = 0;               // next target to render
};

}  // namespace

VideoSummary WriteRunVideo(const RunLog& log, const RunSeries& series, const ReportOptions& options,
                           const VideoOptions& video) {
  if (video.every < 1) throw std::invalid_argument("video: every must be >= 1, got " + std::to_string(video.every));
  if (!(video.fps >= 0.0 && video.fps <= kMaxFps)) {
    throw std::invalid_argument("video: fps must be in (0, 240] (0: real time), got " + std::to_string(video.fps));
  }
  std::set<int64_t> ticks;
  for (const auto& truth : log.truths) ticks.insert(truth.utime);
  if (ticks.empty()) {
    for (const FrameRecord& frame : log.frames) ticks.insert(frame.utime);
  }
  if (ticks.empty()) throw std::invalid_argument(log.path + ": no truth and no frame: nothing to show in a video");
  std::vector<int64_t> targets;
  size_t k = 0;
  for (const int64_t utime : ticks) {
    if (k++ % static_cast<size_t>(video.every) == 0) targets.push_back(utime);
  }
  std::set<int> robots;
  for (const RobotSeries& robot : series.robots) robots.insert(robot.id);
  for (const FrameRecord& frame : log.frames) robots.insert(frame.robot);
  VideoPass pass(log, series, options, video, std::vector<int>(robots.begin(), robots.end()), std::move(targets));
  const LogWalkSummary walk = WalkLogEvents(log.path, [&pass](const lcm::LogEvent& event) { pass.Take(event); });
  VideoSummary summary = pass.Finish();
  summary.walk = walk;
  return summary;
}

}  // namespace omniform::report
