// LiveViewWindow (live_view_window.h).
#include "cli/live_view_window.h"

#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace omniform::cli {

namespace {

bool Set(const char* variable) {
  const char* value = std::getenv(variable);
  return value != nullptr && value[0] != '\0';
}

/// The window's state, guarded: a backend without the property throws.
bool WindowVisible(const std::string& title) {
  try {
    return cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) >= 1.0;
  } catch (const cv::Exception&) {
    return true;  // cannot tell: keep drawing; 'q', ESC and the run's end still end the view
  }
}

}  // namespace

bool DisplayAvailable() { return Set("DISPLAY") || Set("WAYLAND_DISPLAY") || Set("QT_QPA_PLATFORM"); }

LiveViewWindow::LiveViewWindow(agents::Bus& bus, agents::Clock& clock,
                               std::shared_ptr<const report::LiveViewScene> scene, std::vector<int> robots,
                               LiveViewWindowParams params)
    : params_(std::move(params)), model_(std::move(scene)), agent_(bus, clock, model_, std::move(robots)),
      renderer_(params_.scale) {
  // Fail now, not after the run, when the snapshot cannot be written.
  if (!params_.snapshot_path.empty() && !std::ofstream(params_.snapshot_path)) {
    throw std::invalid_argument("--view-snapshot " + params_.snapshot_path + ": cannot be written");
  }
}

LiveViewWindow::~LiveViewWindow() { Stop(); }

void LiveViewWindow::StartAgent() {
  if (!agent_.running()) agent_.Start();
}

void LiveViewWindow::TakeMailboxDrops() {
  const uint64_t drops = agent_.MailboxDrops();
  if (drops > mailbox_drops_counted_) model_.CountDropped(drops - mailbox_drops_counted_);
  mailbox_drops_counted_ = std::max(mailbox_drops_counted_, drops);
}

LiveViewEnd LiveViewWindow::Run(const std::function<bool()>& stop) {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / kMaxDrawHz));
  if (params_.show) cv::namedWindow(params_.title, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  uint64_t clocks = 0;
  auto clock_changed = Clock::now(), titled = Clock::now() - std::chrono::seconds(1);
  LiveViewEnd end = LiveViewEnd::kStopped;
  for (;;) {
    const auto due = Clock::now() + period;
    if (stop_.load() || (stop && stop())) break;
    TakeMailboxDrops();
    const report::LiveViewSnapshot snapshot = model_.Take();
    const bool drawn = snapshot.news || last_.empty();
    if (drawn) {
      last_ = renderer_.Draw(snapshot);
      ++images_;
    }
    if (params_.show) {
      if (drawn) cv::imshow(params_.title, last_);
      if (Clock::now() - titled >= std::chrono::seconds(1)) {
        char title[160];
        std::snprintf(title, sizeof(title), "%s - t %.1f s - drawn %llu, dropped %llu updates", params_.title.c_str(),
                      snapshot.t, static_cast<unsigned long long>(snapshot.counters.drawn),
                      static_cast<unsigned long long>(snapshot.counters.dropped));
        cv::setWindowTitle(params_.title, title);
        titled = Clock::now();
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(due - Clock::now()).count();
      const int key = cv::waitKey(static_cast<int>(std::max<int64_t>(1, left)));
      if (key == 'q' || key == 'Q' || key == 27 || !WindowVisible(params_.title)) {
        end = LiveViewEnd::kClosed;
        break;
      }
    } else {
      std::this_thread::sleep_until(due);
    }
    if (model_.Ended()) {
      end = LiveViewEnd::kRunEnded;
      break;
    }
    // docs/DESIGN.md "Time": the simulator publishes SIM.CLOCK every tick;
    // silence after it came means the run is over (or its process died).
    const uint64_t now_clocks = model_.clocks();
    if (now_clocks != clocks) {
      clocks = now_clocks;
      clock_changed = Clock::now();
    } else if (clocks > 0 &&
               std::chrono::duration<double>(Clock::now() - clock_changed).count() > params_.clock_stall_s) {
      end = LiveViewEnd::kRunEnded;
      break;
    }
  }
  if (params_.show) {
    cv::destroyWindow(params_.title);
    cv::waitKey(1);
  }
  return end;
}

void LiveViewWindow::StartThread() {
  StartAgent();
  if (thread_.joinable()) return;
  thread_ = std::thread([this] { Run(nullptr); });
}

bool LiveViewWindow::Stop() {
  if (stopped_) return snapshot_ok_;
  stopped_ = true;
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  TakeMailboxDrops();  // before the agent unsubscribes
  agent_.Stop();
  const report::LiveViewSnapshot snapshot = model_.Take();
  if (snapshot.news || last_.empty()) {
    last_ = renderer_.Draw(snapshot);
    ++images_;
  }
  if (!params_.snapshot_path.empty()) {
    try {
      snapshot_ok_ = cv::imwrite(params_.snapshot_path, last_);
    } catch (const cv::Exception&) {
      snapshot_ok_ = false;
    }
  }
  return snapshot_ok_;
}

std::string LiveViewWindow::Summary() const {
  const report::LiveViewCounters counters = model_.counters();
  char text[256];
  std::snprintf(text, sizeof(text),
                "live view: %llu images; updates: %llu received, %llu drawn, %llu dropped (not drawn in time), "
                "%llu messages rejected",
                static_cast<unsigned long long>(images_), static_cast<unsigned long long>(counters.received),
                static_cast<unsigned long long>(counters.drawn), static_cast<unsigned long long>(counters.dropped),
                static_cast<unsigned long long>(counters.rejected));
  return text;
}

std::unique_ptr<LiveViewWindow> MakeScenarioLiveView(agents::Bus& bus, agents::Clock& clock,
                                                     const config::ScenarioConfig& scenario,
                                                     const std::string& snapshot_path) {
  LiveViewWindowParams params;
  params.snapshot_path = snapshot_path;
  params.show = DisplayAvailable();
  if (!params.show && snapshot_path.empty()) {
    throw std::invalid_argument("--view: no display (DISPLAY is not set); give --view-snapshot FILE.png to draw without one");
  }
  auto scene = std::make_shared<const report::LiveViewScene>(report::LiveViewSceneFromConfig(scenario));
  return std::make_unique<LiveViewWindow>(bus, clock, scene, scene->robots, params);
}

}  // namespace omniform::cli
