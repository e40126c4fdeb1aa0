// Colour segmentation + blobs for 8 colours on 640 x 480 YUYV frames (3–8
// collars on a textured floor, plus colour speckle), ours against the OpenCV
// pipeline a user would write:
//   YUYV -> YUV 4:4:4 (cv::mixChannels: OpenCV has no YUYV -> YUV cvtColor
//   code; this gives both pixels of a pair the pair's U and V, as ours does),
//   cv::inRange per colour, cv::connectedComponentsWithStats per colour
//   (8-connectivity, CV_32S).
// Both run on one core (cv::setNumThreads(1)) on the same frames, and every
// blob (area, box, centroid) of the peer must equal ours, or the benchmark
// fails. Reading the frame once from memory is timed too, as the floor.
//
// And the whole per-frame perception on a frame the simulator renders (3
// teammates, 2 obstacles, noise on): corrupt-frame check, segmentation,
// blobs, rays (bearing, range, sigmas) and the obstacle detector, against
// what a user would write with OpenCV for the same frame: the 8-colour
// pipeline above plus a Canny edge image of Y for the obstacles. The
// teammates' blobs must be the same; the obstacle answers are not compared
// (the peer stops at the edge image, which is where our method differs).
// This one links the simulator's renderer (the default build has it).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "bench/benchmark.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"
#include "omniform/vision/catadioptric_camera.h"
#include "omniform/vision/color_blob_extractor.h"
#include "omniform/vision/corrupt_frame_detector.h"
#include "omniform/vision/frame_perception.h"
#include "omniform/vision/obstacle_detector.h"
#include "omniform/vision/teammate_detector.h"
#include "omniform/vision/run_length_blob_extractor.h"
#include "omniform/vision/yuv_lut_segmenter.h"

namespace omniform::bench {
namespace {

using Steady = std::chrono::steady_clock;
constexpr int kWidth = 640, kHeight = 480;
constexpr double kPi = 3.14159265358979323846;

using BlobKey = std::tuple<int, int, int, int, int, int, double, double>;  // colour, area, box, centroid

// A collar's visible band filled as projected quads (as the tests draw it).
void DrawCollar(cv::Mat& yuv, const vision::CatadioptricCamera& camera, double x, double y, const cv::Scalar& paint) {
  const double radius = 0.10, centre = 0.20, band = 0.10, eye = camera.Params().mount_height;
  const double toward = std::atan2(y, x) + kPi, half_arc = std::acos(radius / std::hypot(x, y));
  constexpr int kArc = 32, kRows = 4;
  for (int i = 0; i < kArc; ++i) {
    for (int j = 0; j < kRows; ++j) {
      cv::Point quad[4];
      const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
      for (int k = 0; k < 4; ++k) {
        const double a = toward - half_arc + 2 * half_arc * (i + di[k]) / kArc;
        const double z = centre - band / 2 + band * (j + dj[k]) / kRows - eye;
        const auto pixel = camera.Project({x + radius * std::cos(a), y + radius * std::sin(a), z});
        quad[k] = cv::Point(static_cast<int>(std::lround(pixel->x() * 256)), static_cast<int>(std::lround(pixel->y() * 256)));
      }
      cv::fillConvexPoly(yuv, quad, 4, paint, cv::LINE_8, 8);
    }
  }
}

std::vector<std::vector<std::uint8_t>> MakeFrames(const std::vector<config::ColorConfig>& colors) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const vision::CatadioptricCamera camera{config::CameraParams{}};
  std::vector<std::vector<std::uint8_t>> frames;
  for (int f = 0; f < 6; ++f) {
    // Textured floor: luminance 60–200 with faint chroma matching no colour.
    cv::Mat coarse(kHeight / 8, kWidth / 8, CV_8UC3), yuv;
    cv::randu(coarse, cv::Scalar(60, 118, 118), cv::Scalar(200, 139, 139));
    cv::resize(coarse, yuv, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_LINEAR);
    const int collars = 3 + f;  // 3..8
    for (int c = 0; c < collars; ++c) {
      const double bearing = 2 * kPi * c / collars + unit(rng) * 0.4, range = 0.5 + 2.5 * unit(rng);
      const auto& paint = colors[static_cast<std::size_t>(c)].yuv;
      DrawCollar(yuv, camera, range * std::cos(bearing), range * std::sin(bearing),
                 cv::Scalar(paint[0], paint[1], paint[2]));
    }
    for (int s = 0; s < 300; ++s) {  // speckle: stray pixel pairs of every colour
      const auto& paint = colors[rng() % colors.size()].yuv;
      const int row = static_cast<int>(rng() % kHeight), column = 2 * static_cast<int>(rng() % (kWidth / 2));
      for (int dx = 0; dx < 2; ++dx) {
        yuv.at<cv::Vec3b>(row, column + dx) = cv::Vec3b(static_cast<std::uint8_t>(paint[0]),
                                                        static_cast<std::uint8_t>(paint[1]), static_cast<std::uint8_t>(paint[2]));
      }
    }
    std::vector<std::uint8_t> bytes(kWidth * kHeight * 2);
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; c += 2) {
        const cv::Vec3b a = yuv.at<cv::Vec3b>(r, c), b = yuv.at<cv::Vec3b>(r, c + 1);
        std::uint8_t* out = &bytes[static_cast<std::size_t>((r * kWidth + c) * 2)];
        out[0] = a[0];
        out[1] = static_cast<std::uint8_t>((a[1] + b[1] + 1) / 2);
        out[2] = b[0];
        out[3] = static_cast<std::uint8_t>((a[2] + b[2] + 1) / 2);
      }
    }
    frames.push_back(std::move(bytes));
  }
  return frames;
}

