#include "omniform/report/video_file_writer.h"

#include <opencv2/videoio/registry.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace omniform::report {

namespace {

constexpr const char* kBuiltInMjpegNote =
    "OpenCV's built-in MJPEG writer is used instead: in OpenCV before 4.9 it leaves some frames truncated "
    "(\"premature end of data segment\"), so some frames of this video may not decode";

}  // namespace

VideoBackendChoice ChooseVideoBackend(const std::vector<cv::VideoCaptureAPIs>& writer_backends) {
  VideoBackendChoice choice;
  if (std::find(writer_backends.begin(), writer_backends.end(), cv::CAP_FFMPEG) != writer_backends.end()) {
    choice.api = cv::CAP_FFMPEG;
    return choice;
  }
  choice.api = cv::CAP_OPENCV_MJPEG;
  choice.note = std::string("this OpenCV has no FFmpeg video writer; ") + kBuiltInMjpegNote;
  return choice;
}

VideoFileWriter::VideoFileWriter(const std::string& path, double fps, cv::Size size) : size_(size) {
  const int fourcc = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  VideoBackendChoice choice = ChooseVideoBackend(cv::videoio_registry::getWriterBackends());
  if (choice.api == cv::CAP_FFMPEG && !writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, size)) {
    choice.api = cv::CAP_OPENCV_MJPEG;
    choice.note = std::string("OpenCV's FFmpeg backend cannot write ") + path + " as MJPG; " + kBuiltInMjpegNote;
  }
  if (choice.api == cv::CAP_OPENCV_MJPEG) writer_.open(path, cv::CAP_OPENCV_MJPEG, fourcc, fps, size);
  if (!writer_.isOpened()) throw std::runtime_error(path + ": cannot be written (an MJPG .avi)");
  if (!choice.note.empty()) std::fprintf(stderr, "video: %s\n", choice.note.c_str());
  backend_ = writer_.getBackendName();
}

void VideoFileWriter::Write(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3 || bgr.size() != size_) {
    std::fprintf(stderr, "VideoFileWriter: a frame of %dx%d type %d, the file's are %dx%d CV_8UC3\n", bgr.cols,
                 bgr.rows, bgr.type(), size_.width, size_.height);
    std::abort();
  }
  writer_.write(bgr);
}

}  // namespace omniform::report
