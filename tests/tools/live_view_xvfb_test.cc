// The live view in a real X window (formation_sim --view, formation_view),
// on an X server the test starts itself (Xvfb, Debian's `xvfb`): the window is
// there while the run goes, and the image it drew (--view-snapshot) shows
// the robots in their colours and their cameras. Without Xvfb every test here
// skips (GTEST_SKIP with kNoXvfb, ctest's SKIP_REGULAR_EXPRESSION).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "tools/network_namespace.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kBin = std::string(OMNIFORM_BINARY_DIR);
const std::string kSim = kBin + "/formation_sim";
const std::string kView = kBin + "/formation_view";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml";

// tests/tools/CMakeLists.txt gives these to ctest as SKIP_REGULAR_EXPRESSION.
const char* kNoXvfb = "live_view_xvfb_test: Xvfb is not installed";
// Under ThreadSanitizer the window's own stack (OpenCV's highgui on Qt, Mesa's
// GLX, Xlib), which is not instrumented, reports its internal locking; the
// view's threads and state are checked by live_view_test, which runs there.
const char* kNotUnderTsan = "live_view_xvfb_test: the window's Qt/GLX/X11 stack is not run under ThreadSanitizer";
#if defined(__SANITIZE_THREAD__)
constexpr bool kThreadSanitizer = true;
#else
constexpr bool kThreadSanitizer = false;
#endif
const char* kNoNetworkNamespace = "live_view_xvfb_test: unshare -n is not permitted here";

bool OnPath(const std::string& program) {
  return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

bool Exists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0;
}