// ---- the peer
struct OpenCvPipeline {
  explicit OpenCvPipeline(const std::vector<config::ColorConfig>& palette) : colors(palette) {}
  cv::Mat yuv444 = cv::Mat(kHeight, kWidth / 2, CV_8UC(6));
  cv::Mat mask, labels, stats, centroids;
  std::vector<config::ColorConfig> colors;
  int blobs = 0;

  void ToYuv444(const std::vector<std::uint8_t>& frame) {
    const cv::Mat packed(kHeight, kWidth / 2, CV_8UC4, const_cast<std::uint8_t*>(frame.data()));
    const int from_to[] = {0, 0, 1, 1, 3, 2, 2, 3, 1, 4, 3, 5};
    cv::mixChannels(&packed, 1, &yuv444, 1, from_to, 6);
  }
  void Segment(int c) {
    const auto& color = colors[static_cast<std::size_t>(c)];
    cv::inRange(yuv444.reshape(3, kHeight), cv::Scalar(color.y[0], color.u[0], color.v[0]),
                cv::Scalar(color.y[1], color.u[1], color.v[1]), mask);
  }
  void Run(const std::vector<std::uint8_t>& frame, std::vector<BlobKey>* keys) {
    ToYuv444(frame);
    for (int c = 0; c < static_cast<int>(colors.size()); ++c) {
      Segment(c);
      const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
      blobs += count - 1;
      if (keys == nullptr) continue;
      for (int l = 1; l < count; ++l) {
        keys->emplace_back(c, stats.at<int>(l, cv::CC_STAT_AREA), stats.at<int>(l, cv::CC_STAT_LEFT),
                           stats.at<int>(l, cv::CC_STAT_TOP), stats.at<int>(l, cv::CC_STAT_WIDTH),
                           stats.at<int>(l, cv::CC_STAT_HEIGHT), centroids.at<double>(l, 0), centroids.at<double>(l, 1));
      }
    }
  }
};

std::vector<BlobKey> Keys(const std::vector<vision::Blob>& blobs) {
  std::vector<BlobKey> keys;
  for (const auto& b : blobs) keys.emplace_back(b.color, b.area, b.left, b.top, b.width, b.height, b.centroid_x, b.centroid_y);
  return keys;
}

template <typename Fn>
double MicrosPerFrame(Fn fn, int frames) {
  const auto start = Steady::now();
  for (int i = 0; i < frames; ++i) fn(i);
  return std::chrono::duration<double, std::micro>(Steady::now() - start).count() / frames;
}

std::vector<Result> SharedPerceptionBenchmarks(const config::ScenarioConfig& scenario,
                                               const std::vector<omniform_msgs::frame_t>& yuyv_frames);

