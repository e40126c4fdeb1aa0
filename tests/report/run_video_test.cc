// The run's video (run_video.h, video_canvas.h, frame_image.h,
// video_file_writer.h): written, every frame's JPEG whole and decoding without
// a libjpeg warning, readable back with cv::VideoCapture, one frame per chosen tick, each inset
// showing its robot's logged frame, undecodable frames shown as "no frame"
// without a crash, and a truncated log giving the video of what it holds.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <set>

#include "omniform/report/frame_image.h"
#include "omniform/report/run_video.h"
#include "omniform/report/video_canvas.h"
#include "omniform/report/video_file_writer.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using testing::LineFrames;
using testing::TempPath;

struct VideoRun {
  VideoSummary summary;
  std::string video;
};

VideoRun MakeVideo(const testing::LineRunSpec& spec, const std::string& name, VideoOptions video) {
  const std::string log_path = TempPath(name + ".lcm");
  testing::WriteLineRun(log_path, spec);
  const RunLog log = ReadRunLog(log_path);
  video.path = TempPath(name + ".avi");
  VideoRun run;
  run.summary = WriteRunVideo(log, BuildRunSeries(log, 0.1), ReportOptions{}, video);
  run.video = video.path;
  std::filesystem::remove(log_path);
  return run;
}

/// Every frame of the video file.
std::vector<cv::Mat> ReadVideo(const std::string& path) {
  cv::VideoCapture capture(path);
  EXPECT_TRUE(capture.isOpened()) << path;
  std::vector<cv::Mat> frames;
  cv::Mat frame;
  while (capture.read(frame)) frames.push_back(frame.clone());
  return frames;
}

/// BGR that OpenCV's YUYV conversion gives for a uniform colour.
cv::Vec3d BgrOfYuyv(testing::Yuv color) {
  const std::vector<uint8_t> yuyv = testing::UniformYuyv(2, 1, color);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(1, 2, CV_8UC2, const_cast<uint8_t*>(yuyv.data())), bgr, cv::COLOR_YUV2BGR_YUYV);
  const cv::Vec3b pixel = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(pixel[0]), static_cast<double>(pixel[1]), static_cast<double>(pixel[2])};
}

/// Mean colour of a 20 × 20 patch at the centre of `cell`.
cv::Vec3d CentreColour(const cv::Mat& image, const cv::Rect& cell) {
  const cv::Rect patch(cell.x + cell.width / 2 - 10, cell.y + cell.height / 2 - 10, 20, 20);
  const cv::Scalar mean = cv::mean(image(patch));
  return {mean[0], mean[1], mean[2]};
}

/// What every video frame of an MJPG .avi holds: the '##dc' chunks of its
/// RIFF tree, each a JPEG decoded with cv::imdecode while libjpeg's messages
/// (it prints its warnings, "Corrupt JPEG data: premature end of data
/// segment", to stderr) are captured.
struct AviFrames {
  int chunks = 0;          ///< video frames in the file
  int decoded = 0;         ///< of those, decoded by cv::imdecode
  int whole = 0;           ///< of those, from SOI (FF D8) to EOI (FF D9), padding aside
  int warned = 0;          ///< of those, with a libjpeg message
  std::string first_warning;
};

uint32_t Le32(const std::vector<uint8_t>& bytes, size_t at) {
  return static_cast<uint32_t>(bytes[at]) | static_cast<uint32_t>(bytes[at + 1]) << 8 |
         static_cast<uint32_t>(bytes[at + 2]) << 16 | static_cast<uint32_t>(bytes[at + 3]) << 24;
}

void VideoChunks(const std::vector<uint8_t>& bytes, size_t begin, size_t end, std::vector<std::vector<uint8_t>>* out) {
  while (begin + 8 <= end) {
    const std::string id(reinterpret_cast<const char*>(&bytes[begin]), 4);
    const size_t size = Le32(bytes, begin + 4);
    const size_t body_end = std::min(end, begin + 8 + size);
    if (id == "RIFF" || id == "LIST") {
      VideoChunks(bytes, begin + 12, body_end, out);
    } else if (id[2] == 'd' && id[3] == 'c' && size > 0) {
      out->emplace_back(bytes.begin() + static_cast<std::ptrdiff_t>(begin + 8),
                        bytes.begin() + static_cast<std::ptrdiff_t>(body_end));
    }
    begin += 8 + size + (size & 1);
  }
}

