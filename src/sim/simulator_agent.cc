#include "omniform/sim/simulator_agent.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "omniform/sim/parallel_for.h"

namespace omniform::sim {

namespace {
// How often the lockstep deadline is looked at.
constexpr int64_t kPollUs = 2000;
}  // namespace

SimulatorAgent::SimulatorAgent(agents::Bus& bus, agents::Clock& wall_clock,
                               const config::ScenarioConfig& scenario, FrameRenderer renderer,
                               std::function<void()> on_finished, SimulatorOptions options)
    : LiveObject("simulator", bus, wall_clock),
      scenario_(scenario),
      world_(scenario),
      renderer_(scenario.sensing.mode == config::SensingMode::kGeometric ? nullptr : std::move(renderer)),
      sensor_(scenario.sensing.mode == config::SensingMode::kGeometric ? std::make_unique<GeometricSensor>(scenario)
                                                                        : nullptr),
      render_pool_(std::make_unique<ParallelFor>(renderer_ || sensor_ ? options.render_threads : 1)),
      on_finished_(std::move(on_finished)),
      period_us_(std::llround(scenario.run.control_period * 1e6)),
      pacer_(std::chrono::microseconds(std::max<int64_t>(1, period_us_))),
      answered_(scenario.robots.size(), false),
      consecutive_misses_(scenario.robots.size(), 0),
      latest_(scenario.robots.size()),
      delayed_(scenario.robots.size()),
      rng_(static_cast<uint64_t>(scenario.run.seed) * 0x9E3779B97F4A7C15ULL + 1),
      liveness_({std::llround(scenario.run.teammate_lost_after * 1e6), /*lost_if_never_heard=*/false}) {
  const size_t n = scenario.robots.size();
  stats_.missed_commands.assign(n, 0);
  stats_.dropped_commands.assign(n, 0);
  stats_.withheld_frames.assign(n, 0);
  stats_.lost.assign(n, false);
  for (size_t i = 0; i < n; ++i) {
    const int robot = static_cast<int>(i + 1);
    Subscribe<omniform_msgs::command_t>(messages::RobotChannel(robot, messages::kCommand),
                                        [this](const omniform_msgs::command_t& c) { OnCommand(c); });
    // A node that was heard and fell silent is not waited for (lockstep).
    Subscribe<omniform_msgs::heartbeat_t>(
        messages::RobotChannel(robot, messages::kHeartbeat), [this, robot](const omniform_msgs::heartbeat_t& h) {
          liveness_.Heard(robot, NowMicros(), h.state == omniform_msgs::heartbeat_t::STATE_STOPPING);
        });
  }
  if (scenario.run.time_mode == config::TimeMode::kLockstep) {
    AddTimer(kPollUs, [this] { CheckDeadline(); });
  }
}

SimulatorAgent::~SimulatorAgent() { Stop(); }

SimulatorStats SimulatorAgent::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void SimulatorAgent::OnStart() {
  started_at_wall_us_ = NowMicros();
  pacer_.Start(RealtimePacer::Clock::now());
  PublishTick();
  if (scenario_.run.time_mode == config::TimeMode::kFast) Post([this] { Advance(); });
  if (scenario_.run.time_mode == config::TimeMode::kRealtime) ArmRealtimeStep();
}

void SimulatorAgent::ArmRealtimeStep() {
  if (finished_.load()) return;
  // A one-shot timer at the pacer's deadline, rounded up so that it does not
  // fire before it (OnRealtimeDeadline re-arms if it does all the same).
  const auto wait = std::chrono::ceil<std::chrono::microseconds>(pacer_.NextDeadline() - RealtimePacer::Clock::now());
  realtime_timer_ = AddTimer(period_us_, [this] { OnRealtimeDeadline(); },
                             NowMicros() + std::max<int64_t>(0, wait.count()));
}

void SimulatorAgent::OnRealtimeDeadline() {
  CancelTimer(realtime_timer_);
  if (finished_.load()) return;
  const RealtimePacer::Clock::time_point now = RealtimePacer::Clock::now();
  if (pacer_.Due(now)) {
    pacer_.Stepped(now);
    {
      const PacerStats& paced = pacer_.stats();
      std::lock_guard lock(stats_mutex_);
      stats_.realtime_overruns = paced.overruns;
      stats_.realtime_dropped_lateness_s = std::chrono::duration<double>(paced.dropped_lateness).count();
      stats_.realtime_max_lateness_s = std::chrono::duration<double>(paced.max_lateness).count();
    }
    Advance();
  }
  ArmRealtimeStep();
}

bool SimulatorAgent::FaultActive(config::FaultType type, int robot, double time_s,
                                 const config::FaultConfig** found) const {
  for (const config::FaultConfig& fault : scenario_.faults) {
    if (fault.type == type && fault.robot == robot && time_s >= fault.start && time_s < fault.end) {
      if (found != nullptr) *found = &fault;
      return true;
    }
  }
  return false;
}

bool SimulatorAgent::Awaited(int robot) const {
  const double t = world_.time();
  return !liveness_.Lost(robot, NowMicros()) && !FaultActive(config::FaultType::kKillLink, robot, t) &&
         !FaultActive(config::FaultType::kDelay, robot, t) && !FaultActive(config::FaultType::kDrop, robot, t);
}

void SimulatorAgent::OnCommand(const omniform_msgs::command_t& message) {
  const int robot = message.robot;
  if (robot < 1 || robot > world_.robot_count()) return;
  const size_t index = static_cast<size_t>(robot - 1);
  const double t = world_.time();
  const config::FaultConfig* fault = nullptr;
  if (FaultActive(config::FaultType::kKillLink, robot, t) ||
      (FaultActive(config::FaultType::kDrop, robot, t, &fault) &&
       std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < fault->probability)) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.dropped_commands[index];
    return;
  }
  if (finished_.load()) return;
  const controllers::VelocityCommand command{message.v, message.omega};
  if (FaultActive(config::FaultType::kDelay, robot, t, &fault)) {
    delayed_[index].push_back({SimMicros() + std::llround(fault->delay * 1e6), command});
    return;
  }
  const bool lockstep = scenario_.run.time_mode == config::TimeMode::kLockstep;
  if (lockstep && message.tick != tick_) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.stale_commands;
    return;
  }
  latest_[index] = command;
  answered_[index] = true;
  consecutive_misses_[index] = 0;
  if (!lockstep) return;
  // Advance once no robot awaited is unanswered. A robot answered stays so
  // until the step, so the scan resumes after the leading answered ones
  // (first_unanswered_) instead of starting at robot 1 for each command:
  // O(n) a tick rather than O(n²). Whether an unanswered robot is awaited
  // can change with the wall clock, so those are asked each time.
  const size_t n = answered_.size();
  while (first_unanswered_ < n && answered_[first_unanswered_]) ++first_unanswered_;
  for (size_t i = first_unanswered_; i < n; ++i) {
    if (!answered_[i] && Awaited(static_cast<int>(i + 1))) return;
  }
  Advance();
}

