#include "omniform/estimators/leader_observer.h"

#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/grasp_pressure.h"
#include "omniform/estimators/angles.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>


namespace omniform::estimators {
namespace {

// 3.2 s of commands at 20 Hz: far more than one frame interval needs.
constexpr size_t kMaxCommands = 64;
// Leaders' frames kept for own frames still to come: 3.2 s at 20 Hz, far
// more than a tick's order of arrival can put between them.
constexpr size_t kMaxLeaderFrames = 64;

int64_t Micros(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }

LeaderObserverParams Validated(LeaderObserverParams params) {
  params.Validate();
  return params;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("LeaderObserverParams." + what);
}

// The detection of `leader` in the frame, the best quality if several; nullptr if none.
const omniform_msgs::detection_t* DetectionOf(const omniform_msgs::detections_t& frame, int leader) {
  const omniform_msgs::detection_t* best = nullptr;
  for (const omniform_msgs::detection_t& d : frame.detections) {
    if (d.teammate != leader) continue;
    if (best == nullptr || d.quality > best->quality) best = &d;
  }
  return best;
}

RangeBearing RangeBearingOf(const omniform_msgs::detection_t& d) {
  return {d.range, d.bearing, d.range_sigma, d.bearing_sigma};
}

// The leader's detection for its filter (header comment): of several
// candidates, the one nearest the filter's state (smallest νᵀS⁻¹ν); the
// best quality when the filter has no state to judge by.
const omniform_msgs::detection_t* TrackedDetectionOf(const omniform_msgs::detections_t& frame, int leader,
                                                     const LeaderEkf& filter) {
  const omniform_msgs::detection_t* nearest = nullptr;
  double nearest_distance = std::numeric_limits<double>::infinity();
  for (const omniform_msgs::detection_t& d : frame.detections) {
    if (d.teammate != leader) continue;
    const double distance = filter.SquaredMahalanobis(RangeBearingOf(d));
    if (distance < nearest_distance) {
      nearest = &d;
      nearest_distance = distance;
    }
  }
  return nearest != nullptr ? nearest : DetectionOf(frame, leader);
}

}  // namespace

void LeaderObserverParams::Validate() const {
  Require(follower >= 1, "follower = " + std::to_string(follower) + ": expected a robot id >= 1");
  Require(!leaders.empty(), "leaders: expected at least one leader");
  std::set<int> seen;
  for (int leader : leaders) {
    Require(leader >= 1 && leader != follower,
            "leaders: " + std::to_string(leader) + " is not a robot id >= 1 other than the follower " +
                std::to_string(follower));
    Require(seen.insert(leader).second, "leaders: " + std::to_string(leader) + " appears twice");
  }
  Require(std::isfinite(stale_input_age) && stale_input_age > 0,
          "stale_input_age = " + std::to_string(stale_input_age) + ": expected a finite value > 0 [s]");
  Require(std::isfinite(stall_period) && stall_period > 0,
          "stall_period = " + std::to_string(stall_period) + ": expected a finite value > 0 [s]");
  if (follower_truck) controllers::ValidateTruckLimits(*follower_truck);
  Require(leader_trucks.empty() || leader_trucks.size() == leaders.size(),
          "leader_trucks: " + std::to_string(leader_trucks.size()) + " entries for " +
              std::to_string(leaders.size()) + " leaders: expected none or one a leader");
  for (const controllers::TruckLimits& truck : leader_trucks) controllers::ValidateTruckLimits(truck);
  Require(leader_grasp_offsets.empty() || leader_grasp_offsets.size() == leaders.size(),
          "leader_grasp_offsets: " + std::to_string(leader_grasp_offsets.size()) + " entries for " +
              std::to_string(leaders.size()) + " leaders: expected none or one a leader");
  for (double offset : leader_grasp_offsets) {
    Require(std::isfinite(offset),
            "leader_grasp_offsets: " + std::to_string(offset) + ": expected finite values [m/s]");
  }
  Require(std::isfinite(leader_command_speed_sigma) && leader_command_speed_sigma > 0,
          "leader_command_speed_sigma = " + std::to_string(leader_command_speed_sigma) +
              ": expected a finite value > 0 [m/s]");
  Require(std::isfinite(leader_command_turn_rate_sigma) && leader_command_turn_rate_sigma > 0,
          "leader_command_turn_rate_sigma = " + std::to_string(leader_command_turn_rate_sigma) +
              ": expected a finite value > 0 [rad/s]");
  ekf.Validate();
}

LeaderObserver::LeaderObserver(agents::Bus& bus, agents::Clock& clock, LeaderObserverParams params)
    : LiveObject("leader_observer", bus, clock),
      params_(Validated(std::move(params))),
      commands_(Micros(params_.stale_input_age), kMaxCommands),
      liveness_({std::llround(params_.teammate_lost_after * 1e6), /*lost_if_never_heard=*/true}) {
  estimate_channel_ = messages::RobotChannel(params_.follower, messages::kLeaderEstimate);
  stale_age_us_ = Micros(params_.stale_input_age);
  filters_.assign(params_.leaders.size(), LeaderEkf(params_.ekf));
  if (params_.follower_truck) motion_.emplace(*params_.follower_truck);
  Subscribe<omniform_msgs::detections_t>(
      messages::RobotChannel(params_.follower, messages::kDetections),
      [this](const omniform_msgs::detections_t& d) { OnDetections(d); });
  Subscribe<omniform_msgs::command_t>(messages::RobotChannel(params_.follower, messages::kCommand),
                                      [this](const omniform_msgs::command_t& c) { OnCommand(c); });
  AddTimer(std::max<int64_t>(1, Micros(params_.stall_period)), [this] { OnStallTimer(); });
  if (params_.use_leader_commands) {
    for (size_t i = 0; i < params_.leaders.size(); ++i) {
      leader_commands_.emplace_back(Micros(params_.stale_input_age), kMaxCommands);
      leader_motion_.emplace_back();
      leader_feed_forward_.emplace_back();
      if (!params_.leader_trucks.empty()) leader_motion_.back().emplace(params_.leader_trucks[i]);
      Subscribe<omniform_msgs::command_t>(messages::RobotChannel(params_.leaders[i], messages::kCommand),
                                          [this, i](const omniform_msgs::command_t& c) { OnLeaderCommand(i, c); });
    }
  }
  if (params_.use_leader_detections) {
    for (int leader : params_.leaders) {
      Subscribe<omniform_msgs::detections_t>(
          messages::RobotChannel(leader, messages::kDetections),
          [this, leader](const omniform_msgs::detections_t& d) { OnLeaderDetections(leader, d); });
      if (params_.wall_clock != nullptr && params_.teammate_lost_after > 0) {
        Subscribe<omniform_msgs::heartbeat_t>(
            messages::RobotChannel(leader, messages::kHeartbeat), [this, leader](const omniform_msgs::heartbeat_t& h) {
              liveness_.Heard(leader, params_.wall_clock->NowMicros(),
                              h.state == omniform_msgs::heartbeat_t::STATE_STOPPING);
            });
      }
    }
  }
}

void LeaderObserver::OnStart() {
  if (params_.wall_clock != nullptr) liveness_.Start(params_.wall_clock->NowMicros());
}

bool LeaderObserver::LeaderLost(int leader) const {
  if (params_.wall_clock == nullptr || !(params_.teammate_lost_after > 0)) return false;
  return liveness_.Lost(leader, params_.wall_clock->NowMicros());
}

void LeaderObserver::OnLeaderDetections(int leader, const omniform_msgs::detections_t& frame) {
  if (frame.robot != leader) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.foreign_messages;
    return;
  }
  if (frame.tick <= fused_tick_) return;  // its frame of ours was fused without it
  leader_frames_[frame.tick][leader] = frame;
  // Leaders' frames of ticks we shall never see: bounded by the newest ones.
  while (leader_frames_.size() > kMaxLeaderFrames) leader_frames_.erase(leader_frames_.begin());
  FusePending(false);
}

