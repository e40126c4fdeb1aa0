// formation_calibrate_colors end to end: the built binary learns a colour
// (and the floor) from PNG frames rendered by the simulator and a mask, and
// writes a config that loads; bad input exits 2 with a message naming it.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "omniform/config/scenario_config.h"
#include "omniform/vision/color_calibration.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"
#include "tools/tool_runner.h"

namespace omniform::vision {
namespace {

using omniform::testing::RunTool;
using omniform::testing::ToolResult;

const std::string kTool = std::string(OMNIFORM_BINARY_DIR) + "/formation_calibrate_colors";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Robot 1's view at the start of paper_switching (robots 2 and 3, green and
// blue, behind it) as a camera's PNG, and masks of the green collar and of
// the floor from the renderer's clean 4:4:4 image.
class CalibrateColorsTool : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = omniform::testing::MakeTempDir();
    const config::ScenarioConfig scenario = config::LoadScenarioConfig(kConfig);
    sim::SimWorld world(scenario);
    sim::OmniRenderer renderer(scenario);
    int64_t tick = 0;
    while (renderer.CorruptionOf(1, tick) != sim::Corruption::kNone) ++tick;
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, tick, &frame);
    const cv::Mat yuyv(frame.height, frame.width, CV_8UC2, frame.data.data());
    cv::Mat bgr;
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    ASSERT_TRUE(cv::imwrite(dir_ + "/frame.png", bgr));
    cv::Mat yuv;
    renderer.RenderYuv(1, world, &yuv);
    cv::Mat green(yuv.size(), CV_8UC1, cv::Scalar(0)), floor(yuv.size(), CV_8UC1, cv::Scalar(0));
    for (int r = 0; r < yuv.rows; ++r) {
      for (int c = 0; c < yuv.cols; ++c) {
        const cv::Vec3b p = yuv.at<cv::Vec3b>(r, c);
        if (p[1] == 79 && p[2] == 79) green.at<std::uint8_t>(r, c) = 255;
        if (p == cv::Vec3b(150, 124, 132) || p == cv::Vec3b(120, 130, 126) || p == cv::Vec3b(70, 128, 128)) {
          floor.at<std::uint8_t>(r, c) = 255;
        }
      }
    }
    ASSERT_GT(cv::countNonZero(green), 100);
    ASSERT_TRUE(cv::imwrite(dir_ + "/green.png", green));
    ASSERT_TRUE(cv::imwrite(dir_ + "/floor.png", floor));
    ASSERT_TRUE(cv::imwrite(dir_ + "/empty.png", cv::Mat(yuv.size(), CV_8UC1, cv::Scalar(0))));
    ASSERT_TRUE(cv::imwrite(dir_ + "/small.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(255))));
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static std::string dir_;
};
std::string CalibrateColorsTool::dir_;

TEST_F(CalibrateColorsTool, WritesTheLearnedColourIntoACopyOfTheConfig) {
  const std::string out = dir_ + "/green.yaml";
  const ToolResult result =
      RunTool({kTool, kConfig, "--color", "green", "--frames", dir_ + "/frame.png", "--mask", dir_ + "/green.png", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find("replaced 'green'"), std::string::npos) << result.stderr_text;
  const config::ScenarioConfig before = config::LoadScenarioConfig(kConfig);
  const config::ScenarioConfig after = config::LoadScenarioConfig(out);  // throws if it does not load
  ASSERT_EQ(after.colors.size(), before.colors.size());
  const config::ColorConfig& green = after.colors[1];
  EXPECT_EQ(green.name, "green");
  EXPECT_NE(green.u, before.colors[1].u) << "the entry changed";
  // The paint (U = V = 79) inside, through the PNG's BGR round trip (±2).
  EXPECT_LE(green.u[0], 77);
  EXPECT_GE(green.u[1], 81);
  EXPECT_LE(green.v[0], 77);
  EXPECT_GE(green.v[1], 81);
  EXPECT_LT(green.u[1] - green.u[0], before.colors[1].u[1] - before.colors[1].u[0]) << "narrower than the hand-set box";
  EXPECT_EQ(after.colors[0].u, before.colors[0].u) << "red untouched";
  EXPECT_EQ(after.robots.size(), before.robots.size());
  EXPECT_NE(ReadText(out).find("corruption_fraction: 0.175  # paper: 15-20 % of frames"), std::string::npos)
      << "comments kept";
  EXPECT_NE(result.stderr_text.find("% of the colour's pixels"), std::string::npos) << "the separation report";
}

// Calibrated on the renderer's own noisy frames (robot 1's view at the start
// of paper_switching, four ticks: four draws of the noise and of the ±5 %
// brightness; the green collar's pixels as the mask, its edge pairs
// included), the learned box must (1) leave what the renderer paints as it
// was, (2) hold >= 99 % of the collar's pixels in held-out frames — the
// robots driven elsewhere, other ticks' noise and brightness, the raw YUYV
// the simulator's perception reads — and (3) detect no less than the box in
// force, there and on the sample frames (the tool's own report).
TEST_F(CalibrateColorsTool, ACalibrationOnRenderedFramesKeepsThePaintAndDetectsNoWorse) {
  const config::ScenarioConfig scenario = config::LoadScenarioConfig(kConfig);
  const int green = 79;  // the paint's U and V (the default palette)
  const auto collar_mask = [&](const sim::SimWorld& world, sim::OmniRenderer& renderer, bool pure_pairs) {
    cv::Mat yuv;
    renderer.RenderYuv(1, world, &yuv);
    cv::Mat mask(yuv.size(), CV_8UC1, cv::Scalar(0));
    for (int r = 0; r < yuv.rows; ++r) {
      for (int c = 0; c < yuv.cols; ++c) {
        const cv::Vec3b p = yuv.at<cv::Vec3b>(r, c);
        if (p[1] == green && p[2] == green) mask.at<std::uint8_t>(r, c) = 255;
      }
    }
    if (pure_pairs) {  // a pair half collar, half background shows neither's chroma
      for (int r = 0; r < mask.rows; ++r) {
        for (int c = 0; c + 1 < mask.cols; c += 2) {
          if (mask.at<std::uint8_t>(r, c) != mask.at<std::uint8_t>(r, c + 1)) {
            mask.at<std::uint8_t>(r, c) = mask.at<std::uint8_t>(r, c + 1) = 0;
          }
        }
      }
    }
    return mask;
  };
  sim::OmniRenderer renderer(scenario);
  std::string frames;
  {
    sim::SimWorld world(scenario);
    int written = 0;
    for (int64_t tick = 0; written < 4; ++tick) {
      if (renderer.CorruptionOf(1, tick) != sim::Corruption::kNone) continue;
      omniform_msgs::frame_t frame;
      renderer.Render(1, world, tick, &frame);
      cv::Mat bgr;
      cv::cvtColor(cv::Mat(frame.height, frame.width, CV_8UC2, frame.data.data()), bgr, cv::COLOR_YUV2BGR_YUYV);
      const std::string path = dir_ + "/noisy_" + std::to_string(written++) + ".png";
      ASSERT_TRUE(cv::imwrite(path, bgr));
      frames += (frames.empty() ? "" : ",") + path;
    }
    ASSERT_TRUE(cv::imwrite(dir_ + "/noisy_green.png", collar_mask(world, renderer, false)));
  }
  const std::string out = dir_ + "/noisy_green.yaml";
  const ToolResult result =
      RunTool({kTool, kConfig, "--color", "green", "--frames", frames, "--mask", dir_ + "/noisy_green.png", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  const config::ScenarioConfig after = config::LoadScenarioConfig(out);
  // (1) What the renderer paints: every colour's yuv, and who wears what.
  ASSERT_EQ(after.colors.size(), scenario.colors.size());
  for (std::size_t i = 0; i < scenario.colors.size(); ++i) {
    EXPECT_EQ(after.colors[i].yuv, scenario.colors[i].yuv) << scenario.colors[i].name << ": the paint changed";
  }
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) EXPECT_EQ(after.robots[i].color, scenario.robots[i].color);
  const config::ColorConfig& learned = after.colors[1];
  ASSERT_EQ(learned.name, "green");
  // (2) and (3) on held-out frames: the robots driven for 2 s.
  sim::SimWorld world(scenario);
  world.SetCommand(1, {0.3, 0.3});
  world.SetCommand(2, {0.3, -0.2});
  world.SetCommand(3, {0.2, 0.1});
  vision::ColorCalibrator held_out;
  int frames_judged = 0;
  for (int64_t tick = 100; frames_judged < 6; ++tick) {
    world.Step(0.05);
    if (tick % 7 != 0 || renderer.CorruptionOf(1, tick) != sim::Corruption::kNone) continue;
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, tick, &frame);
    const cv::Mat mask = collar_mask(world, renderer, true);
    held_out.AddSample({frame.data.data(), frame.data.size(), frame.width, frame.height, vision::PixelFormat::kYuyv},
                       std::vector<std::uint8_t>(mask.datastart, mask.dataend));
    ++frames_judged;
  }
  const vision::CalibrationQuality before_q = held_out.Evaluate(scenario.colors[1]);
  const vision::CalibrationQuality after_q = held_out.Evaluate(learned);
  ASSERT_GT(after_q.mask_pixels, 300);
  std::printf("[ figures  ] green learned %s y [%d, %d] u [%d, %d] v [%d, %d]; held-out collar pixels inside: %.2f %% "
              "(the box in force: %.2f %%), false positives %.4f %% (%.4f %%)\n",
              "from 4 noisy frames:", learned.y[0], learned.y[1], learned.u[0], learned.u[1], learned.v[0],
              learned.v[1], 100 * after_q.DetectedFraction(), 100 * before_q.DetectedFraction(),
              100 * after_q.FalsePositiveFraction(), 100 * before_q.FalsePositiveFraction());
  EXPECT_GE(after_q.DetectedFraction(), 0.99);
  EXPECT_GE(after_q.DetectedFraction(), before_q.DetectedFraction() - 0.005);
  EXPECT_LE(after_q.FalsePositiveFraction(), 0.001);
  // The tool's report on the sample frames: robot 2 found in as many of them.
  const std::string report = "robot 2 (wearing green) detected in ";
  const std::size_t at = result.stderr_text.find(report);
  ASSERT_NE(at, std::string::npos) << result.stderr_text;
  int before_frames = -1, sample_frames = -1, after_frames = -1;
  ASSERT_EQ(std::sscanf(result.stderr_text.c_str() + at + report.size(), "%d of %d sample frames before, %d after",
                        &before_frames, &sample_frames, &after_frames),
            3)
      << result.stderr_text;
  EXPECT_EQ(sample_frames, 4);
  EXPECT_GE(after_frames, before_frames);
  EXPECT_NE(result.stderr_text.find("% of the colour's pixels before (the box in force"), std::string::npos);
  // The preview: the frame, the collar's pixels highlighted, the mask outlined.
  const cv::Mat preview = cv::imread(dir_ + "/noisy_green_preview.png", cv::IMREAD_COLOR);
  const cv::Mat first = cv::imread(dir_ + "/noisy_0.png", cv::IMREAD_COLOR);
  ASSERT_FALSE(preview.empty()) << result.stderr_text;
  ASSERT_EQ(preview.size(), first.size());
  const cv::Mat pure = collar_mask(sim::SimWorld(scenario), renderer, true);
  int collar = 0, highlighted = 0, outline = 0;
  for (int r = 0; r < preview.rows; ++r) {
    for (int c = 0; c < preview.cols; ++c) {
      const cv::Vec3b p = preview.at<cv::Vec3b>(r, c);
      outline += p == cv::Vec3b(0, 255, 255);
      if (pure.at<std::uint8_t>(r, c) == 0) continue;
      ++collar;
      highlighted += p != first.at<cv::Vec3b>(r, c);
    }
  }
  EXPECT_GT(outline, 20) << "the mask outlined";
  EXPECT_GE(highlighted, collar * 95 / 100) << "the collar's pixels highlighted";
}

TEST_F(CalibrateColorsTool, LearnsTheFloor) {
  const std::string out = dir_ + "/floor.yaml";
  const ToolResult result =
      RunTool({kTool, kConfig, "--floor", "--frames", dir_ + "/frame.png", "--mask", dir_ + "/floor.png", "--out", out});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  const config::ScenarioConfig after = config::LoadScenarioConfig(out);
  ASSERT_EQ(after.vision.floor_colors.size(), 1u);
  const config::ColorConfig& floor = after.vision.floor_colors[0];
  EXPECT_EQ(floor.name, "floor");
  EXPECT_NE(floor.y, config::DefaultFloorColors()[0].y) << "learned, not the default";
  // The tiles' and grout's Y (70..150 at this frame's gain) and chroma 124..132 inside.
  EXPECT_LE(floor.y[0], 66);
  EXPECT_GE(floor.y[1], 155);
  EXPECT_LE(floor.u[0], 124);
  EXPECT_GE(floor.u[1], 130);
}

TEST_F(CalibrateColorsTool, RegionAndPrintOnADrawnFrame) {
  cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::rectangle(bgr, cv::Rect(40, 30, 60, 40), cv::Scalar(200, 40, 180), cv::FILLED);  // a violet patch
  ASSERT_TRUE(cv::imwrite(dir_ + "/drawn.png", bgr));
  // The whole patch: all of it inside the box, nothing else.
  ToolResult result = RunTool({kTool, kConfig, "--color", "violet", "--add", "--frames", dir_ + "/drawn.png",
                               "--region", "40,30,60,40", "--print"});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_NE(result.stderr_text.find("100.00 % of the colour's pixels, 0.000 % of the others"), std::string::npos)
      << result.stderr_text;
  // A region inside the patch: the rest of the patch, (60 x 40 − 52 x 32) of
  // the 160 x 120 − 52 x 32 other pixels = 4.197 %, is reported as false positives.
  result = RunTool({kTool, kConfig, "--color", "violet", "--add", "--frames", dir_ + "/drawn.png", "--region",
                    "44,34,52,32", "--out", dir_ + "/violet.yaml"});
  EXPECT_NE(result.stderr_text.find("4.197 % of the others (false positives, 736 px)"), std::string::npos)
      << result.stderr_text;
  EXPECT_NE(result.stderr_text.find("warning: 4.197 % of the other pixels fall in the box"), std::string::npos);
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_EQ(config::LoadScenarioConfig(dir_ + "/violet.yaml").colors.size(), 4u);
}

TEST_F(CalibrateColorsTool, RefusesABoxThatOverlapsAnotherColour) {
  // Red learned from the green collar's pixels would be told from green by nothing.
  const std::string out = dir_ + "/overlap.yaml";
  const ToolResult result =
      RunTool({kTool, kConfig, "--color", "red", "--frames", dir_ + "/frame.png", "--mask", dir_ + "/green.png", "--out", out});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_NE(result.stderr_text.find("overlaps green"), std::string::npos) << result.stderr_text;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_EQ(RunTool({kTool, kConfig, "--color", "red", "--frames", dir_ + "/frame.png", "--mask", dir_ + "/green.png",
                     "--out", out, "--allow-overlap"})
                .exit_code,
            0);
}

TEST_F(CalibrateColorsTool, BadInputExitsTwoWithAMessage) {
  const std::string frame = dir_ + "/frame.png", out = dir_ + "/bad.yaml";
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{kTool, kConfig, "--color", "green", "--frames", dir_ + "/missing.png", "--mask", dir_ + "/green.png", "--out", out},
       "cannot read an image from " + dir_ + "/missing.png"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--mask", dir_ + "/empty.png", "--out", out},
       "empty.png selects no pixel"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--mask", dir_ + "/small.png", "--out", out},
       "small.png is 320 x 240 px, its frame"},
      {{kTool, kConfig, "--color", "purple", "--frames", frame, "--mask", dir_ + "/green.png", "--out", out},
       "has no colour 'purple' (colors: red|green|blue); --add appends it"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--region", "600,400,50,50", "--out", out},
       "--region 600,400,50,50 is not inside the 640 x 480 frame"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--region", "1,2,3", "--out", out}, "expected X,Y,W,H"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--out", out}, "exactly one of --mask, --region"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--mask", dir_ + "/green.png"}, "--out FILE or --print"},
      {{kTool, dir_ + "/no_such.yaml", "--color", "green", "--frames", frame, "--mask", dir_ + "/green.png", "--print"},
       "no_such.yaml"},
      {{kTool, kConfig, "--frames", frame, "--mask", dir_ + "/green.png", "--print"}, "--color NAME (or --floor)"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--mask", dir_ + "/green.png", "--print",
        "--chroma-percentile", "60"},
       "chroma_percentile must be in [0, 50)"},
      {{kTool, kConfig, "--color", "green", "--frames", frame, "--interactive", "--print"}, "--interactive needs a display"},
  };
  for (const Case& c : cases) {
    // --interactive must never open a window in a test: no display here.
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    const ToolResult result = RunTool(c.args);
    EXPECT_EQ(result.exit_code, 2) << c.message << "\n" << result.stderr_text;
    EXPECT_NE(result.stderr_text.find(c.message), std::string::npos) << "expected: " << c.message << "\ngot: " << result.stderr_text;
  }
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace omniform::vision