void SimulatorAgent::CheckDeadline() {
  if (finished_.load()) return;
  const int64_t waited = NowMicros() - published_at_wall_us_;
  if (waited < std::llround(scenario_.run.lockstep_deadline * 1e6)) return;
  // Deadline: whoever has not answered keeps its last command for this step,
  // and stops if it missed the previous step too.
  for (int r = 1; r <= world_.robot_count(); ++r) {
    const size_t i = static_cast<size_t>(r - 1);
    if (!Awaited(r) || answered_[i]) continue;
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.missed_commands[i];
    }
    if (++consecutive_misses_[i] >= 2) latest_[i] = {};
  }
  Advance();
}

void SimulatorAgent::Advance() {
  if (finished_.load()) return;
  const double t = world_.time();
  for (int r = 1; r <= world_.robot_count(); ++r) {
    const size_t i = static_cast<size_t>(r - 1);
    while (!delayed_[i].empty() && delayed_[i].front().apply_at_us <= SimMicros()) {
      latest_[i] = delayed_[i].front().command;
      delayed_[i].pop_front();
    }
    // A lost node's truck keeps its last command for one step, then stops.
    const bool lost = liveness_.Lost(r, NowMicros());
    if (lost && !answered_[i] && ++consecutive_misses_[i] >= 2) latest_[i] = {};
    {
      std::lock_guard lock(stats_mutex_);
      if (lost && !stats_.lost[i]) {
        std::fprintf(stderr, "simulator: %s; not waiting for it\n", liveness_.Describe(r, NowMicros()).c_str());
      }
      stats_.lost[i] = lost;
    }
    world_.SetRestrained(r, FaultActive(config::FaultType::kRestrain, r, t));
    world_.SetCommand(r, latest_[i]);
    answered_[i] = false;
  }
  first_unanswered_ = 0;
  world_.Step(scenario_.run.control_period);
  ++tick_;
  PublishTick();
  if (scenario_.run.time_mode == config::TimeMode::kFast && !finished_.load()) {
    Post([this] { Advance(); });
  }
}

