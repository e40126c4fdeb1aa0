#include "output_collector.h"

#include "omniform/messages/messages.h"

namespace omniform::replay {

OutputCollector::OutputCollector(agents::Bus& bus, agents::Clock& clock, int robot, bool team,
                                 CollectedOutputs* store)
    : LiveObject("replay_collector_R" + std::to_string(robot), bus, clock), robot_(robot), store_(store) {
  const auto file = [this](const agents::RawMessage& m) { File(m); };
  for (const char* suffix : {messages::kCommand, messages::kMode, messages::kDetections, messages::kObstacle,
                             messages::kLeaderEstimate}) {
    SubscribeRaw(messages::RobotChannel(robot, suffix), file);
  }
  if (team) {
    SubscribeRaw(messages::kTeamFormationChannel, file);
    SubscribeRaw(messages::kTeamPoseChannel, file);
  }
  SubscribeRaw(kDrainChannel, [this](const agents::RawMessage&) {
    {
      std::lock_guard lock(store_->mutex);
      store_->drained.insert(robot_);
    }
    store_->changed.notify_all();
  });
}

OutputCollector::~OutputCollector() { Stop(); }

void OutputCollector::File(const agents::RawMessage& message) {
  {
    std::lock_guard lock(store_->mutex);
    store_->outputs.Take(message.channel, message.bytes->data(), message.bytes->size());
  }
  store_->changed.notify_all();
}

}  // namespace omniform::replay