// The whole per-frame perception on a rendered frame (see the top).
std::vector<Result> PerceptionBenchmark() {
  config::ScenarioConfig scenario;
  scenario.run.physics_step = 0.002;
  scenario.colors = config::DefaultColors();
  const config::Pose2 poses[] = {{0.0, 0.0, 0.2}, {1.3, 0.4, 0.5}, {-0.7, 1.2, -1.0}, {-0.9, -1.1, 2.0}};
  for (int i = 0; i < 4; ++i) {
    config::RobotConfig robot;
    robot.id = i + 1;
    robot.color = scenario.colors[static_cast<std::size_t>(i)].name;
    robot.start = poses[i];
    scenario.robots.push_back(robot);
  }
  config::ObstacleConfig box;
  box.x = 0.9;
  box.y = -0.8;
  box.length = 0.4;
  box.width = 0.6;
  scenario.obstacles.push_back(box);
  config::ObstacleConfig disc;
  disc.type = config::ObstacleType::kDisc;
  disc.x = -1.6;
  disc.y = 0.1;
  disc.radius = 0.3;
  scenario.obstacles.push_back(disc);
  scenario.sensing.corruption_fraction = 0.0;
  sim::SimWorld world(scenario);
  sim::OmniRenderer renderer(scenario);
  std::vector<omniform_msgs::frame_t> frames(4);
  for (int i = 0; i < 4; ++i) renderer.Render(1, world, i, &frames[static_cast<std::size_t>(i)]);

  const vision::CorruptFrameDetector corrupt(scenario.robots[0].camera);
  vision::TeammateDetector teammates(scenario.robots[0].camera, scenario.colors, vision::TeammatesOf(scenario, 1));
  vision::ObstacleDetector obstacles(scenario.robots[0]);
  std::vector<vision::Detection> detections;
  std::vector<Eigen::Vector2d> axes;
  vision::ObstacleReading reading;
  const auto view = [&frames](int i) {
    const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
    return vision::ImageView{f.data.data(), f.data.size(), f.width, f.height, vision::PixelFormat::kYuyv};
  };
  const auto ours_once = [&](int i) {
    const vision::ImageView v = view(i);
    if (corrupt.Check(v).rejected()) throw std::runtime_error("vision bench: a clean rendered frame was rejected");
    teammates.Detect(v, &detections);
    axes.clear();
    for (const auto& d : detections) axes.emplace_back(d.range * std::cos(d.bearing), d.range * std::sin(d.bearing));
    obstacles.Detect(v, axes, &reading);
  };
  // The detector segments with the palette widened toward grey: the peer
  // gets the same boxes, so that both must find the same blobs.
  OpenCvPipeline peer(
      vision::WidenTowardGrey(scenario.colors, vision::TeammateDetectorParams{}.desaturation_tolerance));
  cv::Mat luma(kHeight, kWidth, CV_8UC1), edges;
  const auto peer_once = [&](int i, std::vector<BlobKey>* keys) {
    const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
    peer.Run(f.data, keys);
    const cv::Mat packed(kHeight, kWidth, CV_8UC2, const_cast<std::uint8_t*>(f.data.data()));
    cv::extractChannel(packed, luma, 0);
    cv::Canny(luma, edges, 40, 100);
  };

  // Same answer: every blob of the teammates' colours (min area as ours).
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    ours_once(i);
    if (detections.size() != 3 || !reading.valid) throw std::runtime_error("vision bench: perception missed the scene");
    std::vector<BlobKey> theirs;
    peer_once(i, &theirs);
    auto ours = Keys(teammates.LastBlobs());
    const int min_area = vision::TeammateDetectorParams{}.min_area_px;
    theirs.erase(std::remove_if(theirs.begin(), theirs.end(), [&](const BlobKey& k) { return std::get<1>(k) < min_area; }),
                 theirs.end());
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    if (ours != theirs) throw std::runtime_error("vision bench: perception blobs differ from OpenCV's");
  }
  constexpr int kFrames = 200;
  double ours = 1e30, theirs = 1e30;
  for (int round = 0; round < 5; ++round) {
    ours = std::min(ours, MicrosPerFrame(ours_once, kFrames));
    theirs = std::min(theirs, MicrosPerFrame([&](int i) { peer_once(i, nullptr); }, kFrames / 4));
  }
  std::vector<Result> results = {
      {"vision_perception_rendered_640x480", ours, theirs,
       "mixChannels + 8x inRange + 8x connectedComponentsWithStats + Canny(Y), 1 thread",
       "us per frame: corrupt check + segment + blobs + rays + obstacle detector (nearest " +
           std::to_string(reading.distance).substr(0, 5) + " m)"}};
  for (Result& r : SharedPerceptionBenchmarks(scenario, frames)) results.push_back(std::move(r));
  return results;
}

