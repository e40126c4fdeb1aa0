#include "omniform/nodes/robot_node.h"

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "omniform/agents/heartbeat_agent.h"
#include "omniform/estimators/estimator_config_adapters.h"
#include "omniform/estimators/leader_observer.h"
#include "omniform/estimators/team_leader_estimates.h"
#include "omniform/estimators/team_localizer_agent.h"
#include "omniform/estimators/team_observations.h"
#include "omniform/formation/controller_agents.h"
#include "omniform/vision/color_blob_extractor.h"
#include "omniform/vision/edge_obstacle_detector.h"

namespace omniform::nodes {

RobotNode::RobotNode(agents::Bus& bus, agents::Clock& run_clock, agents::Clock& wall_clock,
                     const config::ScenarioConfig& scenario, int robot, RobotNodeOptions options)
    : robot_(robot) {
  scenario.RobotOrThrow(robot);
  formation::ControllerAgentParams control;
  control.use_obstacles = options.use_obstacles;
  if (options.watch_teammates) {
    control.wall_clock = &wall_clock;
    control.teammate_lost_after = scenario.run.teammate_lost_after;
  }
  // estimators.controller_input: team_localizer — robot 1's node turns
  // TEAM.POSE into every follower's leader estimates; no follower runs its EKF.
  const bool centralized = scenario.estimators.controller_input == config::ControllerInput::kTeamLocalizer;
  if (centralized) control.estimate_source = 1;
  if (robot == 1) {
    auto leader = std::make_unique<formation::LeaderController>(bus, run_clock, scenario, control);
    auto coordinator = std::make_unique<formation::Coordinator>(bus, run_clock, scenario);
    // Robot 1's command of a frame waits for the coordinator's decision on
    // it: formation switches land on the same frame in every run.
    if (control.use_obstacles) {
      leader->AwaitCoordinator();
      formation::LeaderController* answering = leader.get();
      coordinator->OnDecided([answering](int64_t tick) { answering->CoordinatorDecided(tick); });
    }
    agents_.push_back(std::move(leader));
    agents_.push_back(std::move(coordinator));
    if (centralized) {
      // Every follower's leader estimates, from TEAM.POSE (consumer first).
      std::map<int, std::set<int>> leaders;
      for (int follower = 2; follower <= static_cast<int>(scenario.robots.size()); ++follower) {
        const std::vector<int> of = estimators::LeadersOf(scenario, follower);
        if (!of.empty()) leaders[follower] = std::set<int>(of.begin(), of.end());
      }
      agents_.push_back(std::make_unique<estimators::TeamLeaderEstimates>(bus, run_clock, std::move(leaders)));
    }
    // The localizer of §V-B solves teams of 2..kMaxTeamSize; a larger team
    // whose followers use their own observers runs without it.
    const bool localizable = scenario.robots.size() <= static_cast<std::size_t>(estimators::kMaxTeamSize);
    if (((options.team_localizer && localizable) || centralized) && scenario.robots.size() >= 2) {
      agents_.push_back(std::make_unique<estimators::TeamLocalizerAgent>(
          bus, run_clock, estimators::TeamLocalizerAgentParamsFromConfig(scenario)));
    }
  } else {
    const std::vector<int> leaders = estimators::LeadersOf(scenario, robot);
    agents_.push_back(std::make_unique<formation::FollowerController>(
        bus, run_clock, scenario, robot, std::set<int>(leaders.begin(), leaders.end()), control));
  }
  if (robot != 1 && !centralized) {
    estimators::LeaderObserverParams observer = estimators::LeaderObserverParamsFromConfig(scenario, robot);
    if (options.watch_teammates) {
      // A leader's process lost is not waited for (its detections never come).
      observer.wall_clock = &wall_clock;
      observer.teammate_lost_after = scenario.run.teammate_lost_after;
    }
    agents_.push_back(std::make_unique<estimators::LeaderObserver>(bus, run_clock, std::move(observer)));
  }
  // The extractor perceives each frame once (decode, corruption check,
  // segmentation) and shares it with the obstacle detector. Geometric
  // sensing: the simulator publishes the detections and obstacle readings
  // itself (sim::GeometricSensor), and no frame comes.
  if (scenario.sensing.mode == config::SensingMode::kRendered) {
    auto extractor = std::make_unique<vision::ColorBlobExtractor>(bus, run_clock, scenario, robot);
    if (options.use_obstacles) {
      auto obstacles = std::make_unique<vision::EdgeObstacleDetector>(
          bus, run_clock, scenario, robot, vision::ObstacleDetectorParamsFromConfig(scenario.vision),
          vision::TeammateDetectorParams{}, vision::CorruptFrameParams{}, vision::FrameSource::kExtractor);
      extractor->ShareFramesWith(*obstacles);
      agents_.push_back(std::move(obstacles));
    }
    agents_.push_back(std::move(extractor));
  }
  agents_.push_back(std::make_unique<agents::HeartbeatAgent>(
      bus, wall_clock, run_clock, robot, "formation_node", std::llround(scenario.run.heartbeat_period * 1e6)));
  for (auto& agent : agents_) agent->RunOn(options.executor);
}

RobotNode::~RobotNode() { Stop(); }

void RobotNode::Start() {
  for (auto& agent : agents_) agent->Start();
}

void RobotNode::Stop() {
  for (auto it = agents_.rbegin(); it != agents_.rend(); ++it) (*it)->Stop();
}

bool RobotNode::Drain(std::chrono::steady_clock::time_point deadline) {
  bool all = true;
  for (auto it = agents_.rbegin(); it != agents_.rend(); ++it) all = (*it)->Drain(deadline) && all;
  return all;
}

std::vector<std::string> RobotNode::AgentNames() const {
  std::vector<std::string> names;
  for (const auto& agent : agents_) names.push_back(agent->name());
  return names;
}

uint64_t RobotNode::HandlerErrors() const {
  uint64_t errors = 0;
  for (const auto& agent : agents_) errors += agent->handler_errors();
  return errors;
}

}  // namespace omniform::nodes
