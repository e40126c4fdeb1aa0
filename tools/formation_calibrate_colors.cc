// formation_calibrate_colors CONFIG: learns one colour's YUV look-up-table
// box (a `colors:` entry, or with --floor a `vision.floor_colors:` entry;
// configs/README.md) from sample frames and the pixels that show it, reports
// how well the box separates it from the rest of the frames, and writes it
// into a copy of CONFIG or prints it (docs/DESIGN.md "Vision").
//
//   formation_calibrate_colors CONFIG (--color NAME | --floor [--color NAME])
//       --frames A.png[,B.png...] (--mask M.png[,...] | --region X,Y,W,H | --interactive)
//       (--out FILE | --print) [--add] [--allow-overlap]
//       [--luma-percentile P] [--chroma-percentile P] [--luma-margin N] [--chroma-margin N]
//       [--noise-sigmas K] [--preview FILE.png]
//
// Frames are image files (PNG, JPG: read as BGR) converted to YUV as the
// vision library converts a BGR or JPEG camera frame (FrameDecoder::
// BgrToYuyv: BT.601, 4:2:2 with the pair's mean chroma), so the box is
// learned from the values the segmenter will see. A mask is one image per
// frame, or one for all; non-zero pixels show the colour. --region selects a
// rectangle in every frame; --interactive lets you drag one per frame
// (cv::selectROI; needs a display). The learned box must not overlap
// another configured colour's box (collar colours and floor colours are
// told apart by their boxes): an overlap stops the tool with exit code 1
// unless --allow-overlap, which only warns.
//
// The margins are at least K σ of the pixel noise measured in the mask, and
// at least K σ of the config's sensing.pixel_noise on Y, whose interval is
// also widened by sensing.brightness_variation (ColorCalibrator). What the
// simulator paints — a collar entry's `yuv` — is kept as it was: a
// calibration changes what the vision accepts, never the scene. The tool
// reports how the box in force and the learned one do on the sample frames
// (the share of the mask's pixels inside, and, for a collar a robot of the
// config wears, the frames in which a teammate's detector finds that robot),
// and draws a preview PNG: the first frame, the mask outlined in yellow, the
// pixels the learned box classifies in magenta.
//
// Exit codes: 0 done; 1 the learned box overlaps another colour's, or the
// edited config did not load back; 2 bad arguments, config, frame or mask.
#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"
#include "omniform/vision/color_calibration.h"
#include "omniform/vision/color_config_editor.h"
#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/frame_perception.h"
#include "omniform/vision/teammate_detector.h"
#include "omniform/vision/yuv_lut_segmenter.h"

