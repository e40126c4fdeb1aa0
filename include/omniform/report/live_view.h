#pragma once
// The live view's core (formation_view, formation_sim --view; docs/DESIGN.md
// "Command-line tools"): the newest state of each robot, kept while a run
// goes, and the drawing of one view image from it with the report's video
// canvas (video_canvas.h: the top view, each robot's mode, each camera inset),
// so that the live view and formation_report --video look the same.
//
// LiveViewModel is the only shared state, and it is thread-safe: the bus side
// (LiveViewAgent, live_view_agent.h) hands it each message in O(1) under a
// short lock (a frame as a shared pointer, never decoded there); the drawing
// side takes a snapshot whenever it is ready to draw. Only the newest state of
// each robot is kept: an update overwritten before any snapshot took it is
// *dropped* and counted, one a snapshot took is *drawn*. So the bus never
// waits for the drawing, and the counters say how much of the run was shown.
//
// Poses: the simulator's truth (R<i>.POSE_TRUTH, world frame) where it is
// published; for a robot without truth, TEAM.POSE (§V-B: the team localized
// in R1's frame, R1 at the origin heading along x). Units: metres, radians;
// µs only in `utime`.
//
// Bad input has a defined fallback, never an exception: a message whose
// `robot` is not its channel's, an unknown robot (not in the scene, or outside
// 1..kMaxLiveRobots without one), a non-finite pose, or a SIM.RUN_INFO whose
// config does not load is *rejected* (counted, not kept); a frame that does
// not decode shows "no frame" (frame_image.h).
#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/messages/messages.h"
#include "omniform/report/run_metrics.h"
#include "omniform/report/video_canvas.h"

namespace omniform::report {

/// Robot ids a view accepts without a scene: 1..kMaxLiveRobots.
inline constexpr int kMaxLiveRobots = 16;

/// What the view knows of the run from its config (--config, SIM.RUN_INFO's
/// config_text, or formation_sim's own scenario): the report's scene and the
/// robots in inset order.
struct LiveViewScene {
  std::string name;
  ReportOptions options;
  std::vector<int> robots;                   ///< ids, ascending
  std::vector<controllers::Pose> starts;     ///< the robots' start poses (world frame)
};

/// The scene of `scenario`. Throws std::invalid_argument as ReportOptionsFromConfig.
LiveViewScene LiveViewSceneFromConfig(const config::ScenarioConfig& scenario);

enum class PoseSource { kNone, kTruth, kTeamPose };

struct LiveRobot {
  int id = 0;
  std::optional<controllers::Pose> pose;
  PoseSource pose_source = PoseSource::kNone;
  int64_t pose_utime = 0;
  std::string mode;  ///< "" before the first R<i>.MODE
  std::shared_ptr<const omniform_msgs::frame_t> frame;  ///< the newest R<i>.IMAGE, or null
};

struct LiveViewCounters {
  /// Pose, mode and frame updates that came to the view, CountDropped()'s
  /// included; once a snapshot is taken after the last, received = drawn + dropped.
  uint64_t received = 0;
  uint64_t drawn = 0;     ///< updates a snapshot took
  uint64_t dropped = 0;   ///< updates overwritten before a snapshot took them, plus CountDropped()'s
  uint64_t rejected = 0;  ///< messages refused (see the top)
};

/// One state to draw.
struct LiveViewSnapshot {
  std::shared_ptr<const LiveViewScene> scene;  ///< null: none known yet
  uint64_t scene_version = 0;                  ///< changes whenever `scene` does
  double t = 0.0;                              ///< [s] the newest run time seen (SIM.CLOCK, else any utime)
  std::vector<LiveRobot> robots;               ///< by id, ascending: the scene's, or those seen
  std::shared_ptr<const omniform_msgs::formation_t> formation;  ///< the newest TEAM.FORMATION, or null
  bool news = false;                           ///< something changed since the previous snapshot
  LiveViewCounters counters;                   ///< after this snapshot
};

class LiveViewModel {
 public:
  /// `scene`: null until one is set or comes with SIM.RUN_INFO.
  explicit LiveViewModel(std::shared_ptr<const LiveViewScene> scene = nullptr);