// The work done twice per frame: what a robot's two perception agents
// spend per frame, on the same rendered frames as above. Peer: the agents
// as they were, each perceiving the frame itself (decode, corruption check,
// segmentation, blobs, rays — twice), then the obstacle walk. Ours: the
// extractor perceives the frame once into a shared product (the YUYV bytes
// copied into a recycled buffer so that it may cross to the detector's
// thread; a converted BGR/JPEG frame's buffer handed over without a copy)
// and the detector walks the floor in it. Both agents' work is timed one
// after the other on one thread (their CPU cost, not their latency). The
// answers must be the same: teammates and obstacle reading.
std::vector<Result> SharedPerceptionBenchmarks(const config::ScenarioConfig& scenario,
                                               const std::vector<omniform_msgs::frame_t>& yuyv_frames) {
  std::vector<Result> results;
  for (const bool jpeg : {false, true}) {
    std::vector<omniform_msgs::frame_t> frames = yuyv_frames;
    if (jpeg) {
      for (auto& f : frames) {
        const cv::Mat yuyv(f.height, f.width, CV_8UC2, f.data.data());
        cv::Mat bgr;
        cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
        std::vector<std::uint8_t> bytes;
        cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
        f.format = omniform_msgs::frame_t::FORMAT_JPEG;
        f.data = bytes;
        f.size = static_cast<std::int32_t>(bytes.size());
      }
    }
    vision::FramePerception extractor_front(scenario, 1), detector_front(scenario, 1), shared_front(scenario, 1);
    vision::ObstacleDetector apart_obstacles(scenario.robots[0]), shared_obstacles(scenario.robots[0]);
    vision::FrameCounters counters;
    std::vector<Eigen::Vector2d> axes;
    vision::ObstacleReading apart_reading, shared_reading;
    std::vector<vision::Detection> apart_detections, shared_detections;
    const auto obstacle_walk = [&axes](vision::ObstacleDetector& detector, const vision::PerceivedFrame& p,
                                       vision::ObstacleReading* reading) {
      axes.clear();
      for (const auto& d : p.teammates) axes.emplace_back(d.range * std::cos(d.bearing), d.range * std::sin(d.bearing));
      if (p.accepted()) detector.Detect(p.image, axes, reading);
    };
    const auto apart_once = [&](int i) {
      const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
      const auto extracted = extractor_front.Perceive(f, vision::FramePerception::Pixels::kBorrowed, counters);
      apart_detections = extracted->teammates;
      const auto perceived = detector_front.Perceive(f, vision::FramePerception::Pixels::kBorrowed, counters);
      obstacle_walk(apart_obstacles, *perceived, &apart_reading);
    };
    const auto shared_once = [&](int i) {
      const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
      const std::shared_ptr<const vision::PerceivedFrame> perceived =
          shared_front.Perceive(f, vision::FramePerception::Pixels::kOwned, counters);
      shared_detections = perceived->teammates;
      obstacle_walk(shared_obstacles, *perceived, &shared_reading);
    };
    for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
      apart_once(i);
      shared_once(i);
      const auto same = [](const vision::Detection& a, const vision::Detection& b) {
        return a.teammate == b.teammate && a.bearing == b.bearing && a.range == b.range && a.area == b.area;
      };
      if (shared_detections.size() != 3 || apart_detections.size() != 3 ||
          !std::equal(apart_detections.begin(), apart_detections.end(), shared_detections.begin(), same) ||
          !shared_reading.valid || shared_reading.distance != apart_reading.distance ||
          shared_reading.nearest != apart_reading.nearest || shared_reading.collision != apart_reading.collision) {
        throw std::runtime_error("vision bench: shared perception differs from the agents' own");
      }
    }
    const int count = jpeg ? 40 : 200;
    double ours = 1e30, theirs = 1e30;
    for (int round = 0; round < 5; ++round) {
      ours = std::min(ours, MicrosPerFrame(shared_once, count));
      theirs = std::min(theirs, MicrosPerFrame(apart_once, count));
    }
    results.push_back({std::string("vision_perception_agents_per_frame_") + (jpeg ? "jpeg" : "yuyv"), ours, theirs,
                       "the two agents each decoding, checking and segmenting the frame (before)",
                       std::string("us of CPU per frame for both agents, frame perceived once and shared (") +
                           (jpeg ? "JPEG frames, as over udpm://" : "YUYV frames, as over memq://; 614 KB copied") +
                           ")"});
  }
  return results;
}