void LeaderObserver::FusePending(bool force) {
  while (!pending_own_.empty()) {
    const auto own = pending_own_.begin();
    const int64_t tick = own->first;
    const bool superseded = pending_own_.size() > 1;
    const auto leaders_in = leader_frames_.find(tick);
    bool complete = true, all_in = true;
    for (int leader : params_.leaders) {
      const bool in = leaders_in != leader_frames_.end() && leaders_in->second.count(leader) != 0;
      all_in = all_in && in;
      if (!in && !LeaderLost(leader)) complete = false;
    }
    if (!complete && !superseded && !force) return;
    if (!all_in) {
      std::lock_guard lock(stats_mutex_);
      ++stats_.leader_frames_missing;
    }
    const omniform_msgs::detections_t frame = std::move(own->second);
    pending_own_.erase(own);
    std::map<int, omniform_msgs::detections_t> leaders;
    if (leaders_in != leader_frames_.end()) leaders = std::move(leaders_in->second);
    leader_frames_.erase(leader_frames_.begin(), leader_frames_.upper_bound(tick));
    fused_tick_ = tick;
    last_frame_utime_ = frame.utime;
    last_tick_ = frame.tick;
    StepTo(frame.utime, frame.tick, frame.frame_rejected ? nullptr : &frame, &leaders);
  }
}

