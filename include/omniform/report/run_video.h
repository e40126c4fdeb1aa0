#pragma once
// The run seen from above with each robot's camera inset (formation_report
// --video; docs/DESIGN.md "Contract of the tools"): an MJPG .avi of
// VideoCanvas frames (video_canvas.h), written by VideoFileWriter
// (video_file_writer.h: OpenCV's FFmpeg backend, every frame decodable).
//
// Time base: one video frame per `every`-th tick of the simulator's truth
// (the distinct R<i>.POSE_TRUTH utimes; the R<i>.IMAGE utimes for a log
// without truth), played at `fps` (default: real time, 1 / (every · the
// median tick spacing)). Each frame shows the state at its tick T: poses,
// modes and the formation from the metrics pass (RunLog, RunSeries), the
// objects from SIM.OBJECT_TRUTH, and in each inset the robot's latest frame
// at or before T, unless it is older than kMaxSampleAge ("no frame", as for a
// killed link).
//
// Frames are read in a second, streaming pass over the log (WalkLogEvents):
// the metrics pass keeps no pixels. The pass knows from the RunLog which
// frame of each robot each video frame needs, decodes only those
// (FrameToBgr: YUYV, BGR, JPEG), keeps them scaled to the inset size, and
// writes each video frame as soon as its insets have been read, so memory
// stays bounded by a few insets per robot whatever the log's size. A frame
// that does not decode shows "no frame"; a truncated or corrupt log gives
// the video of what could be read.
//
// Cost: one MJPG encode of a (1040 s) × (720 s) image per video frame, plus
// the LCM decode of every frame event; `every` and `scale` bound it.
#include <cstdint>
#include <string>

#include "omniform/report/log_event_walker.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_metrics.h"
#include "omniform/report/run_series.h"

namespace omniform::report {

struct VideoOptions {
  std::string path;    ///< the .avi to write (MJPG)
  double fps = 0.0;    ///< frames per second of the file, (0, 240]; 0: real time
  int every = 1;       ///< a video frame every `every`-th truth tick, ≥ 1
  double scale = 1.0;  ///< of the canvas, (0, 4]: 1 is 1040 × 720 px
};

struct VideoSummary {
  int frames_written = 0;
  double fps = 0.0;                 ///< as written in the file
  std::string backend;              ///< OpenCV's writer backend ("FFMPEG"; video_file_writer.h)
  int insets_shown = 0;             ///< insets with a camera frame, over all video frames
  int insets_without_frame = 0;     ///< "no frame": none yet, too old, not readable, or undecodable
  int frames_undecodable = 0;       ///< needed camera frames FrameToBgr could not decode
  LogWalkSummary walk;              ///< the streaming pass's own reading of the log
};

/// Writes the video of the run in `log` (read from log.path) with `series`
/// and the scene of `options`. Throws std::invalid_argument for bad `video`
/// options or a log with neither truth nor frames (nothing to show),
/// ReportInputError when log.path cannot be opened, std::runtime_error naming
/// video.path when no cv::VideoWriter backend can write it.
VideoSummary WriteRunVideo(const RunLog& log, const RunSeries& series, const ReportOptions& options,
                           const VideoOptions& video);

}  // namespace omniform::report