namespace {

using namespace omniform;

const char* kKeys =
    "{@config        |       | scenario YAML to start from (see configs/README.md)}"
    "{color          |       | name of the colour to learn (a `colors:` entry; with --floor a floor entry, default floor)}"
    "{floor          | false | learn a floor colour (vision.floor_colors) instead of a collar colour}"
    "{add            | false | append the colour when CONFIG has none of that name}"
    "{frames         |       | sample frames, comma-separated image files}"
    "{mask           |       | mask images (non-zero = the colour), one per frame or one for all, comma-separated}"
    "{region         |       | X,Y,W,H: the colour's rectangle in every frame [px]}"
    "{interactive    | false | drag the colour's rectangle in each frame (needs a display)}"
    "{out            |       | write CONFIG with the learned entry to this file}"
    "{print          | false | print the learned entry on stdout}"
    "{allow-overlap  | false | write a box that overlaps another colour's (a warning only)}"
    "{luma-percentile   | 0.5 | per cent of the mask's pixels trimmed from each end of Y, [0, 50)}"
    "{chroma-percentile | 10  | per cent trimmed from each end of U and of V (edge pairs of mixed chroma), [0, 50)}"
    "{luma-margin    | 12    | grey levels added to both ends of Y's interval}"
    "{chroma-margin  | 4     | grey levels added to both ends of U's and V's}"
    "{noise-sigmas   | 3     | margins at least this many sigma of the pixel noise (measured, and the config's on Y)}"
    "{preview        |       | PNG of the first frame, mask outlined, learned box's pixels highlighted (default with --out: OUT_preview.png)}";

constexpr const char* kTool = "formation_calibrate_colors";

// Thrown for bad input; main prints it and exits 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

std::string Names(const std::vector<config::ColorConfig>& colors) {
  std::string names;
  for (const auto& c : colors) names += (names.empty() ? "" : "|") + c.name;
  return names;
}

std::string Describe(const config::ColorConfig& c) {
  return "y [" + std::to_string(c.y[0]) + ", " + std::to_string(c.y[1]) + "], u [" + std::to_string(c.u[0]) + ", " +
         std::to_string(c.u[1]) + "], v [" + std::to_string(c.v[0]) + ", " + std::to_string(c.v[1]) + "]";
}

struct Frame {
  std::string path;
  cv::Mat bgr;
  std::vector<std::uint8_t> yuyv;
};

Frame ReadFrame(const std::string& path) {
  Frame frame;
  frame.path = path;
  frame.bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (frame.bgr.empty()) throw BadInput("--frames: cannot read an image from " + path);
  if (frame.bgr.cols % 2 != 0) {
    throw BadInput("--frames: " + path + " is " + std::to_string(frame.bgr.cols) +
                   " px wide; a YUYV camera frame has an even width");
  }
  if (!frame.bgr.isContinuous()) frame.bgr = frame.bgr.clone();
  frame.yuyv.resize(static_cast<std::size_t>(frame.bgr.cols) * static_cast<std::size_t>(frame.bgr.rows) * 2);
  vision::FrameDecoder::BgrToYuyv(frame.bgr.ptr<std::uint8_t>(0), frame.bgr.cols, frame.bgr.rows, frame.yuyv.data());
  return frame;
}

std::vector<std::uint8_t> MaskOf(const cv::Mat& mask_image, const Frame& frame, const std::string& mask_path) {
  if (mask_image.cols != frame.bgr.cols || mask_image.rows != frame.bgr.rows) {
    throw BadInput("--mask: " + mask_path + " is " + std::to_string(mask_image.cols) + " x " +
                   std::to_string(mask_image.rows) + " px, its frame " + frame.path + " " +
                   std::to_string(frame.bgr.cols) + " x " + std::to_string(frame.bgr.rows));
  }
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(mask_image.total()));
  std::size_t selected = 0;
  for (int r = 0; r < mask_image.rows; ++r) {
    for (int c = 0; c < mask_image.cols; ++c) {
      const bool on = mask_image.at<std::uint8_t>(r, c) != 0;
      mask[static_cast<std::size_t>(r * mask_image.cols + c)] = on ? 1 : 0;
      selected += on;
    }
  }
  if (selected == 0) throw BadInput("--mask: " + mask_path + " selects no pixel (all zero)");
  return mask;
}