LeaderObserver::~LeaderObserver() { Stop(); }

LeaderObserver::Stats LeaderObserver::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void LeaderObserver::OnCommand(const omniform_msgs::command_t& message) {
  FileCommand(params_.follower, message, &commands_);
}

void LeaderObserver::OnLeaderCommand(size_t leader_index, const omniform_msgs::command_t& message) {
  FileCommand(params_.leaders[leader_index], message, &leader_commands_[leader_index]);
}

void LeaderObserver::FileCommand(int robot, const omniform_msgs::command_t& message, CommandHistory* history) {
  if (message.robot != robot) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.foreign_messages;
    return;
  }
  if (!std::isfinite(message.v) || !std::isfinite(message.omega)) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.invalid_commands;
    return;
  }
  history->Add(message.utime, {message.v, message.omega});
  // Those before the one in force at the filters' time are no longer needed.
  if (has_time_) history->ForgetBefore(filter_utime_);
}

std::optional<FollowerCommand> LeaderObserver::LeaderVelocity(size_t leader_index, int64_t from, int64_t to) {
  CommandHistory& history = leader_commands_[leader_index];
  std::optional<FollowerMotionModel>& model = leader_motion_[leader_index];
  CommandPieces pieces;
  if (to > from) {
    pieces = history.Pieces(from, to);
  } else {
    pieces.emplace_back(0.0, history.At(to));
  }
  leader_feed_forward_[leader_index].reset();
  if (pieces.empty()) return std::nullopt;
  FollowerCommand velocity = pieces.back().second;
  if (model) {
    for (const auto& [duration, command] : pieces) velocity = model->Executed(command, duration);
  }
  // The lag undone (header comment): v(t_k) − the interval's mean v, and
  // τ_j v̇(t_k), v̇ = (c − v)/τ_i within ±a_max as the drive integrates it.
  FollowerCommand lead;
  if (model && params_.compensate_truck_lag && params_.follower_truck) {
    const controllers::TruckLimits& truck = params_.leader_trucks[leader_index];
    const FollowerCommand& command = pieces.back().second;
    const double target = std::clamp(command.v, -truck.max_speed, truck.max_speed);
    const double acceleration =
        truck.velocity_time_constant > 0.0
            ? std::clamp((target - model->speed()) / truck.velocity_time_constant, -truck.max_acceleration,
                         truck.max_acceleration)
            : 0.0;
    lead.v = model->speed() - velocity.v + params_.follower_truck->velocity_time_constant * acceleration;
    lead.omega = controllers::CarLikeTruck::CurvatureForCommand({command.v, command.omega}, truck) * lead.v;
  }
  if (leader_index < params_.leader_grasp_offsets.size()) {
    const controllers::VelocityCommand pace =
        controllers::GraspPace({velocity.v, velocity.omega}, params_.leader_grasp_offsets[leader_index]);
    velocity.v = pace.v;
    velocity.omega = pace.omega;
  }
  if (params_.compensate_truck_lag && params_.follower_truck && model) {
    leader_feed_forward_[leader_index] = FollowerCommand{velocity.v + lead.v, velocity.omega + lead.omega};
  }
  return velocity;
}