  /// `channel_robot`: the i of the R<i>.* channel the message came on.
  void TakeTruth(const omniform_msgs::pose_truth_t& truth, int channel_robot);
  void TakeMode(const omniform_msgs::mode_t& mode, int channel_robot);
  void TakeFrame(std::shared_ptr<const omniform_msgs::frame_t> frame, int channel_robot);
  /// Poses of robots that have no truth; the others' are ignored.
  void TakeTeamPose(const omniform_msgs::team_pose_t& team);
  /// The formation in force (TEAM.FORMATION): the followers' desired places.
  void TakeFormation(const omniform_msgs::formation_t& formation);
  /// `running` false ends the run (Ended()).
  void TakeClock(const omniform_msgs::sim_clock_t& clock);
  /// The first one sets the scene from its config_text unless the model has
  /// one already (a --config given by the user wins); a config that does not
  /// load is rejected.
  void TakeRunInfo(const omniform_msgs::run_info_t& info);
  void SetScene(std::shared_ptr<const LiveViewScene> scene);
  /// Updates lost before they reached the model (the bus's bounded mailboxes).
  void CountDropped(uint64_t count);

  /// The newest state; what it holds counts as drawn.
  LiveViewSnapshot Take();
  LiveViewCounters counters() const;
  /// SIM.CLOCK said the run ended (running = false).
  bool Ended() const;
  /// Wall-clock-free: the number of SIM.CLOCK messages so far (the caller
  /// tells a stalled clock by this not changing).
  uint64_t clocks() const;

 private:
  struct Slot {
    LiveRobot robot;
    bool fresh_pose = false, fresh_mode = false, fresh_frame = false;
    bool has_truth = false;
  };
  bool Accept(int robot, int channel_robot);  // requires mutex_
  Slot& SlotOf(int robot);                    // requires mutex_
  void Refresh(bool* fresh);                  // requires mutex_
  void See(int64_t utime);                    // requires mutex_

  mutable std::mutex mutex_;
  std::shared_ptr<const LiveViewScene> scene_;
  uint64_t scene_version_ = 0;
  bool run_info_seen_ = false;
  std::map<int, Slot> slots_;
  std::shared_ptr<const omniform_msgs::formation_t> formation_;
  LiveViewCounters counters_;
  bool news_ = false;
  int64_t newest_utime_ = 0;
  bool clock_seen_ = false;
  bool ended_ = false;
  uint64_t clocks_ = 0;
};

/// Draws snapshots (not thread-safe: one drawing thread). The canvas is
/// VideoCanvas at `scale`, built for the snapshot's scene and robots and built
/// again (trails restart) when they change or, without a scene, when a robot
/// leaves the region shown.
class LiveViewRenderer {
 public:
  explicit LiveViewRenderer(double scale = 1.0);

  /// The view image (CV_8UC3 BGR): the canvas's frame, and a line saying
  /// where the poses come from when a robot's are TEAM.POSE's; without any
  /// robot, a grey image "waiting for the run" of the canvas's size.
  cv::Mat Draw(const LiveViewSnapshot& snapshot);
  /// The canvas of the last Draw with robots, or null.
  const VideoCanvas* canvas() const { return canvas_ ? &*canvas_ : nullptr; }

 private:
  void Rebuild(const LiveViewSnapshot& snapshot, const std::vector<int>& robots);

  double scale_;
  std::optional<VideoCanvas> canvas_;
  std::vector<int> robots_;
  cv::Rect2d world_;
  uint64_t scene_version_ = 0;
  std::map<int, std::shared_ptr<const omniform_msgs::frame_t>> inset_of_;  // the frame each cached inset is of
  std::map<int, cv::Mat> insets_;
};

}  // namespace omniform::report
