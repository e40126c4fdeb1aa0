#pragma once
// VideoFileWriter: the MJPG .avi of formation_report --video (run_video.h),
// written frame by frame, every frame a whole JPEG that decodes without a
// warning.
//
// Backend: OpenCV's FFmpeg backend (cv::CAP_FFMPEG) whenever the OpenCV build
// has it (cv::videoio_registry) and it opens the file. OpenCV 4.6's built-in
// MJPEG writer (cv::CAP_OPENCV_MJPEG) leaves some frames truncated — libjpeg
// reads them with "Corrupt JPEG data: premature end of data segment", and a
// long video may have no decodable frame at all; fixed upstream in OpenCV
// 4.9. It is used only without FFmpeg, and then with a note on stderr saying
// so. The container and codec stay MJPG in .avi either way: every frame is
// an independent JPEG, so any frame can be extracted, and any player reads
// it.
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <string>
#include <vector>

namespace omniform::report {

/// The writer backend to use, given the ones the OpenCV build has
/// (cv::videoio_registry::getWriterBackends()): CAP_FFMPEG when listed, else
/// CAP_OPENCV_MJPEG with `note` saying why the file may hold damaged frames
/// (empty with FFmpeg).
struct VideoBackendChoice {
  cv::VideoCaptureAPIs api = cv::CAP_FFMPEG;
  std::string note;
};
VideoBackendChoice ChooseVideoBackend(const std::vector<cv::VideoCaptureAPIs>& writer_backends);

class VideoFileWriter {
 public:
  /// Opens `path` for frames of `size` at `fps` (> 0). Throws
  /// std::runtime_error naming `path` when no backend can write it. A note of
  /// ChooseVideoBackend, or of FFmpeg failing to open the file, goes to
  /// stderr, prefixed "video: ".
  VideoFileWriter(const std::string& path, double fps, cv::Size size);
  VideoFileWriter(const VideoFileWriter&) = delete;
  VideoFileWriter& operator=(const VideoFileWriter&) = delete;
  ~VideoFileWriter() { Release(); }

  /// Appends one frame. Precondition: CV_8UC3 (BGR) of the opened size.
  void Write(const cv::Mat& bgr);
  /// Finishes the file (also done by the destructor).
  void Release() { writer_.release(); }

  /// The backend that writes the file, as OpenCV names it ("FFMPEG", "CV_MJPEG").
  const std::string& backend() const { return backend_; }

 private:
  cv::VideoWriter writer_;
  cv::Size size_;
  std::string backend_;
};

}  // namespace omniform::report