/// libjpeg's stderr during `decode`.
template <typename Decode>
std::string StderrOf(Decode decode) {
  const std::string path = TempPath("libjpeg_stderr.txt");
  std::fflush(stderr);
  const int saved = dup(STDERR_FILENO);
  const int file = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  dup2(file, STDERR_FILENO);
  decode();
  std::fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  close(file);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  return text;
}

AviFrames CheckAviFrames(const std::string& path, cv::Size size) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::vector<uint8_t>> chunks;
  VideoChunks(bytes, 0, bytes.size(), &chunks);
  AviFrames frames;
  frames.chunks = static_cast<int>(chunks.size());
  for (std::vector<uint8_t>& jpeg : chunks) {
    while (jpeg.size() > 2 && jpeg.back() == 0) jpeg.pop_back();  // a writer may pad a chunk with zeros
    const size_t n = jpeg.size();
    if (n >= 4 && jpeg[0] == 0xff && jpeg[1] == 0xd8 && jpeg[n - 2] == 0xff && jpeg[n - 1] == 0xd9) ++frames.whole;
    cv::Mat image;
    const std::string messages = StderrOf([&] { image = cv::imdecode(jpeg, cv::IMREAD_COLOR); });
    if (!image.empty() && image.size() == size) ++frames.decoded;
    if (!messages.empty()) {
      if (frames.warned++ == 0) frames.first_warning = messages;
    }
  }
  return frames;
}

/// Frames whose JPEG size varies a lot, as a video's do: noise of growing
/// amplitude, a moving disc, a frame number.
cv::Mat TestFrame(int k, cv::Size size) {
  cv::RNG random(static_cast<uint64_t>(k) + 1);
  cv::Mat noise(size, CV_8UC3);
  random.fill(noise, cv::RNG::UNIFORM, 0, 1 + 255 * (k % 7) / 6);
  cv::Mat frame(size, CV_8UC3, cv::Scalar(k % 255, 50, 200));
  frame = k % 3 == 0 ? noise : frame + noise * 0.3;
  cv::circle(frame, {k % size.width, size.height / 2}, 10, {0, 0, 255}, cv::FILLED);
  cv::putText(frame, std::to_string(k), {5, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255});
  return frame;
}

constexpr int kLongVideoFrames = 300;
const cv::Size kSmallFrame(104, 72);

void WriteTestVideo(const std::function<void(const cv::Mat&)>& write) {
  for (int k = 0; k < kLongVideoFrames; ++k) write(TestFrame(k, kSmallFrame));
}

TEST(VideoFileWriter, EveryFrameOfALongVideoDecodesWithoutAWarning) {
  const std::string path = TempPath("long.avi");
  {
    VideoFileWriter writer(path, 20.0, kSmallFrame);
    EXPECT_EQ(writer.backend(), "FFMPEG");  // this OpenCV has it (the project's Debian packages do)
    WriteTestVideo([&writer](const cv::Mat& frame) { writer.Write(frame); });
  }
  const AviFrames frames = CheckAviFrames(path, kSmallFrame);
  EXPECT_EQ(frames.chunks, kLongVideoFrames);
  EXPECT_EQ(frames.decoded, kLongVideoFrames);
  EXPECT_EQ(frames.whole, kLongVideoFrames);
  EXPECT_EQ(frames.warned, 0) << frames.first_warning;
  EXPECT_EQ(ReadVideo(path).size(), static_cast<size_t>(kLongVideoFrames));
  std::filesystem::remove(path);
}

