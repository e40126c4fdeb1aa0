// The live view's window (formation_view; formation_sim --view): draws the
// view of a LiveViewModel (report/live_view.h) in an OpenCV window, at most
// kMaxDrawHz, on the thread that calls Run() or on a thread of its own
// (StartThread()). The bus side is a LiveViewAgent: the drawing never holds
// up a message, a lockstep run or the bus; what it could not draw is counted
// and shown in the window's title and in Summary().
//
// The view ends when the window is closed (its close button, 'q' or ESC),
// when the run ends (SIM.CLOCK says running = false, or stops for
// `clock_stall_s` after it came), or when asked to. Without a display
// (DISPLAY, WAYLAND_DISPLAY and QT_QPA_PLATFORM unset: OpenCV's highgui would
// stop the process) the view can still draw for its snapshot (`show` false).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/config/scenario_config.h"
#include "omniform/report/live_view.h"
#include "omniform/report/live_view_agent.h"

namespace omniform::cli {

/// [Hz] the most images the view draws a second (above the control rate, 20 Hz).
inline constexpr double kMaxDrawHz = 30.0;

struct LiveViewWindowParams {
  std::string title = "omniform live view";
  std::string snapshot_path;   ///< "": none; else the last image drawn, as PNG, written by Stop()
  double scale = 1.0;          ///< of the report's canvas, (0, 4]
  bool show = true;            ///< false: no window (draws for the snapshot only)
  double clock_stall_s = 3.0;  ///< [s] of wall time without SIM.CLOCK after one came: the run ended
};

enum class LiveViewEnd { kStopped, kClosed, kRunEnded };

/// Whether a window can be opened (see the top).
bool DisplayAvailable();

class LiveViewWindow {
 public:
  /// `scene`: null until SIM.RUN_INFO brings one; `robots`: the ids to
  /// subscribe (empty: 1..kMaxLiveRobots). Throws std::invalid_argument for a
  /// bad scale, or when the snapshot file cannot be written.
  LiveViewWindow(agents::Bus& bus, agents::Clock& clock, std::shared_ptr<const report::LiveViewScene> scene,
                 std::vector<int> robots, LiveViewWindowParams params);
  ~LiveViewWindow();
  LiveViewWindow(const LiveViewWindow&) = delete;
  LiveViewWindow& operator=(const LiveViewWindow&) = delete;

  /// Starts taking messages (the agent's thread). Before or after the bus starts.
  void StartAgent();
  /// Draws on the calling thread until the view ends or `stop()` is true.
  LiveViewEnd Run(const std::function<bool()>& stop);
  /// StartAgent() and Run() on a thread of the view's own, until Stop().
  void StartThread();
  /// Ends the drawing, stops the agent, draws the final state and writes the
  /// snapshot; false when it could not be written. Idempotent.
  bool Stop();

  /// "live view: N images; updates: … drawn, … dropped (not drawn in time), … rejected".
  std::string Summary() const;
  report::LiveViewCounters counters() const { return model_.counters(); }

 private:
  void TakeMailboxDrops();

  LiveViewWindowParams params_;
  report::LiveViewModel model_;
  report::LiveViewAgent agent_;
  report::LiveViewRenderer renderer_;
  cv::Mat last_;
  uint64_t images_ = 0;
  uint64_t mailbox_drops_counted_ = 0;
  std::atomic<bool> stop_{false};
  bool stopped_ = false;
  bool snapshot_ok_ = true;
  std::thread thread_;
};

/// formation_sim --view: the view of `scenario` (its robots and scene), a
/// window when a display is there, else only the snapshot. Throws
/// std::invalid_argument without a display and without `snapshot_path`.
std::unique_ptr<LiveViewWindow> MakeScenarioLiveView(agents::Bus& bus, agents::Clock& clock,
                                                     const config::ScenarioConfig& scenario,
                                                     const std::string& snapshot_path);

}  // namespace omniform::cli