void LeaderObserver::OnDetections(const omniform_msgs::detections_t& frame) {
  {
    std::lock_guard lock(stats_mutex_);
    if (frame.robot != params_.follower) {
      ++stats_.foreign_messages;
      return;
    }
    const bool behind = has_time_ && (frame.utime <= last_frame_utime_ || frame.utime < filter_utime_);
    const bool too_old = NowMicros() - frame.utime > stale_age_us_;
    if (behind || too_old) {
      ++stats_.stale_frames;
      return;
    }
    ++stats_.frames;
    if (frame.frame_rejected) ++stats_.frames_rejected;
  }
  if (params_.use_leader_detections) {
    pending_own_[frame.tick] = frame;
    FusePending(false);
    return;
  }
  last_frame_utime_ = frame.utime;
  last_tick_ = frame.tick;
  StepTo(frame.utime, frame.tick, frame.frame_rejected ? nullptr : &frame);
}

void LeaderObserver::OnStallTimer() {
  const int64_t now = NowMicros();
  // A frame still waiting for a leader's once the run's clock has moved a
  // stale age past it: fused without it (the leader is late or gone).
  if (!pending_own_.empty() && now - pending_own_.begin()->second.utime >= stale_age_us_) FusePending(true);
  if (!has_time_ || now - last_frame_utime_ < stale_age_us_ || now <= filter_utime_) return;
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.stall_predictions;
  }
  StepTo(now, last_tick_, nullptr);
}