// The frames in which a teammate detector with `colors` finds robot
// `wearer`, seen from `viewer`'s camera; nullopt when it cannot be run
// (frames of another size than the camera's, a palette it refuses).
std::optional<int> FramesWithTeammate(const config::ScenarioConfig& scenario, const config::RobotConfig& viewer,
                                      int wearer, const std::vector<config::ColorConfig>& colors,
                                      const std::vector<Frame>& frames) {
  try {
    vision::TeammateDetector detector(viewer.camera, colors, vision::TeammatesOf(scenario, viewer.id));
    int found = 0;
    for (const Frame& frame : frames) {
      if (frame.bgr.cols != viewer.camera.width || frame.bgr.rows != viewer.camera.height) return std::nullopt;
      std::vector<vision::Detection> detections;
      const vision::ImageView view{frame.yuyv.data(), frame.yuyv.size(), frame.bgr.cols, frame.bgr.rows,
                                   vision::PixelFormat::kYuyv};
      if (detector.Detect(view, &detections) != vision::ImageStatus::kOk) return std::nullopt;
      bool seen = false;
      for (const vision::Detection& d : detections) seen = seen || d.teammate == wearer;
      found += seen;
    }
    return found;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The first frame, the mask's outline in yellow, the pixels `color`'s box
// classifies in magenta (half blended, so that the picture stays readable).
cv::Mat Preview(const Frame& frame, const std::vector<std::uint8_t>& mask, const config::ColorConfig& color) {
  cv::Mat preview = frame.bgr.clone();
  const vision::YuvLutSegmenter segmenter({color});
  std::vector<std::uint8_t> classes(static_cast<std::size_t>(frame.bgr.cols));
  for (int row = 0; row < frame.bgr.rows; ++row) {
    segmenter.ClassifyRow(frame.yuyv.data() + 2 * static_cast<std::size_t>(row) * static_cast<std::size_t>(frame.bgr.cols),
                          frame.bgr.cols, classes.data());
    for (int x = 0; x < frame.bgr.cols; ++x) {
      if (classes[static_cast<std::size_t>(x)] == 0) continue;
      cv::Vec3b& p = preview.at<cv::Vec3b>(row, x);
      p = cv::Vec3b(static_cast<std::uint8_t>((p[0] + 255) / 2), static_cast<std::uint8_t>(p[1] / 2),
                    static_cast<std::uint8_t>((p[2] + 255) / 2));
    }
  }
  cv::Mat mask_image(frame.bgr.rows, frame.bgr.cols, CV_8UC1, const_cast<std::uint8_t*>(mask.data()));
  std::vector<std::vector<cv::Point>> outline;
  cv::findContours(mask_image.clone(), outline, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::drawContours(preview, outline, -1, cv::Scalar(0, 255, 255), 1);
  return preview;
}

std::string PreviewPathFor(const std::string& out_path) {
  const std::size_t slash = out_path.find_last_of('/');
  const std::size_t dot = out_path.find_last_of('.');
  const bool has_extension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_extension ? out_path.substr(0, dot) : out_path) + "_preview.png";
}

std::vector<std::uint8_t> RectangleMask(const cv::Rect& rect, const Frame& frame) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(frame.bgr.total()), 0);
  for (int r = rect.y; r < rect.y + rect.height; ++r) {
    for (int c = rect.x; c < rect.x + rect.width; ++c) mask[static_cast<std::size_t>(r * frame.bgr.cols + c)] = 1;
  }
  return mask;
}

cv::Rect ParseRegion(const std::string& text) {
  const std::vector<std::string> parts = SplitList(text);
  int values[4] = {0, 0, 0, 0};
  bool ok = parts.size() == 4;
  for (std::size_t i = 0; ok && i < 4; ++i) {
    char* end = nullptr;
    const long value = std::strtol(parts[i].c_str(), &end, 10);
    ok = end != parts[i].c_str() && *end == '\0' && value >= -100000 && value <= 100000;
    values[i] = static_cast<int>(value);
  }
  if (!ok || values[2] <= 0 || values[3] <= 0) {
    throw BadInput("--region: expected X,Y,W,H (integers, W and H > 0), got '" + text + "'");
  }
  return {values[0], values[1], values[2], values[3]};
}

bool HasDisplay() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 != nullptr && *x11 != '\0') || (wayland != nullptr && *wayland != '\0');
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw BadInput("--out: cannot write " + path);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