TEST(VideoFileWriter, TheCheckSeesTheBuiltInWritersDamagedFrames) {
  // The same frames through OpenCV's built-in MJPEG writer, which formation_report
  // used before: before OpenCV 4.9 some of them come out truncated, and the
  // check above sees it, so its passing means something.
  if (CV_VERSION_MAJOR > 4 || (CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR >= 9)) {
    GTEST_SKIP() << "OpenCV " CV_VERSION "'s built-in MJPEG writer has the fix";
  }
  const std::string path = TempPath("long_builtin.avi");
  {
    cv::VideoWriter writer(path, cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 20.0, kSmallFrame);
    ASSERT_TRUE(writer.isOpened());
    WriteTestVideo([&writer](const cv::Mat& frame) { writer.write(frame); });
  }
  const AviFrames frames = CheckAviFrames(path, kSmallFrame);
  EXPECT_EQ(frames.chunks, kLongVideoFrames);
  EXPECT_GT(frames.warned, 0);
  EXPECT_THAT(frames.first_warning, ::testing::HasSubstr("premature end of data segment"));
  std::filesystem::remove(path);
}

TEST(VideoFileWriter, WithoutFfmpegTheBuiltInWriterIsUsedWithANote) {
  const VideoBackendChoice with = ChooseVideoBackend({cv::CAP_GSTREAMER, cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG});
  EXPECT_EQ(with.api, cv::CAP_FFMPEG);
  EXPECT_TRUE(with.note.empty());
  const VideoBackendChoice without = ChooseVideoBackend({cv::CAP_GSTREAMER, cv::CAP_OPENCV_MJPEG});
  EXPECT_EQ(without.api, cv::CAP_OPENCV_MJPEG);
  EXPECT_THAT(without.note, ::testing::HasSubstr("no FFmpeg video writer"));
  EXPECT_THAT(without.note, ::testing::HasSubstr("may not decode"));
  EXPECT_EQ(ChooseVideoBackend(cv::videoio_registry::getWriterBackends()).api, cv::CAP_FFMPEG);
}

TEST(FrameToBgr, DecodesYuyvBgrAndJpegAndRefusesWhatDoesNotFit) {
  omniform_msgs::frame_t frame{};
  const auto set = [&frame](std::vector<uint8_t> data) {
    frame.data = std::move(data);
    frame.size = static_cast<int32_t>(frame.data.size());
  };
  frame.width = 4;
  frame.height = 2;
  frame.format = omniform_msgs::frame_t::FORMAT_YUYV;
  set(testing::UniformYuyv(4, 2, {81, 90, 240}));
  const cv::Mat yuyv = FrameToBgr(frame);
  ASSERT_EQ(yuyv.size(), cv::Size(4, 2));
  EXPECT_EQ(yuyv.at<cv::Vec3b>(1, 3), yuyv.at<cv::Vec3b>(0, 0));
  // An empty frame decoded into a reused message keeps the last pixels in
  // `data`: `size` says it is empty.
  frame.size = 0;
  EXPECT_TRUE(FrameToBgr(frame).empty());
  std::vector<uint8_t> short_by_one = frame.data;
  short_by_one.pop_back();  // one byte short of width · height · 2
  set(short_by_one);
  EXPECT_TRUE(FrameToBgr(frame).empty());
  frame.format = omniform_msgs::frame_t::FORMAT_BGR;
  set(std::vector<uint8_t>(4 * 2 * 3, 7));
  EXPECT_EQ(FrameToBgr(frame).at<cv::Vec3b>(1, 1), cv::Vec3b(7, 7, 7));
  frame.width = 0;
  EXPECT_TRUE(FrameToBgr(frame).empty());
  frame.format = omniform_msgs::frame_t::FORMAT_JPEG;
  set(testing::SmallJpeg());
  EXPECT_EQ(FrameToBgr(frame).size(), cv::Size(32, 24));  // a JPEG's own size wins
  std::vector<uint8_t> garbage(300, 0x55);
  garbage[0] = 0xff, garbage[1] = 0xd8;
  set(garbage);
  EXPECT_TRUE(FrameToBgr(frame).empty());
  frame.format = 9;
  EXPECT_TRUE(FrameToBgr(frame).empty());
}