/// An X server of the test's own, on the first free display from :90.
class XvfbServer {
 public:
  XvfbServer() {
    for (int n = 90; n < 190; ++n) {
      if (Exists("/tmp/.X11-unix/X" + std::to_string(n)) || Exists("/tmp/.X" + std::to_string(n) + "-lock")) continue;
      display_ = ":" + std::to_string(n);
      const std::vector<std::string> args = {"Xvfb", display_, "-screen", "0", "1280x1024x24", "-nolisten", "tcp"};
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
      const int spawned = posix_spawnp(&pid_, "Xvfb", &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (spawned != 0) return;
      // Up when its socket is there (at most 10 s), else the display was taken: next one.
      for (int k = 0; k < 200 && !Exists("/tmp/.X11-unix/X" + std::to_string(n)); ++k) {
        if (waitpid(pid_, nullptr, WNOHANG) == pid_) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (Exists("/tmp/.X11-unix/X" + std::to_string(n)) && waitpid(pid_, nullptr, WNOHANG) == 0) {
        ok_ = true;
        return;
      }
      Kill();
    }
  }
  ~XvfbServer() { Kill(); }
  bool ok() const { return ok_; }
  const std::string& display() const { return display_; }

 private:
  void Kill() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = 0;
    ok_ = false;
  }
  pid_t pid_ = 0;
  bool ok_ = false;
  std::string display_;
};

/// Polls `xwininfo -root -tree` on `display` for a window named like `title`
/// while the test runs something else; false when xwininfo is not installed.
class WindowWatcher {
 public:
  WindowWatcher(const std::string& display, const std::string& title) {
    if (!OnPath("xwininfo")) return;
    available_ = true;
    thread_ = std::thread([this, display, title] {
      const std::string command = "DISPLAY=" + display + " xwininfo -root -tree 2>/dev/null | grep -q '\"" + title + "'";
      while (!stop_.load() && !seen_.load()) {
        if (std::system(command.c_str()) == 0) seen_.store(true);
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  ~WindowWatcher() { Stop(); }
  void Stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  bool available() const { return available_; }
  bool seen() const { return seen_.load(); }

 private:
  bool available_ = false;
  std::atomic<bool> stop_{false}, seen_{false};
  std::thread thread_;
};

/// Pixels of `image` within `rect` near `bgr`.
int CountNear(const cv::Mat& image, const cv::Rect& rect, const cv::Vec3b& bgr, int tolerance = 30) {
  int count = 0;
  for (int v = rect.y; v < rect.y + rect.height; ++v) {
    for (int u = rect.x; u < rect.x + rect.width; ++u) {
      const cv::Vec3b p = image.at<cv::Vec3b>(v, u);
      bool near = true;
      for (int c = 0; c < 3; ++c) near = near && std::abs(int(p[c]) - int(bgr[c])) <= tolerance;
      count += near;
    }
  }
  return count;
}

// The report's palette (report/plot_canvas.cc PaletteColor): R1, R2.
const cv::Vec3b kR1(180, 119, 31), kR2(14, 127, 255);

/// The snapshot shows both robots in the top view (1040 × 720 at scale 1:
/// 720 × 720 top view, 320 px inset column) and a camera picture in each inset.
void ExpectRobotsDrawn(const std::string& snapshot) {
  const cv::Mat image = cv::imread(snapshot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << snapshot;
  ASSERT_EQ(cv::Size(1040, 720), image.size());
  const cv::Rect top(0, 0, 720, 720);
  EXPECT_GT(CountNear(image, top, kR1), 400) << "R1's colour in the top view";
  EXPECT_GT(CountNear(image, top, kR2), 400) << "R2's colour in the top view";
  for (int cell = 0; cell < 2; ++cell) {
    const cv::Rect inset(720, cell * 240, 320, 240);
    const int grey = CountNear(image, inset, cv::Vec3b(70, 70, 70), 3);
    const int black = CountNear(image, inset, cv::Vec3b(0, 0, 0), 3);
    EXPECT_LT(grey + black, inset.area() / 2) << "inset " << cell << " shows no camera picture";
  }
}

/// "live view: N images; updates: R received, D drawn, P dropped" of the stderr.
struct ViewSummary {
  int images = -1, received = -1, drawn = -1, dropped = -1;
};
ViewSummary ParseSummary(const std::string& text) {
  ViewSummary summary;
  std::smatch match;
  const std::regex pattern("live view: ([0-9]+) images; updates: ([0-9]+) received, ([0-9]+) drawn, ([0-9]+) dropped");
  if (std::regex_search(text, match, pattern)) {
    summary = {std::stoi(match[1]), std::stoi(match[2]), std::stoi(match[3]), std::stoi(match[4])};
  }
  return summary;
}

TEST(LiveViewXvfb, SimViewShowsTheRobotsLiveInAWindow) {
  if (kThreadSanitizer) GTEST_SKIP() << kNotUnderTsan;
  if (!OnPath("Xvfb")) GTEST_SKIP() << kNoXvfb;
  XvfbServer server;
  ASSERT_TRUE(server.ok()) << "Xvfb did not start on any display :90 … :189";
  setenv("DISPLAY", server.display().c_str(), 1);
  const std::string dir = MakeTempDir();
  const std::string snapshot = dir + "/view.png";
  // Real time, so that the window is up for the run's 3 s of wall time.
  WindowWatcher watcher(server.display(), "omniform live view");
  const ToolResult result =
      RunTool({kSim, kConfig, "--inproc", "--view", "--view-snapshot", snapshot, "--duration", "3", "--realtime"}, -1,
              0, 120);
  watcher.Stop();
  unsetenv("DISPLAY");
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = 3.00 s"));
  if (watcher.available()) {
    EXPECT_TRUE(watcher.seen()) << "no 'omniform live view' window on " << server.display();
  }
  const ViewSummary summary = ParseSummary(result.stderr_text);
  // 60 control ticks: the view drew at least a third of them, and every
  // update it took was drawn or counted as dropped.
  EXPECT_GE(summary.images, 20) << result.stderr_text;
  EXPECT_GT(summary.drawn, 0);
  EXPECT_EQ(summary.received, summary.drawn + summary.dropped) << result.stderr_text;
  ExpectRobotsDrawn(snapshot);
  std::remove(snapshot.c_str());
  rmdir(dir.c_str());
}

TEST(LiveViewXvfb, LockstepRunDoesNotWaitForTheView) {
  if (kThreadSanitizer) GTEST_SKIP() << kNotUnderTsan;
  if (!OnPath("Xvfb")) GTEST_SKIP() << kNoXvfb;
  XvfbServer server;
  ASSERT_TRUE(server.ok());
  setenv("DISPLAY", server.display().c_str(), 1);
  const std::string dir = MakeTempDir();
  const std::string snapshot = dir + "/view.png";
  // 10 s simulated in lockstep: faster than real time, so the view (at most
  // 30 images a second) must drop updates rather than hold the run up.
  const ToolResult result =
      RunTool({kSim, kConfig, "--inproc", "--view", "--view-snapshot", snapshot, "--duration", "10"}, -1, 0, 300);
  unsetenv("DISPLAY");
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  std::smatch factor;
  ASSERT_TRUE(std::regex_search(result.stderr_text, factor, std::regex("stopped \\(finished\\)[^\\n]*real-time factor ([0-9.]+)")))
      << result.stderr_text;
  EXPECT_GT(std::stod(factor[1]), 1.0) << "the lockstep run went slower than real time";
  const ViewSummary summary = ParseSummary(result.stderr_text);
  EXPECT_GT(summary.dropped, 0) << result.stderr_text;
  EXPECT_EQ(summary.received, summary.drawn + summary.dropped);
  ExpectRobotsDrawn(snapshot);  // the final state, drawn at the end
  std::remove(snapshot.c_str());
  rmdir(dir.c_str());
}

TEST(LiveViewXvfb, FormationViewSeesADistributedRun) {
  if (kThreadSanitizer) GTEST_SKIP() << kNotUnderTsan;
  if (!OnPath("Xvfb")) GTEST_SKIP() << kNoXvfb;
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << kNoNetworkNamespace;
  XvfbServer server;
  ASSERT_TRUE(server.ok());
  const std::string dir = MakeTempDir();
  const std::string snapshot = dir + "/view.png";
  // In a private network namespace: the simulator with its nodes on udpm://,
  // and formation_view on the same URL, started first (it waits for the run,
  // and gets SIM.RUN_INFO's config); it ends when the run does. X reaches the
  // namespace through the server's socket file.
  const std::string script = "export DISPLAY=" + server.display() + "; " + kView + " --lcm-url '" + kNamespaceUrl +
                             "' --view-snapshot " + snapshot + " 2>" + dir + "/view.txt & view=$!; sleep 1; " + kSim +
                             " " + kConfig + " --inproc --lcm-url '" + kNamespaceUrl +
                             "' --duration 3 --realtime --quiet; sim=$?; wait $view; view_status=$?; cat " + dir +
                             "/view.txt >&2; [ $sim -eq 0 ] && exit $view_status; exit 100";
  const ToolResult result = RunInNetworkNamespace(script, 120);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("formation_view: the run ended"));
  const ViewSummary summary = ParseSummary(result.stderr_text);
  EXPECT_GE(summary.images, 20) << result.stderr_text;
  ExpectRobotsDrawn(snapshot);
  std::remove(snapshot.c_str());
  std::remove((dir + "/view.txt").c_str());
  rmdir(dir.c_str());
}

}  // namespace
}  // namespace omniform::testing
