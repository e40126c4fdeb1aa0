#include "omniform/formation/controller_agents.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/reactive_explorer.h"

namespace omniform::formation {

namespace {

using messages::RobotChannel;

omniform_msgs::mode_t ModeMessage(int robot, int64_t tick, int64_t utime, const std::string& mode,
                                  const std::string& previous, const std::string& guard, double lyapunov) {
  omniform_msgs::mode_t m{};
  m.utime = utime;
  m.robot = robot;
  m.tick = tick;
  m.mode = mode;
  m.previous = previous;
  m.guard = guard;
  m.lyapunov_valid = std::isfinite(lyapunov);
  m.lyapunov = std::isfinite(lyapunov) ? lyapunov : 0.0;
  return m;
}

omniform_msgs::command_t CommandMessage(int robot, int64_t tick, int64_t utime, int64_t seq,
                                        const controllers::SaturationReport& saturation,
                                        bool safety_intervened = false) {
  omniform_msgs::command_t c{};
  c.utime = utime;
  c.robot = robot;
  c.tick = tick;
  c.seq = seq;
  c.v = saturation.command.v;
  c.omega = saturation.command.omega;
  c.saturated = saturation.Any();
  c.safety_intervened = safety_intervened;
  return c;
}

ObstacleObservation ObservationOf(const omniform_msgs::obstacle_t& o) {
  return {o.valid != 0, o.distance, o.direction, o.collision != 0};
}

const config::FormationConfig& FormationOrThrow(const config::ScenarioConfig& scenario, const std::string& name) {
  const config::FormationConfig* formation = scenario.Formation(name);
  if (formation == nullptr) throw std::invalid_argument("no formation '" + name + "' in " + scenario.source);
  return *formation;
}

}  // namespace

safety::SafetyFilterParams SafetyFilterParamsOf(const config::ScenarioConfig& scenario, int robot) {
  safety::SafetyFilterParams params;
  params.min_distance = scenario.safety.min_distance;
  params.obstacle_min_distance = scenario.safety.obstacle_min_distance;
  params.gamma = scenario.safety.gamma;
  params.offset = scenario.gains.d;  // P of the laws (eq. 2)
  params.limits = controllers::TruckLimitsFromConfig(scenario.Robot(robot).truck);
  return params;
}

omniform_msgs::formation_t FormationMessage(const config::ScenarioConfig& scenario, const std::string& name, int seq,
                                            int64_t tick, int64_t utime) {
  const FormationShape shape = FormationShape::FromConfig(FormationOrThrow(scenario, name), scenario.gains.d);
  omniform_msgs::formation_t f{};
  f.utime = utime;
  f.tick = tick;
  f.seq = seq;
  f.shape = name;
  f.num_robots = static_cast<int16_t>(shape.robot_count());
  for (int r = 1; r <= shape.robot_count(); ++r) {
    f.shape_x.push_back(shape.ShapeVector(r).x());
    f.shape_y.push_back(shape.ShapeVector(r).y());
  }
  for (const EdgeTarget& target : shape.targets()) {
    omniform_msgs::formation_edge_t e{};
    e.from_robot = target.from;
    e.to_robot = target.to;
    e.controller = static_cast<int8_t>(target.controller);  // the enum's order is the message's
    e.desired_l = target.desired.separation;
    e.desired_psi = target.desired.bearing;
    f.edges.push_back(e);
  }
  f.num_edges = static_cast<int16_t>(f.edges.size());
  f.scale = 1.0;
  return f;
}

// ------------------------------------------------------------ follower

FollowerController::FollowerController(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario,
                                       int robot, std::set<int> leaders, ControllerAgentParams params)
    : LiveObject("follower_controller_" + std::to_string(robot), bus, clock),
      scenario_(scenario),
      robot_(robot),
      leaders_(std::move(leaders)),
      liveness_({std::llround(params.teammate_lost_after * 1e6), /*lost_if_never_heard=*/true}),
      params_(params),
      control_(robot, scenario,
               FormationShape::FromConfig(FormationOrThrow(scenario, scenario.formations.initial), scenario.gains.d)),
      formation_name_(scenario.formations.initial) {
  if (scenario.safety.enabled) {
    safety_.emplace(SafetyFilterParamsOf(scenario, robot));
    safety_hold_.emplace(safety::SafetyHoldParamsFor(scenario.safety.gamma));
  }
  Subscribe<omniform_msgs::detections_t>(RobotChannel(robot, messages::kDetections),
                                         [this](const omniform_msgs::detections_t& d) { OnDetections(d); });
  Subscribe<omniform_msgs::leader_estimate_t>(RobotChannel(robot, messages::kLeaderEstimate),
                                              [this](const omniform_msgs::leader_estimate_t& e) { OnEstimate(e); });
  if (params_.use_obstacles) {
    Subscribe<omniform_msgs::obstacle_t>(RobotChannel(robot, messages::kObstacle),
                                         [this](const omniform_msgs::obstacle_t& o) { OnObstacle(o); });
  }
  Subscribe<omniform_msgs::formation_t>(messages::kTeamFormationChannel,
                                        [this](const omniform_msgs::formation_t& f) { OnFormation(f); });
  if (Watching()) {
    std::set<int> watched = leaders_;
    if (params_.estimate_source != 0 && params_.estimate_source != robot_) watched.insert(params_.estimate_source);
    for (int leader : watched) {
      Subscribe<omniform_msgs::heartbeat_t>(
          RobotChannel(leader, messages::kHeartbeat), [this, leader](const omniform_msgs::heartbeat_t& h) {
            liveness_.Heard(leader, params_.wall_clock->NowMicros(),
                            h.state == omniform_msgs::heartbeat_t::STATE_STOPPING);
          });
    }
  }
}

FollowerController::~FollowerController() { Stop(); }

void FollowerController::OnStart() {
  if (Watching()) liveness_.Start(params_.wall_clock->NowMicros());
}

std::set<int> FollowerController::LostLeaders() {
  if (!Watching()) return {};
  const int64_t now = params_.wall_clock->NowMicros();
  std::set<int> lost;
  for (int leader : leaders_) {
    if (liveness_.Lost(leader, now)) lost.insert(leader);
  }
  for (int leader : lost) {
    if (lost_.count(leader) != 0) continue;
    leaders_lost_.fetch_add(1);
    std::fprintf(stderr, "%s: %s; dropped as a leader\n", name().c_str(), liveness_.Describe(leader, now).c_str());
  }
  for (int leader : lost_) {
    if (lost.count(leader) == 0) std::fprintf(stderr, "%s: R%d heard again\n", name().c_str(), leader);
  }
  lost_ = lost;
  return lost;
}

bool FollowerController::EstimateSourceLost() const {
  if (!Watching() || params_.estimate_source == 0 || params_.estimate_source == robot_) return false;
  return liveness_.Lost(params_.estimate_source, params_.wall_clock->NowMicros());
}

void FollowerController::OnDetections(const omniform_msgs::detections_t& detections) {
  if (detections.robot != robot_ || detections.tick <= last_tick_) return;
  Frame& frame = pending_[detections.tick];
  frame.utime = detections.utime;
  frame.rejected = detections.frame_rejected != 0;
  if (safety_) frame.detections = detections.detections;
  TryFrame(detections.tick);
}

void FollowerController::OnEstimate(const omniform_msgs::leader_estimate_t& estimate) {
  if (estimate.robot != robot_ || leaders_.count(estimate.leader) == 0 || estimate.tick <= last_tick_) return;
  Frame& frame = pending_[estimate.tick];
  frame.utime = estimate.utime;
  frame.estimates[estimate.leader] = estimate;
  TryFrame(estimate.tick);
}

void FollowerController::OnObstacle(const omniform_msgs::obstacle_t& obstacle) {
  if (obstacle.robot != robot_ || obstacle.tick <= last_tick_) return;
  pending_[obstacle.tick].obstacle = obstacle;
  TryFrame(obstacle.tick);
}

void FollowerController::OnFormation(const omniform_msgs::formation_t& formation) {
  if (scenario_.Formation(formation.shape) == nullptr) return;  // not ours to follow: keep the current one
  if (formation.tick <= last_tick_) {
    // Decided on a frame already answered (a repeat, or this follower fell
    // behind): in force from the next frame on.
    formations_[last_tick_] = formation.shape;
  } else {
    formations_[formation.tick] = formation.shape;
  }
}

void FollowerController::ApplyFormationFor(int64_t tick) {
  // The newest formation decided on a frame before `tick`.
  const auto end = formations_.lower_bound(tick);
  if (end == formations_.begin()) return;
  const std::string shape = std::prev(end)->second;
  formations_.erase(formations_.begin(), end);
  if (shape == formation_name_) return;
  control_.SetFormation(FormationShape::FromConfig(*scenario_.Formation(shape), scenario_.gains.d));
  formation_name_ = shape;
}

void FollowerController::TryFrame(int64_t tick) {
  auto it = pending_.find(tick);
  if (it == pending_.end()) return;
  const Frame& frame = it->second;
  if (!frame.rejected) return;
  // The estimates of a lost estimate source will not come (see the top).
  if (frame.estimates.size() < leaders_.size() && !EstimateSourceLost()) return;
  if (params_.use_obstacles && !*frame.rejected && !frame.obstacle) return;
  if (frame.obstacle) last_obstacle_ = frame.obstacle;
  ApplyFormationFor(tick);
  FollowerInputs inputs;
  inputs.time_s = static_cast<double>(frame.utime) * 1e-6;
  const std::set<int> lost = LostLeaders();
  for (const auto& [leader, e] : frame.estimates) {
    LeaderView view;
    view.leader = leader;
    // A prediction is used until the estimator itself calls the track lost
    // (its lost_after): its covariance, not a second clock here, says how far
    // it has drifted.
    const bool fresh = e.status == omniform_msgs::leader_estimate_t::STATUS_TRACKING ||
                       e.status == omniform_msgs::leader_estimate_t::STATUS_PREDICTING;
    view.usable = fresh && lost.count(leader) == 0 && std::isfinite(e.rho) && std::isfinite(e.beta);
    view.range = e.rho;
    view.bearing = e.beta;
    view.relative_heading = e.relative_heading;
    view.v = e.leader_v;
    view.omega = e.leader_omega;
    view.velocity_valid = view.usable && std::isfinite(e.leader_v) && std::isfinite(e.leader_omega);
    inputs.leaders.push_back(view);
  }
  for (int leader : leaders_) {
    if (frame.estimates.count(leader) == 0) {
      LeaderView missing;  // not usable: lost for the mode logic
      missing.leader = leader;
      inputs.leaders.push_back(missing);
    }
  }
  if (last_obstacle_) inputs.obstacle = ObservationOf(*last_obstacle_);
  inputs.safety_hold_bearing = safety_hold_bearing_;
  const FollowerStep step = control_.Step(inputs);
  controllers::SaturationReport published = step.saturation;
  bool intervened = false;
  if (safety_) {
    // The filter's answer is within the truck's speed and curvature limits
    // (safety_filter.h); braking is left to the truck's own acceleration limit.
    const safety::SafetyReport report = safety_->Filter(step.command, PerceivedPoints(frame));
    safety_hold_bearing_ = safety_hold_->Update(inputs.time_s, report);
    intervened = report.intervened;
    published.command = report.command;
    if (intervened) safety_interventions_.fetch_add(1);
  }
  last_command_ = published.command;
  Publish(RobotChannel(robot_, messages::kCommand),
          CommandMessage(robot_, tick, frame.utime, seq_++, published, intervened));
  commands_.fetch_add(1);
  // One MODE per frame that changed the mode: the guards that fired (an
  // initial entry and a switch may come in one step), the selector's reason,
  // and V at the switch.
  if (!step.transitions.empty() && step.mode != mode_) {
    std::string guards;
    for (const hybrid::TransitionRecord& t : step.transitions) guards += (guards.empty() ? "" : ", ") + t.guard;
    std::string why = guards + ": " + step.reason;
    for (int leader : lost) why += "; R" + std::to_string(leader) + " lost (no heartbeat)";
    Publish(RobotChannel(robot_, messages::kMode),
            ModeMessage(robot_, tick, frame.utime, step.mode, mode_, why, step.transitions.back().value));
    mode_ = step.mode;
  }
  // Older incomplete frames will never be answered now.
  for (auto older = pending_.begin(); older != pending_.end() && older->first < tick;) {
    dropped_frames_.fetch_add(1);
    older = pending_.erase(older);
  }
  pending_.erase(tick);
  last_tick_ = tick;
}

std::vector<safety::PerceivedPoint> FollowerController::PerceivedPoints(const Frame& frame) {
  std::vector<safety::PerceivedPoint> points;
  if (frame.rejected.value_or(true)) {
    // No detections from a corrupt frame: the last good frame's teammates,
    // moved with this robot's own last command, for a few frames.
    if (++held_frames_ > kSafetyHoldFrames) held_teammates_.clear();
    held_teammates_ = safety::MoveWithOwnMotion(held_teammates_, last_command_, scenario_.run.control_period);
    points = held_teammates_;
  } else {
    held_frames_ = 0;
    for (const omniform_msgs::detection_t& d : frame.detections) {
      if (d.teammate == robot_) continue;
      safety::PerceivedPoint point;  // a non-finite range or bearing is ignored by the filter
      point.position = d.range * Eigen::Vector2d(std::cos(d.bearing), std::sin(d.bearing));
      point.kind = safety::PerceivedKind::kTeammate;
      point.id = d.teammate;
      // A leader's estimated motion, v_i along θ_i − θ_j in this robot's frame.
      const auto estimate = frame.estimates.find(d.teammate);
      if (estimate != frame.estimates.end()) {
        const omniform_msgs::leader_estimate_t& e = estimate->second;
        const bool usable = e.status == omniform_msgs::leader_estimate_t::STATUS_TRACKING ||
                            e.status == omniform_msgs::leader_estimate_t::STATUS_PREDICTING;
        if (usable && std::isfinite(e.leader_v) && std::isfinite(e.relative_heading)) {
          point.velocity = e.leader_v * Eigen::Vector2d(std::cos(e.relative_heading), std::sin(e.relative_heading));
        }
      }
      points.push_back(point);
    }
    held_teammates_ = points;
  }
  if (last_obstacle_ && last_obstacle_->valid) {
    safety::PerceivedPoint obstacle;
    obstacle.position = {last_obstacle_->nearest_x, last_obstacle_->nearest_y};
    obstacle.kind = safety::PerceivedKind::kObstacle;
    points.push_back(obstacle);
  }
  return points;
}

// -------------------------------------------------------------- leader

LeaderController::LeaderController(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario,
                                   ControllerAgentParams params)
    : LiveObject("leader_controller", bus, clock), scenario_(scenario), params_(params) {
  limits_ = controllers::TruckLimitsFromConfig(scenario.Robot(1).truck);
  if (scenario.leader.mode == config::LeaderMode::kPath) {
    reference_.emplace(controllers::LeaderReferenceFromConfig(scenario.leader,
                                                             controllers::PoseFromConfig(scenario.Robot(1).start)));
    grasp_offset_ = controllers::GraspSpeedOffsetFromConfig(scenario, 1);
  }
  Subscribe<omniform_msgs::detections_t>(RobotChannel(1, messages::kDetections),
                                         [this](const omniform_msgs::detections_t& d) { OnDetections(d); });
  if (params_.use_obstacles) {
    Subscribe<omniform_msgs::obstacle_t>(RobotChannel(1, messages::kObstacle),
                                         [this](const omniform_msgs::obstacle_t& o) { OnObstacle(o); });
  }
}

LeaderController::~LeaderController() { Stop(); }

void LeaderController::OnDetections(const omniform_msgs::detections_t& detections) {
  if (detections.robot != 1 || detections.tick <= last_tick_) return;
  frames_[detections.tick] = {detections.utime, detections.frame_rejected != 0};
  TryFrame(detections.tick);
}

void LeaderController::OnObstacle(const omniform_msgs::obstacle_t& obstacle) {
  if (obstacle.robot != 1 || obstacle.tick <= last_tick_) return;
  obstacles_[obstacle.tick] = obstacle;
  TryFrame(obstacle.tick);
}

void LeaderController::TryFrame(int64_t tick) {
  const auto frame = frames_.find(tick);
  if (frame == frames_.end()) return;
  const auto obstacle = obstacles_.find(tick);
  if (params_.use_obstacles && !frame->second.rejected && obstacle == obstacles_.end()) return;
  if (await_coordinator_ && obstacle != obstacles_.end() && coordinator_tick_ < tick) return;
  if (obstacle != obstacles_.end()) last_obstacle_ = obstacle->second;
  const int64_t utime = frame->second.utime;
  const double t = static_cast<double>(utime) * 1e-6;
  controllers::VelocityCommand wanted;
  std::string mode;
  if (reference_) {
    // g(t): the reference's own (v, ω), open loop: the leader has no
    // position sensor (no GPS) to close a loop on. Holding a carried object
    // behind it, it holds back on it by its grasp pressure, which the
    // object's squeeze makes up: it keeps g(t)'s pace and curvature
    // (controllers/grasp_pressure.h; DESIGN.md "Controllers").
    wanted = controllers::WithGraspPressure(reference_->At(t).velocity, grasp_offset_);
    mode = t < reference_->Duration() ? "FollowReference" : "ReferenceDone";
  } else {
    controllers::ObstacleReading reading;
    if (last_obstacle_ && last_obstacle_->valid) {
      reading.valid = true;
      reading.nearest = {last_obstacle_->nearest_x, last_obstacle_->nearest_y};
    }
    wanted = controllers::ExploreReactively(reading, controllers::ExplorerParamsFromConfig(scenario_.leader.explorer));
    mode = "Explore";
  }
  const controllers::SaturationReport saturation =
      controllers::SaturateCommand(wanted, limits_, previous_v_, scenario_.run.control_period);
  previous_v_ = saturation.command.v;
  Publish(RobotChannel(1, messages::kCommand), CommandMessage(1, tick, utime, seq_++, saturation));
  commands_.fetch_add(1);
  if (mode != mode_) {
    Publish(RobotChannel(1, messages::kMode), ModeMessage(1, tick, utime, mode, mode_, mode_.empty() ? "initial" : "reference ended", NAN));
    mode_ = mode;
  }
  frames_.erase(frames_.begin(), frames_.upper_bound(tick));
  obstacles_.erase(obstacles_.begin(), obstacles_.upper_bound(tick));
  last_tick_ = tick;
}

void LeaderController::CoordinatorDecided(int64_t tick) {
  Post([this, tick] {
    coordinator_tick_ = std::max(coordinator_tick_, tick);
    TryFrame(tick);
  });
}

// --------------------------------------------------------- coordinator

Coordinator::Coordinator(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario)
    : LiveObject("coordinator", bus, clock),
      scenario_(scenario),
      coordinator_(scenario.formations, scenario.switching.hysteresis) {
  Subscribe<omniform_msgs::obstacle_t>(RobotChannel(1, messages::kObstacle),
                                       [this](const omniform_msgs::obstacle_t& o) { OnObstacle(o); });
  ticks_per_repeat_ = std::max<int64_t>(1, std::llround(1.0 / scenario.run.control_period));
  AddTimer(1000000, [this] {
    if (NowMicros() - last_obstacle_utime_ >= 1000000) PublishFormation(last_tick_);
  });
}

Coordinator::~Coordinator() { Stop(); }

void Coordinator::OnStart() { PublishFormation(0); }

void Coordinator::OnObstacle(const omniform_msgs::obstacle_t& obstacle) {
  last_tick_ = obstacle.tick;
  last_obstacle_utime_ = NowMicros();
  if (!announced_) {
    // The formation in force, again on the run's first frame: a node started
    // before the simulator published it at its start to nobody (no log, no
    // follower node yet), and would otherwise repeat it only a second later.
    announced_ = true;
    PublishFormation(obstacle.tick);
  }
  try {
    const FormationCoordinator::Decision decision =
        coordinator_.Update(static_cast<double>(obstacle.utime) * 1e-6, ObservationOf(obstacle));
    if (decision.changed || obstacle.tick >= next_repeat_tick_) PublishFormation(obstacle.tick);
  } catch (...) {
    if (on_decided_) on_decided_(obstacle.tick);  // robot 1 must not wait for a decision that failed
    throw;
  }
  if (on_decided_) on_decided_(obstacle.tick);
}

void Coordinator::PublishFormation(int64_t tick) {
  next_repeat_tick_ = tick + ticks_per_repeat_;
  const FormationCoordinator::Decision& current = coordinator_.current();
  seq_.store(current.seq);
  Publish(messages::kTeamFormationChannel,
          FormationMessage(scenario_, current.formation, current.seq, tick, NowMicros()));
}

}  // namespace omniform::formation
