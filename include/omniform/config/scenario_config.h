#pragma once
// The typed description of one run (DESIGN.md, "Configuration"): filled once
// from a YAML file and validated once, before any thread starts.
//
// Units: metres, seconds, radians, kilograms throughout these structs (the
// YAML spells the unit in each key, angles there are in degrees: `theta_deg`).
// Frames: the world frame is x forward at start, y left, z up, θ
// counter-clockwise from x; a formation frame is the lead robot's body frame.
// Every key, its unit, default and range: configs/README.md.
//
// The parts live in robot_config.h, formation_config.h, leader_config.h,
// world_config.h and estimator_config.h, each with the Read function of its YAML section.

#include <string>
#include <vector>

#include "omniform/config/bridge_config.h"
#include "omniform/config/config_error.h"
#include "omniform/config/estimator_config.h"
#include "omniform/config/formation_config.h"
#include "omniform/config/leader_config.h"
#include "omniform/config/robot_config.h"
#include "omniform/config/safety_config.h"
#include "omniform/config/vision_config.h"
#include "omniform/config/world_config.h"

namespace omniform::config {

// ------------------------------------------------------------------- run

enum class TimeMode {
  kLockstep,  ///< simulator steps when every node's CMD of the tick is in (or the deadline)
  kRealtime,  ///< simulator steps on the wall clock
  kFast,      ///< simulator steps as fast as it can, without waiting for commands
};

/// How a process runs its live objects (DESIGN.md "Live objects").
enum class ThreadMode {
  kPerAgent,  ///< every live object on a thread of its own
  kPool,      ///< the robots' agents share a fixed pool of run.pool_threads workers
};

struct RunParams {
  double duration = 60.0;          ///< [s] simulated length of the run, > 0
  int seed = 1;                    ///< seeds every random source of the run, >= 0
  double control_period = 0.05;    ///< [s] ΔT of the paper (20 Hz); frames come at this rate
  double physics_step = 0.002;     ///< [s] Box2D step; control_period is a multiple of it
  TimeMode time_mode = TimeMode::kLockstep;
  double lockstep_deadline = 1.0;  ///< [s] wall time to wait for a tick's commands
  double heartbeat_period = 0.25;  ///< [s] wall time between a process's R<i>.HEARTBEAT messages
  /// [s] wall time without a robot's heartbeat after which its teammates and
  /// the simulator treat it as lost (noticed within 1.5 s, docs/DESIGN.md); more
  /// than two heartbeat periods.
  double teammate_lost_after = 1.0;
  ThreadMode threads = ThreadMode::kPerAgent;  ///< `threads: per_agent | pool`
  /// Workers of the pool (threads: pool), 1..1024; 0, the default: one per
  /// core (std::thread::hardware_concurrency, at least 1).
  int pool_threads = 0;
};

struct ReportParams {
  double settle = 5.0;  ///< [s] means exclude the first `settle` seconds
};

// -------------------------------------------------------------- scenario

struct ScenarioConfig {
  std::string name;                  ///< the run's name (metrics' "scenario")
  std::string source;                ///< file it was read from (for messages)
  RunParams run;
  std::vector<RobotConfig> robots;   ///< sorted by id: robots[i].id == i + 1
  std::vector<ColorConfig> colors;
  FormationsConfig formations;
  GainsParams gains;
  SwitchingParams switching;
  LeaderConfig leader;
  std::vector<ObstacleConfig> obstacles;
  std::vector<ObjectConfig> objects;
  SensingParams sensing;
  std::vector<FaultConfig> faults;
  EstimatorConfig estimators;
  VisionConfig vision;
  BridgeConfig bridge;               ///< formation_bridge only (optional `bridge` section)
  SafetyConfig safety;               ///< the followers' barrier filter (optional `safety` section)
  ReportParams report;

  /// The robot with this id (1..n); precondition: it exists.
  const RobotConfig& Robot(int id) const { return robots.at(static_cast<std::size_t>(id - 1)); }
  /// The same, or std::invalid_argument naming the scenario and its ids
  /// (for a robot number that comes from a command line or a caller).
  const RobotConfig& RobotOrThrow(int id) const;
  /// The formation of this name, or nullptr.
  const FormationConfig* Formation(const std::string& formation_name) const;
};

/// Reads, checks and validates a scenario file. Throws ConfigError (see
/// config_error.h) for a missing file, a syntax error, a missing, unknown,
/// wrongly typed or out-of-range key, or a failed ValidateScenarioConfig.
ScenarioConfig LoadScenarioConfig(const std::string& path);

/// As LoadScenarioConfig, from text; `name` stands for the file in messages.
ScenarioConfig LoadScenarioConfigFromString(const std::string& text, const std::string& name);

/// The cross-key checks: r1 < r2, δ_o < δ_safe, robot ids 1..n unique and
/// contiguous, at most kMaxColors colours with distinct names, robots' collar
/// colours defined and distinct (a collar's two bands different, no two
/// robots with the same band pair, no colour both a single collar and a
/// band, exactly one of color / collar_bands), control graphs well formed, faults on
/// existing robots, control_period a multiple of physics_step, … Throws
/// ConfigError naming config.source and the key path. Also for configs built
/// in code.
void ValidateScenarioConfig(const ScenarioConfig& config);

/// Reads the `run` map.
RunParams ReadRunParams(const ConfigNode& node);
/// YAML spellings: lockstep, realtime, fast.
const EnumNames<TimeMode>& TimeModeNames();
std::string ToString(TimeMode mode);
/// YAML spellings: per_agent, pool.
const EnumNames<ThreadMode>& ThreadModeNames();
std::string ToString(ThreadMode mode);

}  // namespace omniform::config
