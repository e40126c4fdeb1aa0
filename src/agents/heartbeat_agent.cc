#include "omniform/agents/heartbeat_agent.h"

#include "omniform/messages/messages.h"

namespace omniform::agents {

HeartbeatAgent::HeartbeatAgent(Bus& bus, Clock& timer_clock, const Clock& run_clock, int robot,
                               std::string process, int64_t period_us)
    : LiveObject("heartbeat", bus, timer_clock),
      run_clock_(run_clock),
      robot_(robot),
      process_(std::move(process)),
      channel_(robot > 0 ? messages::RobotChannel(robot, messages::kHeartbeat)
                         : messages::kSimHeartbeatChannel) {
  AddTimer(period_us, [this] { Beat(omniform_msgs::heartbeat_t::STATE_RUNNING); });
}

HeartbeatAgent::~HeartbeatAgent() { Stop(); }

void HeartbeatAgent::OnStart() { Beat(omniform_msgs::heartbeat_t::STATE_STARTING); }

void HeartbeatAgent::OnStop() { Beat(omniform_msgs::heartbeat_t::STATE_STOPPING); }

void HeartbeatAgent::Beat(int8_t state) {
  omniform_msgs::heartbeat_t beat{};
  beat.utime = run_clock_.NowMicros();
  beat.robot = robot_;
  beat.seq = seq_.fetch_add(1);
  beat.process = process_;
  beat.state = state;
  Publish(channel_, beat);
}

}  // namespace omniform::agents