void SimulatorAgent::PublishTick() {
  const int64_t utime = SimMicros();
  const double elapsed_wall = static_cast<double>(NowMicros() - started_at_wall_us_) * 1e-6;
  const bool running = world_.time() < scenario_.run.duration - 1e-9;
  {
    std::lock_guard lock(stats_mutex_);
    stats_.ticks = tick_;
    stats_.real_time_factor = elapsed_wall > 0 ? world_.time() / elapsed_wall : 0.0;
  }
  omniform_msgs::sim_clock_t clock{};
  clock.utime = utime;
  clock.tick = tick_;
  clock.real_time_factor = stats().real_time_factor;
  clock.running = running;
  Publish(messages::kSimClockChannel, clock);
  // Each robot's frame is published as soon as it is drawn, from the pool
  // thread that drew it, after the robot's POSE_TRUTH of the tick (which
  // says what was done to the frame): its perception starts while the
  // others' frames are still being drawn.
  const size_t n = static_cast<size_t>(world_.robot_count());
  std::vector<int8_t> frame_corruption(n, static_cast<int8_t>(omniform_msgs::pose_truth_t::FRAME_NONE));
  std::vector<int> rendered;  // robot indices whose frame is drawn and not withheld
  const double t = world_.time();
  for (size_t i = 0; (renderer_ || sensor_) && running && i < n; ++i) {
    const int r = static_cast<int>(i + 1);
    const config::FaultConfig* fault = nullptr;
    if (FaultActive(config::FaultType::kKillLink, r, t) ||
        (FaultActive(config::FaultType::kDrop, r, t, &fault) &&
         std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < fault->probability)) {
      std::lock_guard lock(stats_mutex_);
      ++stats_.withheld_frames[i];
      continue;
    }
    rendered.push_back(static_cast<int>(i));
  }
  if (sensor_) {
    PublishSensed(utime, rendered);
    PublishObjectTruth(utime);
    published_at_wall_us_ = NowMicros();
    if (!running) {
      finished_.store(true);
      if (on_finished_) on_finished_();
    }
    return;
  }
  std::vector<std::shared_ptr<omniform_msgs::frame_t>> frames(n);
  for (int i : rendered) frames[static_cast<size_t>(i)] = FreeFrame();
  render_pool_->Run(static_cast<int>(rendered.size()), [&](int k) {
    const auto i = static_cast<size_t>(rendered[static_cast<size_t>(k)]);
    const int r = static_cast<int>(i + 1);
    omniform_msgs::frame_t& frame = *frames[i];
    frame_corruption[i] = renderer_(r, world_, &frame);
    frame.utime = utime;
    frame.robot = r;
    frame.tick = tick_;
    PublishRobotTruth(r, utime, frame_corruption[i]);
    if (frame_corruption[i] != omniform_msgs::pose_truth_t::FRAME_NONE) {
      Publish(messages::RobotChannel(r, messages::kImage), std::shared_ptr<const omniform_msgs::frame_t>(frames[i]));
    }
  });
  for (size_t i = 0; i < n; ++i) {
    if (!frames[i]) PublishRobotTruth(static_cast<int>(i + 1), utime, frame_corruption[i]);
  }
  PublishObjectTruth(utime);
  published_at_wall_us_ = NowMicros();
  if (!running) {
    finished_.store(true);
    if (on_finished_) on_finished_();
  }
}