TEST(RunVideo, OneFramePerChosenTickOfTheCanvasSizeReadableBack) {
  testing::LineRunSpec spec;
  spec.duration = 2.0;  // 40 ticks
  spec.robots = 2;
  spec.frames = {LineFrames::kYuyv, LineFrames::kYuyv};
  VideoOptions options;
  options.every = 3;
  options.scale = 0.5;
  const VideoRun run = MakeVideo(spec, "every3", options);
  EXPECT_EQ(run.summary.frames_written, 14);  // ticks 0, 3, …, 39
  EXPECT_NEAR(run.summary.fps, 20.0 / 3, 1e-9);  // real time: one frame per 0.15 s
  EXPECT_EQ(run.summary.insets_shown, 28);
  EXPECT_EQ(run.summary.insets_without_frame, 0);
  const std::vector<cv::Mat> frames = ReadVideo(run.video);
  ASSERT_EQ(frames.size(), 14u);
  EXPECT_EQ(frames[0].size(), cv::Size(520, 360));  // (720 + 320) × 720, halved
  std::filesystem::remove(run.video);
}

TEST(RunVideo, EveryFrameOfALongRunsVideoDecodesWithoutAWarning) {
  // 15 s of ticks (300 video frames) of two robots with camera frames, on a
  // small canvas: the product's whole path, log to file.
  testing::LineRunSpec spec;
  spec.duration = 15.0;
  spec.robots = 2;
  spec.frames = {LineFrames::kYuyv, LineFrames::kYuyv};
  VideoOptions options;
  options.scale = 0.25;
  const VideoRun run = MakeVideo(spec, "long_run", options);
  EXPECT_EQ(run.summary.frames_written, 300);
  EXPECT_EQ(run.summary.backend, "FFMPEG");
  const cv::Size size(260, 180);  // (720 + 320) × 720 px, a quarter
  const AviFrames frames = CheckAviFrames(run.video, size);
  EXPECT_EQ(frames.chunks, 300);
  EXPECT_EQ(frames.decoded, 300);
  EXPECT_EQ(frames.whole, 300);
  EXPECT_EQ(frames.warned, 0) << frames.first_warning;
  EXPECT_EQ(ReadVideo(run.video).size(), 300u);
  std::filesystem::remove(run.video);
}

TEST(RunVideo, EachInsetShowsItsRobotsLoggedFrameColour) {
  testing::LineRunSpec spec;
  spec.duration = 1.0;
  spec.robots = 2;
  spec.frames = {LineFrames::kYuyv, LineFrames::kYuyv};
  const VideoRun run = MakeVideo(spec, "colours", {});
  const std::vector<cv::Mat> frames = ReadVideo(run.video);
  ASSERT_EQ(frames.size(), 20u);
  const VideoCanvas layout(ReportOptions{}, {1, 2}, cv::Rect2d(0, 0, 1, 1), 1.0);
  for (size_t robot = 0; robot < 2; ++robot) {
    const cv::Vec3d expected = BgrOfYuyv(spec.colors[robot]);
    const cv::Vec3d seen = CentreColour(frames.back(), layout.InsetRect(robot));
    // MJPG is lossy (4:2:0 chroma, quantisation): a uniform patch comes back
    // within a few levels; 20 of 255 still tells red from green.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(seen[c], expected[c], 20.0) << "robot " << robot + 1 << " channel " << c;
  }
  // And the two insets do differ (red vs green), so the check above can fail.
  EXPECT_GT(cv::norm(BgrOfYuyv(spec.colors[0]) - BgrOfYuyv(spec.colors[1])), 100.0);
  std::filesystem::remove(run.video);
}

TEST(RunVideo, UndecodableFramesShowNoFrameAndDoNotStopTheVideo) {
  testing::LineRunSpec spec;
  spec.duration = 1.0;  // 20 ticks
  spec.robots = 2;
  spec.frames = {LineFrames::kBadJpeg, LineFrames::kWrongSizeYuyv};
  const VideoRun run = MakeVideo(spec, "corrupt", {});
  EXPECT_EQ(run.summary.frames_written, 20);
  EXPECT_EQ(run.summary.frames_undecodable, 40);
  EXPECT_EQ(run.summary.insets_shown, 0);
  EXPECT_EQ(run.summary.insets_without_frame, 40);
  const std::vector<cv::Mat> frames = ReadVideo(run.video);
  ASSERT_EQ(frames.size(), 20u);
  // The "no frame" cell is grey (70, 70, 70) around its label.
  const VideoCanvas layout(ReportOptions{}, {1, 2}, cv::Rect2d(0, 0, 1, 1), 1.0);
  const cv::Rect cell = layout.InsetRect(0);
  const cv::Scalar corner = cv::mean(frames[5](cv::Rect(cell.x + 10, cell.y + cell.height - 40, 30, 30)));
  EXPECT_NEAR(corner[0], 70.0, 12.0);
  std::filesystem::remove(run.video);
}