std::vector<Result> VisionBenchmarks() {
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const auto colors = config::DefaultColors();
  const auto frames = MakeFrames(colors);
  const vision::YuvLutSegmenter segmenter(colors);
  vision::RunLengthBlobExtractor extractor(1);
  OpenCvPipeline peer(colors);
  std::vector<vision::Blob> blobs;
  const auto view = [&frames](int i) {
    const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
    return vision::ImageView{f.data(), f.size(), kWidth, kHeight, vision::PixelFormat::kYuyv};
  };

  // Same answer first: every blob of every colour of every frame.
  std::size_t total_blobs = 0;
  for (int i = 0; i < static_cast<int>(frames.size()); ++i) {
    if (extractor.Extract(segmenter, view(i), &blobs) != vision::ImageStatus::kOk) throw std::runtime_error("frame refused");
    std::vector<BlobKey> theirs;
    peer.Run(frames[static_cast<std::size_t>(i)], &theirs);
    auto ours = Keys(blobs);
    std::sort(ours.begin(), ours.end());
    std::sort(theirs.begin(), theirs.end());
    if (ours != theirs) {
      throw std::runtime_error("vision bench: frame " + std::to_string(i) + ": " + std::to_string(ours.size()) +
                               " blobs ours, " + std::to_string(theirs.size()) + " OpenCV's, or they differ");
    }
    total_blobs += ours.size();
  }

  constexpr int kFrames = 300;
  double ours = 1e30, theirs = 1e30, ours_segment = 1e30, theirs_segment = 1e30, read = 1e30;
  std::vector<std::uint8_t> classes(kWidth);
  std::uint64_t sink = 0;
  for (int round = 0; round < 5; ++round) {
    ours = std::min(ours, MicrosPerFrame([&](int i) { extractor.Extract(segmenter, view(i), &blobs); }, kFrames));
    theirs = std::min(theirs, MicrosPerFrame([&](int i) { peer.Run(frames[static_cast<std::size_t>(i) % frames.size()], nullptr); },
                                             kFrames / 3));
    ours_segment = std::min(ours_segment, MicrosPerFrame([&](int i) {
                                            const auto v = view(i);
                                            for (int r = 0; r < kHeight; ++r) {
                                              segmenter.ClassifyRow(v.data + r * kWidth * 2, kWidth, classes.data());
                                              sink += classes[static_cast<std::size_t>(r)];
                                            }
                                          }, kFrames));
    theirs_segment = std::min(theirs_segment, MicrosPerFrame([&](int i) {
                                                peer.ToYuv444(frames[static_cast<std::size_t>(i) % frames.size()]);
                                                for (int c = 0; c < 8; ++c) peer.Segment(c);
                                              }, kFrames / 3));
    read = std::min(read, MicrosPerFrame([&](int i) {
                      const auto v = view(i);
                      std::uint64_t sum = 0;
                      for (std::size_t k = 0; k + 8 <= v.size; k += 8) {
                        std::uint64_t word;
                        std::memcpy(&word, v.data + k, 8);
                        sum += word;
                      }
                      sink += sum;
                    }, kFrames));
  }
  const std::vector<Result> perception = PerceptionBenchmark();
  cv::setNumThreads(threads);
  if (sink == 42) std::printf(" ");  // keep the timed loops' results alive
  const std::string blobs_note = std::to_string(total_blobs / frames.size()) + " blobs/frame";
  std::vector<Result> results = {
      {"vision_segment_blobs_640x480_8colors", ours, theirs,
       "mixChannels YUYV->YUV + 8x inRange + 8x connectedComponentsWithStats, 1 thread",
       "us per frame, same blobs (" + blobs_note + "); reading the frame alone: " + std::to_string(read) + " us"},
      {"vision_segment_only_640x480_8colors", ours_segment, theirs_segment, "mixChannels + 8x inRange, 1 thread",
       "us per frame, class masks only"},
  };
  results.insert(results.end(), perception.begin(), perception.end());
  return results;
}

const Registrar kRegistrar("vision", VisionBenchmarks);

}  // namespace
}  // namespace omniform::bench