std::shared_ptr<omniform_msgs::frame_t> SimulatorAgent::FreeFrame() { return frame_pool_->Acquire(); }

void SimulatorAgent::PublishSensed(int64_t utime, const std::vector<int>& sensed) {
  SensedWorld truth;
  for (int r = 1; r <= world_.robot_count(); ++r) truth.robots.push_back(world_.Truck(r).pose);
  for (int k = 0; k < world_.object_count(); ++k) truth.objects.push_back(world_.Object(k).pose);
  sensor_->Update(truth);
  const size_t n = static_cast<size_t>(world_.robot_count());
  // No frame is drawn: every truth says FRAME_NONE; a lost frame shows in
  // the detections (frame_rejected) and in the missing obstacle reading.
  constexpr int8_t kNoFrame = omniform_msgs::pose_truth_t::FRAME_NONE;
  std::vector<uint8_t> done(n, 0);  // one byte each: written from the pool's threads
  // As the frames: each robot's truth first, then what it sensed from it.
  render_pool_->Run(static_cast<int>(sensed.size()), [&](int k) {
    const auto i = static_cast<size_t>(sensed[static_cast<size_t>(k)]);
    const int r = static_cast<int>(i + 1);
    // Made where they are published (Bus::Publish of a shared message):
    // in-process subscribers get these very objects, not a copy each
    // (a copy of the detections was an allocation per robot and tick).
    auto detections = std::make_shared<omniform_msgs::detections_t>();
    auto obstacle = std::make_shared<omniform_msgs::obstacle_t>();
    const bool seen = sensor_->Sense(r, tick_, detections.get(), obstacle.get());
    detections->utime = obstacle->utime = utime;
    done[i] = 1;
    PublishRobotTruth(r, utime, kNoFrame);
    Publish(messages::RobotChannel(r, messages::kDetections),
            std::shared_ptr<const omniform_msgs::detections_t>(std::move(detections)));
    if (seen) {
      Publish(messages::RobotChannel(r, messages::kObstacle),
              std::shared_ptr<const omniform_msgs::obstacle_t>(std::move(obstacle)));
    }
  });
  for (size_t i = 0; i < n; ++i) {
    if (!done[i]) PublishRobotTruth(static_cast<int>(i + 1), utime, kNoFrame);
  }
}

void SimulatorAgent::PublishRobotTruth(int r, int64_t utime, int8_t frame_corruption) {
  const TruckState truck = world_.Truck(r);
  auto truth = std::make_shared<omniform_msgs::pose_truth_t>();
  truth->utime = utime;
  truth->robot = r;
  truth->tick = tick_;
  truth->x = truck.pose.x;
  truth->y = truck.pose.y;
  truth->theta = truck.pose.theta;
  truth->v = truck.speed;
  truth->omega = truck.angular_velocity;
  truth->in_contact = truck.in_contact;
  truth->frame_corruption = frame_corruption;
  Publish(messages::RobotChannel(r, messages::kPoseTruth), std::shared_ptr<const omniform_msgs::pose_truth_t>(std::move(truth)));
}

void SimulatorAgent::PublishObjectTruth(int64_t utime) {
  for (int k = 0; k < world_.object_count(); ++k) {
    const ObjectState object = world_.Object(k);
    omniform_msgs::object_truth_t truth{};
    truth.utime = utime;
    truth.tick = tick_;
    truth.object = k;
    truth.x = object.pose.x;
    truth.y = object.pose.y;
    truth.theta = object.pose.theta;
    truth.speed = object.speed;
    truth.in_contact = object.in_contact;
    truth.contact_robots.assign(object.contact_robots.begin(), object.contact_robots.end());
    truth.num_contacts = static_cast<int32_t>(truth.contact_robots.size());
    Publish(messages::kSimObjectTruthChannel, truth);
  }
}

}  // namespace omniform::sim