TEST(RunVideo, ALogWithoutFramesStillGivesTheTopView) {
  testing::LineRunSpec spec;
  spec.duration = 1.0;  // 20 ticks, one robot, no R<i>.IMAGE
  const VideoRun run = MakeVideo(spec, "no_frames", {});
  EXPECT_EQ(run.summary.frames_written, 20);
  EXPECT_EQ(run.summary.insets_without_frame, 20);
  EXPECT_EQ(ReadVideo(run.video).size(), 20u);
  std::filesystem::remove(run.video);
}

TEST(RunVideo, AFrameOlderThanHalfASecondIsNotShown) {
  testing::LineRunSpec spec;
  spec.duration = 2.0;  // 40 ticks
  spec.frames = {LineFrames::kYuyv};
  spec.frames_until = 1.0;  // frames at ticks 0..19 only
  const VideoRun run = MakeVideo(spec, "stale", {});
  // Ticks 20..29 (t ≤ 1.45 s) still show the frame of t = 0.95 s (at most
  // kMaxSampleAge = 0.5 s old, exact in µs); ticks 30..39 show "no frame".
  EXPECT_EQ(run.summary.insets_shown, 30);
  EXPECT_EQ(run.summary.insets_without_frame, 10);
  std::filesystem::remove(run.video);
}

TEST(RunVideo, ATruncatedLogGivesTheVideoOfWhatItHolds) {
  const std::string log_path = TempPath("truncated_video.lcm");
  testing::LineRunSpec spec;
  spec.duration = 2.0;
  spec.robots = 2;
  spec.frames = {LineFrames::kYuyv, LineFrames::kYuyv};
  testing::WriteLineRun(log_path, spec);
  // Cut inside an event (6/10 of the ticks is an event boundary: 1000 bytes on, inside a frame).
  std::filesystem::resize_file(log_path, std::filesystem::file_size(log_path) * 6 / 10 + 1000);
  const RunLog log = ReadRunLog(log_path);
  ASSERT_FALSE(log.Complete());
  std::set<int64_t> ticks;
  for (const auto& truth : log.truths) ticks.insert(truth.utime);
  ASSERT_GT(ticks.size(), 5u);
  ASSERT_LT(ticks.size(), 40u);
  VideoOptions options;
  options.path = TempPath("truncated_video.avi");
  const VideoSummary summary = WriteRunVideo(log, BuildRunSeries(log, 0.1), ReportOptions{}, options);
  EXPECT_FALSE(summary.walk.problems.empty());
  EXPECT_EQ(summary.frames_written, static_cast<int>(ticks.size()));
  EXPECT_EQ(ReadVideo(options.path).size(), ticks.size());
  std::filesystem::remove(log_path);
  std::filesystem::remove(options.path);
}

TEST(RunVideo, BadOptionsAreRefusedNamingThem) {
  const std::string log_path = TempPath("options.lcm");
  testing::WriteLineRun(log_path);
  const RunLog log = ReadRunLog(log_path);
  const RunSeries series = BuildRunSeries(log, 0.1);
  VideoOptions options;
  options.path = TempPath("options.avi");
  options.every = 0;
  EXPECT_THROW(WriteRunVideo(log, series, {}, options), std::invalid_argument);
  options.every = 1;
  options.scale = 5.0;
  EXPECT_THROW(WriteRunVideo(log, series, {}, options), std::invalid_argument);
  options.scale = 1.0;
  options.path = "/nonexistent_dir/x.avi";
  EXPECT_THROW(WriteRunVideo(log, series, {}, options), std::runtime_error);
  std::filesystem::remove(log_path);
}

}  // namespace
}  // namespace omniform::report