int Run(cli::CommandLine& command_line) {
  const std::string config_path = command_line.Positional(0);
  if (config_path.empty()) throw BadInput("a CONFIG file is required (see --help)");
  const config::ScenarioConfig scenario = config::LoadScenarioConfig(config_path);

  const bool floor = command_line.Get<bool>("floor");
  std::string name = command_line.Get<std::string>("color");
  if (name.empty() && floor) name = "floor";
  if (name.empty()) throw BadInput("--color NAME (or --floor) is required: which colour to learn");
  if (!vision::IsPlainColorName(name)) {
    throw BadInput("--color '" + name + "': expected a name of letters, digits, '_' or '-'");
  }
  const std::vector<config::ColorConfig>& in_force = floor ? scenario.vision.floor_colors : scenario.colors;
  bool known = false;
  for (const auto& c : in_force) known = known || c.name == name;
  const bool add = command_line.Get<bool>("add");
  if (!known && !add) {
    throw BadInput("--color " + name + ": " + config_path + " has no " + (floor ? "floor colour" : "colour") + " '" +
                   name + "' (" + (floor ? "vision.floor_colors" : "colors") + ": " + Names(in_force) +
                   "); --add appends it");
  }
  const std::string out_path = command_line.Get<std::string>("out");
  const bool print = command_line.Get<bool>("print");
  if (out_path.empty() && !print) throw BadInput("--out FILE or --print is required: where the learned entry goes");

  vision::CalibrationParams params;
  params.luma_percentile = command_line.Get<double>("luma-percentile");
  params.chroma_percentile = command_line.Get<double>("chroma-percentile");
  params.luma_margin = command_line.Get<int>("luma-margin");
  params.chroma_margin = command_line.Get<int>("chroma-margin");
  params.noise_sigmas = command_line.Get<double>("noise-sigmas");
  // The noise the config's renderer adds to every frame, whatever the samples show.
  params.min_luma_noise = std::min(64.0, scenario.sensing.pixel_noise);
  params.brightness_variation = std::min(0.99, scenario.sensing.brightness_variation);
  std::unique_ptr<vision::ColorCalibrator> calibrator;
  try {
    calibrator = std::make_unique<vision::ColorCalibrator>(params);
  } catch (const std::invalid_argument& e) {
    throw BadInput(std::string("--luma-percentile, --chroma-percentile, --luma-margin, --chroma-margin, --noise-sigmas: ") +
                   e.what());
  }

  const std::vector<std::string> frame_paths = SplitList(command_line.Get<std::string>("frames"));
  if (frame_paths.empty()) throw BadInput("--frames A.png[,B.png...] is required: the sample frames");
  const std::vector<std::string> mask_paths = SplitList(command_line.Get<std::string>("mask"));
  const std::string region_text = command_line.Get<std::string>("region");
  const bool interactive = command_line.Get<bool>("interactive");
  const int selections = (!mask_paths.empty() ? 1 : 0) + (!region_text.empty() ? 1 : 0) + (interactive ? 1 : 0);
  if (selections != 1) throw BadInput("exactly one of --mask, --region or --interactive says where the colour is");
  if (!mask_paths.empty() && mask_paths.size() != 1 && mask_paths.size() != frame_paths.size()) {
    throw BadInput("--mask: " + std::to_string(mask_paths.size()) + " masks for " + std::to_string(frame_paths.size()) +
                   " frames; give one per frame or one for all");
  }
  if (interactive && !HasDisplay()) throw BadInput("--interactive needs a display (DISPLAY is not set); use --mask or --region");

  std::vector<Frame> frames;
  std::vector<std::uint8_t> first_mask;
  for (std::size_t i = 0; i < frame_paths.size(); ++i) {
    frames.push_back(ReadFrame(frame_paths[i]));
    const Frame& frame = frames.back();
    std::vector<std::uint8_t> mask;
    if (!mask_paths.empty()) {
      const std::string& mask_path = mask_paths[mask_paths.size() == 1 ? 0 : i];
      const cv::Mat mask_image = cv::imread(mask_path, cv::IMREAD_GRAYSCALE);
      if (mask_image.empty()) throw BadInput("--mask: cannot read an image from " + mask_path);
      mask = MaskOf(mask_image, frame, mask_path);
    } else {
      cv::Rect rect;
      if (interactive) {
        rect = cv::selectROI(std::string(kTool) + ": drag the colour, then Enter", frame.bgr, true, false);
        cv::destroyAllWindows();
        if (rect.area() <= 0) throw BadInput("--interactive: no region selected in " + frame.path);
      } else {
        rect = ParseRegion(region_text);
      }
      if (rect.x < 0 || rect.y < 0 || rect.x + rect.width > frame.bgr.cols || rect.y + rect.height > frame.bgr.rows) {
        throw BadInput("--region " + std::to_string(rect.x) + "," + std::to_string(rect.y) + "," +
                       std::to_string(rect.width) + "," + std::to_string(rect.height) + " is not inside the " +
                       std::to_string(frame.bgr.cols) + " x " + std::to_string(frame.bgr.rows) + " frame " + frame.path);
      }
      mask = RectangleMask(rect, frame);
    }
    if (i == 0) first_mask = mask;
    try {
      calibrator->AddSample(
          {frame.yuyv.data(), frame.yuyv.size(), frame.bgr.cols, frame.bgr.rows, vision::PixelFormat::kYuyv}, mask);
    } catch (const std::invalid_argument& e) {
      throw BadInput("--frames: " + frame.path + ": " + e.what());
    }
  }

  vision::CalibrationResult result = calibrator->Learn(name);
  if (result.status != vision::CalibrationStatus::kOk) {
    throw BadInput("the masks select " + std::to_string(calibrator->MaskPixels()) + " pixels; at least " +
                   std::to_string(params.min_pixels) + " are needed");
  }
  const config::ColorConfig* previous = nullptr;
  for (const auto& c : in_force) {
    if (c.name == name) previous = &c;
  }
  const std::array<int, 3> measured = result.color.yuv;
  // What the simulator paints stays as it was (a new colour gets what was measured).
  if (previous != nullptr) result.color.yuv = previous->yuv;
  const vision::CalibrationQuality& q = result.quality;
  std::fprintf(stderr, "%s: %s '%s' from %d frame(s), %lld pixels: %s (measured median yuv [%d, %d, %d])\n", kTool,
               floor ? "floor colour" : "colour", name.c_str(), calibrator->NumSamples(),
               static_cast<long long>(q.mask_pixels), Describe(result.color).c_str(), measured[0], measured[1],
               measured[2]);
  std::fprintf(stderr, "%s: pixel noise in the mask: sigma y %.1f, u %.1f, v %.1f; margins y %d (then x(1 -/+ %.2f) for "
               "brightness), u %d, v %d\n",
               kTool, result.noise_sigma[0], result.noise_sigma[1], result.noise_sigma[2], result.margins[0],
               params.brightness_variation, result.margins[1], result.margins[2]);
  if (!floor && previous != nullptr) {
    std::fprintf(stderr, "%s: paint yuv [%d, %d, %d] kept (what the simulator draws; not learned)\n", kTool,
                 result.color.yuv[0], result.color.yuv[1], result.color.yuv[2]);
  }
  std::fprintf(stderr, "%s: inside the box: %.2f %% of the colour's pixels, %.3f %% of the others (false positives, %lld px)\n",
               kTool, 100.0 * q.DetectedFraction(), 100.0 * q.FalsePositiveFraction(),
               static_cast<long long>(q.other_inside));
  // The box in force against the learned one, on the same sample frames.
  double before_fraction = -1.0;
  if (previous != nullptr) {
    before_fraction = calibrator->Evaluate(*previous).DetectedFraction();
    std::fprintf(stderr, "%s: detection on the sample frames: %.2f %% of the colour's pixels before (the box in force: %s), "
                 "%.2f %% after\n",
                 kTool, 100.0 * before_fraction, Describe(*previous).c_str(), 100.0 * q.DetectedFraction());
  }
  if (!floor) {
    const config::RobotConfig* wearer = nullptr;
    const config::RobotConfig* viewer = nullptr;
    for (const auto& robot : scenario.robots) {
      if (robot.color == name && wearer == nullptr) wearer = &robot;
    }
    for (const auto& robot : scenario.robots) {
      if (wearer != nullptr && robot.id != wearer->id && viewer == nullptr) viewer = &robot;
    }
    if (wearer != nullptr && viewer != nullptr) {
      std::vector<config::ColorConfig> after_colors = scenario.colors;
      bool replaced = false;
      for (auto& c : after_colors) {
        if (c.name == name) {
          c = result.color;
          replaced = true;
        }
      }
      if (!replaced) after_colors.push_back(result.color);
      const std::optional<int> before = FramesWithTeammate(scenario, *viewer, wearer->id, scenario.colors, frames);
      const std::optional<int> after = FramesWithTeammate(scenario, *viewer, wearer->id, after_colors, frames);
      if (before && after) {
        std::fprintf(stderr, "%s: robot %d (wearing %s) detected in %d of %zu sample frames before, %d after\n", kTool,
                     wearer->id, name.c_str(), *before, frames.size(), *after);
        if (*after < *before) {
          std::fprintf(stderr, "%s: warning: the learned box finds robot %d in fewer sample frames than the box in force\n",
                       kTool, wearer->id);
        }
      }
    }
  }
  if (before_fraction >= 0.0 && q.DetectedFraction() < before_fraction - 0.01) {
    std::fprintf(stderr, "%s: warning: the learned box holds fewer of the colour's pixels than the box in force\n", kTool);
  }
  std::string preview_path = command_line.Get<std::string>("preview");
  if (preview_path.empty() && !out_path.empty()) preview_path = PreviewPathFor(out_path);
  if (!preview_path.empty()) {
    if (!cv::imwrite(preview_path, Preview(frames.front(), first_mask, result.color))) {
      throw BadInput("--preview: cannot write " + preview_path);
    }
    std::fprintf(stderr, "%s: preview %s (mask outlined in yellow, the learned box's pixels in magenta)\n", kTool,
                 preview_path.c_str());
  }
  if (q.DetectedFraction() < 0.99) {
    std::fprintf(stderr, "%s: warning: the box misses %.2f %% of the colour's pixels (a mask wider than the colour?)\n",
                 kTool, 100.0 * (1.0 - q.DetectedFraction()));
  }
  if (q.FalsePositiveFraction() > 0.001) {
    std::fprintf(stderr, "%s: warning: %.3f %% of the other pixels fall in the box\n", kTool,
                 100.0 * q.FalsePositiveFraction());
  }

  // Collar colours are told apart from each other and from the floor by their boxes.
  std::vector<std::string> overlaps = vision::OverlappingColors(result.color, scenario.colors);
  if (!floor) {
    for (const std::string& other : vision::OverlappingColors(result.color, scenario.vision.floor_colors)) {
      overlaps.push_back("floor colour " + other);
    }
  }
  if (!overlaps.empty()) {
    std::string list;
    for (const auto& o : overlaps) list += (list.empty() ? "" : ", ") + o;
    if (!command_line.Get<bool>("allow-overlap")) {
      std::fprintf(stderr, "%s: the learned box of '%s' overlaps %s; nothing written (narrow the mask, lower the margins, "
                   "or --allow-overlap)\n", kTool, name.c_str(), list.c_str());
      return cli::kExitRunFailed;
    }
    std::fprintf(stderr, "%s: warning: the learned box of '%s' overlaps %s\n", kTool, name.c_str(), list.c_str());
  }

  const vision::ColorList list = floor ? vision::ColorList::kFloorColors : vision::ColorList::kColors;
  if (print) std::printf("- %s\n", vision::FormatColorEntry(result.color, !floor).c_str());
  if (out_path.empty()) return cli::kExitOk;
  vision::ColorEdit edit;
  try {
    edit = vision::WriteColorEntry(ReadFile(config_path), list, result.color, in_force, add);
  } catch (const std::invalid_argument& e) {
    throw BadInput(config_path + ": " + e.what());
  }
  // What is written must load, and carry the learned entry.
  try {
    const config::ScenarioConfig written = config::LoadScenarioConfigFromString(edit.text, out_path);
    bool found = false;
    for (const auto& c : floor ? written.vision.floor_colors : written.colors) {
      found = found || (c.name == name && c.y == result.color.y && c.u == result.color.u && c.v == result.color.v);
    }
    if (!found) throw std::runtime_error("the learned entry is not in the edited file");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: the edited config does not load back, nothing written: %s\n", kTool, e.what());
    return cli::kExitRunFailed;
  }
  WriteFile(out_path, edit.text);
  std::fprintf(stderr, "%s: %s '%s' in %s\n", kTool, edit.replaced ? "replaced" : "appended", name.c_str(),
               out_path.c_str());
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  cli::CommandLine command_line(argc, argv, kKeys,
                                "formation_calibrate_colors: learn a colour's YUV box from sample frames into a config");
  if (!command_line.Ok()) return command_line.ExitCode();
  try {
    return Run(command_line);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return config::ExitCodeFor(e);
  } catch (const BadInput& e) {
    std::fprintf(stderr, "%s: %s\n", kTool, e.what());
    return cli::kExitBadInput;
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "%s: OpenCV: %s\n", kTool, e.what());
    return cli::kExitBadInput;
  }
}