void LeaderObserver::StepTo(int64_t utime, int64_t tick, const omniform_msgs::detections_t* frame,
                            const std::map<int, omniform_msgs::detections_t>* leader_frames) {
  std::vector<std::pair<double, FollowerCommand>> pieces;
  if (has_time_ && utime > filter_utime_) {
    pieces = commands_.Pieces(filter_utime_, utime);
  } else {
    pieces.emplace_back(0.0, commands_.At(utime));  // first frame, or at the filters' time
  }
  const int64_t from_utime = has_time_ ? filter_utime_ : utime;
  has_time_ = true;
  filter_utime_ = utime;
  if (motion_) {
    for (auto& [duration, command] : pieces) command = motion_->Executed(command, duration);
  }
  for (size_t i = 0; i < filters_.size(); ++i) {
    LeaderEkf& filter = filters_[i];
    RangeBearing measurement;
    const omniform_msgs::detection_t* detection =
        frame != nullptr ? TrackedDetectionOf(*frame, params_.leaders[i], filter) : nullptr;
    if (detection != nullptr) measurement = RangeBearingOf(*detection);
    // The leader's bearing of us in the same tick: φ = β_ij − β_ji + π.
    std::optional<HeadingMeasurement> heading;
    if (detection != nullptr && leader_frames != nullptr) {
      const auto leader_frame = leader_frames->find(params_.leaders[i]);
      if (leader_frame != leader_frames->end() && !leader_frame->second.frame_rejected) {
        const omniform_msgs::detection_t* of_us = DetectionOf(leader_frame->second, params_.follower);
        if (of_us != nullptr) {
          HeadingMeasurement measured;
          measured.relative_heading = WrapAngle(detection->bearing - of_us->bearing + kPi);
          measured.sigma = std::hypot(detection->bearing_sigma, of_us->bearing_sigma);
          heading = measured;
        }
      }
    }
    if (heading) {
      std::lock_guard lock(stats_mutex_);
      ++stats_.headings;
    }
    // The leader's velocity over the interval about to be predicted (header
    // comment): fused first, so that the prediction moves the leader as it
    // was commanded to move in [t_{k−1}, t_k]; again after a
    // (re-)initialization, which puts v_i, ω_i back at their prior.
    std::optional<LeaderVelocityMeasurement> leader_velocity;
    if (params_.use_leader_commands) {
      if (const std::optional<FollowerCommand> velocity = LeaderVelocity(i, from_utime, utime)) {
        leader_velocity = LeaderVelocityMeasurement{velocity->v, velocity->omega, params_.leader_command_speed_sigma,
                                                    params_.leader_command_turn_rate_sigma};
      }
    }
    const auto fuse_leader_velocity = [&] {
      if (leader_velocity && filter.UpdateLeaderVelocity(*leader_velocity) == MeasurementOutcome::kAccepted) {
        std::lock_guard lock(stats_mutex_);
        ++stats_.leader_velocities;
      }
    };
    fuse_leader_velocity();
    bool initialized = false;
    for (size_t k = 0; k < pieces.size(); ++k) {
      const bool last = k + 1 == pieces.size();
      const LeaderEkfStep report =
          filter.Step(pieces[k].first, pieces[k].second, last && detection != nullptr ? &measurement : nullptr,
                      last && heading ? &*heading : nullptr);
      initialized = initialized || report.measurement == MeasurementOutcome::kInitialized ||
                    report.measurement == MeasurementOutcome::kReinitialized || report.reset_by_guard;
    }
    if (initialized) fuse_leader_velocity();
    PublishEstimate(static_cast<int>(i), utime, tick);
  }
}

void LeaderObserver::PublishEstimate(int leader_index, int64_t utime, int64_t tick) {
  const LeaderEkf& filter = filters_[static_cast<size_t>(leader_index)];
  omniform_msgs::leader_estimate_t estimate{};
  estimate.utime = utime;
  estimate.robot = params_.follower;
  estimate.leader = params_.leaders[static_cast<size_t>(leader_index)];
  estimate.tick = tick;
  estimate.status = static_cast<int8_t>(filter.track());
  const LeaderEkf::Vector& x = filter.mean();
  estimate.rho = x(LeaderEkf::kRho);
  estimate.beta = x(LeaderEkf::kBeta);
  estimate.relative_heading = x(LeaderEkf::kRelativeHeading);
  estimate.leader_v = x(LeaderEkf::kLeaderSpeed);
  estimate.leader_omega = x(LeaderEkf::kLeaderTurnRate);
  if (params_.use_leader_commands) {
    if (const std::optional<FollowerCommand>& fed = leader_feed_forward_[static_cast<size_t>(leader_index)]) {
      estimate.leader_v = fed->v;
      estimate.leader_omega = fed->omega;
    }
  }
  estimate.seconds_since_measurement = filter.seconds_since_measurement();
  estimate.state_size = LeaderEkf::kStateSize;
  estimate.state.assign(x.data(), x.data() + LeaderEkf::kStateSize);
  estimate.covariance.assign(LeaderEkf::kStateSize, std::vector<double>(LeaderEkf::kStateSize));
  for (int r = 0; r < LeaderEkf::kStateSize; ++r) {
    for (int c = 0; c < LeaderEkf::kStateSize; ++c) {
      estimate.covariance[static_cast<size_t>(r)][static_cast<size_t>(c)] = filter.covariance()(r, c);
    }
  }
  if (Publish(estimate_channel_, estimate)) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.published;
  }
}

}  // namespace omniform::estimators
