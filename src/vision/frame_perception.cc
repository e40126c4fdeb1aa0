#include "omniform/vision/frame_perception.h"

#include <mutex>
#include <utility>

namespace omniform::vision {

std::vector<Teammate> TeammatesOf(const config::ScenarioConfig& scenario, int robot) {
  std::vector<Teammate> teammates;
  for (const config::RobotConfig& other : scenario.robots) {
    if (other.id == robot) continue;
    if (other.HasTwoBandCollar()) {
      teammates.push_back({other.id, other.collar_bands.at(0), other.collar, other.collar_bands.at(1)});
    } else {
      teammates.push_back({other.id, other.color, other.collar, {}});
    }
  }
  return teammates;
}

void CountVerdict(const PerceivedFrame& perceived, FrameCounters& counters) {
  counters.frames.fetch_add(1);
  if (perceived.verdict == FrameVerdict::kMalformed) counters.malformed.fetch_add(1);
  if (perceived.verdict == FrameVerdict::kCorrupt) counters.corrupt.fetch_add(1);
}

// Recycles the pixel buffers of owned products: a frame's 614 KB are reused
// rather than allocated (and page-faulted) on this thread and freed on the
// consumer's for every frame. A buffer comes back when the last product that
// holds it goes, on whichever thread that is: hence the mutex (it also
// orders the consumer's last reads before the next frame's writes).
class FramePerception::BufferPool : public std::enable_shared_from_this<BufferPool> {
 public:
  static constexpr std::size_t kCapacity = 4;

  std::shared_ptr<std::vector<std::uint8_t>> Acquire() {
    std::vector<std::uint8_t>* buffer = nullptr;
    {
      std::lock_guard lock(mutex_);
      if (!idle_.empty()) {
        buffer = idle_.back().release();
        idle_.pop_back();
      }
    }
    if (buffer == nullptr) buffer = new std::vector<std::uint8_t>();
    std::weak_ptr<BufferPool> pool = weak_from_this();
    return std::shared_ptr<std::vector<std::uint8_t>>(buffer, [pool](std::vector<std::uint8_t>* b) {
      if (auto p = pool.lock()) {
        p->Release(b);
      } else {
        delete b;
      }
    });
  }

 private:
  void Release(std::vector<std::uint8_t>* buffer) {
    std::unique_ptr<std::vector<std::uint8_t>> owned(buffer);
    std::lock_guard lock(mutex_);
    if (idle_.size() < kCapacity) idle_.push_back(std::move(owned));
  }

  std::mutex mutex_;
  std::vector<std::unique_ptr<std::vector<std::uint8_t>>> idle_;
};

FramePerception::FramePerception(const config::ScenarioConfig& scenario, int robot,
                                 const TeammateDetectorParams& detector_params, const CorruptFrameParams& corrupt_params)
    : decoder_(scenario.RobotOrThrow(robot).camera.width, scenario.RobotOrThrow(robot).camera.height),
      corrupt_(scenario.RobotOrThrow(robot).camera, corrupt_params),
      detector_(scenario.RobotOrThrow(robot).camera, scenario.colors, TeammatesOf(scenario, robot), detector_params),
      pool_(std::make_shared<BufferPool>()) {}

FramePerception::~FramePerception() = default;

std::shared_ptr<const PerceivedFrame> FramePerception::Perceive(const omniform_msgs::frame_t& frame, Pixels pixels,
                                                                FrameCounters& counters) {
  auto out = std::make_shared<PerceivedFrame>();
  out->utime = frame.utime;
  out->robot = frame.robot;
  out->tick = frame.tick;
  ImageView view;
  counters.decoded.fetch_add(1);
  out->decode_status = decoder_.Decode(frame, &view);
  if (out->decode_status != FrameStatus::kOk) {
    out->verdict = FrameVerdict::kMalformed;
    return out;
  }
  // Every decoded frame is shown to the frozen-frame check, so that it
  // compares each one with the one just before it.
  const bool frozen = frozen_.Check(view).frozen();
  if (frozen || corrupt_.Check(view).rejected()) {
    out->verdict = FrameVerdict::kCorrupt;
    return out;
  }
  counters.segmented.fetch_add(1);
  if (detector_.Detect(view, &out->teammates) != ImageStatus::kOk) {
    out->verdict = FrameVerdict::kMalformed;  // cannot happen after Decode; counted, not trusted
    out->teammates.clear();
    return out;
  }
  out->verdict = FrameVerdict::kAccepted;
  if (pixels == Pixels::kOwned) {
    std::shared_ptr<std::vector<std::uint8_t>> buffer = pool_->Acquire();
    if (!decoder_.ExchangeBuffer(buffer.get())) buffer->assign(view.data, view.data + view.size);
    view.data = buffer->data();
    view.size = buffer->size();
    out->pixels = std::move(buffer);
  }
  out->image = view;
  return out;
}

}  // namespace omniform::vision
