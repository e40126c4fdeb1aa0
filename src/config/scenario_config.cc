// Reading a ScenarioConfig: one Read function per struct (here and beside
// each part's header), one line per key. To add a key: a field with its
// default in the struct, one line in its Read function, one row in
// configs/README.md.

#include "omniform/config/scenario_config.h"

#include <stdexcept>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "omniform/config/config_reader.h"

namespace omniform::config {

const RobotConfig& ScenarioConfig::RobotOrThrow(int id) const {
  if (id < 1 || id > static_cast<int>(robots.size())) {
    throw std::invalid_argument("robot " + std::to_string(id) + " is not in '" + name + "' (robots 1.." +
                                std::to_string(robots.size()) + ")");
  }
  return Robot(id);
}
namespace {

ScenarioConfig ReadScenario(const ConfigReader& reader) {
  const ConfigNode root = reader.Root();
  ScenarioConfig c;
  c.source = reader.name();
  c.name = root.String("name", std::filesystem::path(reader.name()).stem().string());
  c.run = ReadRunParams(root.Map("run"));
  RobotConfig robot_defaults;
  robot_defaults.truck = ReadTruckParams(root.Map("truck"));
  robot_defaults.camera = ReadCameraParams(root.Map("camera"));
  robot_defaults.collar = ReadCollarParams(root.Map("collar"));
  for (const ConfigNode& robot : root.RequiredSequence("robots")) {
    c.robots.push_back(ReadRobotConfig(robot, robot_defaults));
  }
  if (root.Has("colors")) {
    for (const ConfigNode& color : root.RequiredSequence("colors")) {
      c.colors.push_back(ReadColorConfig(color));
    }
  } else {
    c.colors = DefaultColors();
  }
  c.formations = ReadFormationsConfig(root.Map("formations"));
  c.gains = ReadGainsParams(root.Map("gains"));
  c.switching = ReadSwitchingParams(root.Map("switching"));
  c.leader = ReadLeaderConfig(root.Map("leader"));
  for (const ConfigNode& o : root.Sequence("obstacles")) c.obstacles.push_back(ReadObstacleConfig(o));
  for (const ConfigNode& o : root.Sequence("objects")) c.objects.push_back(ReadObjectConfig(o));
  c.sensing = ReadSensingParams(root.Map("sensing"));
  for (const ConfigNode& f : root.Sequence("faults")) c.faults.push_back(ReadFaultConfig(f));
  c.estimators = ReadEstimatorConfig(root.Map("estimators"));
  c.vision = ReadVisionConfig(root.Map("vision"));
  c.bridge = ReadBridgeConfig(root.Map("bridge"));
  c.safety = ReadSafetyConfig(root.Map("safety"));
  c.report.settle = root.Map("report").Double("settle_s", c.report.settle, Range::NonNegative());
  return c;
}

ScenarioConfig Load(const ConfigReader& reader) {
  ScenarioConfig config = ReadScenario(reader);
  reader.CheckNoUnknownKeys();
  ValidateScenarioConfig(config);
  std::sort(config.robots.begin(), config.robots.end(),
            [](const RobotConfig& a, const RobotConfig& b) { return a.id < b.id; });
  return config;
}

}  // namespace

const EnumNames<TimeMode>& TimeModeNames() {
  static const EnumNames<TimeMode> kNames = {
      {"lockstep", TimeMode::kLockstep}, {"realtime", TimeMode::kRealtime}, {"fast", TimeMode::kFast}};
  return kNames;
}

RunParams ReadRunParams(const ConfigNode& n) {
  RunParams p;
  p.duration = n.Double("duration_s", p.duration, Range::Positive());
  p.seed = n.Int("seed", p.seed, Range::NonNegative());
  p.control_period = n.Double("control_period_s", p.control_period, Range::OpenClosed(0, 1));
  p.physics_step = n.Double("physics_step_s", p.physics_step, Range::OpenClosed(0, 0.05));
  p.time_mode = n.Enum("time_mode", p.time_mode, TimeModeNames());
  p.lockstep_deadline = n.Double("lockstep_deadline_s", p.lockstep_deadline, Range::Positive());
  p.heartbeat_period = n.Double("heartbeat_period_s", p.heartbeat_period, Range::OpenClosed(0, 10));
  p.teammate_lost_after = n.Double("teammate_lost_after_s", p.teammate_lost_after, Range::Positive());
  p.threads = n.Enum("threads", p.threads, ThreadModeNames());
  p.pool_threads = n.Int("pool_threads", p.pool_threads, Range::Closed(1, 1024));
  return p;
}

const FormationConfig* ScenarioConfig::Formation(const std::string& formation_name) const {
  for (const FormationConfig& formation : formations.shapes) {
    if (formation.name == formation_name) return &formation;
  }
  return nullptr;
}

ScenarioConfig LoadScenarioConfig(const std::string& path) {
  return Load(ConfigReader::FromFile(path));
}

ScenarioConfig LoadScenarioConfigFromString(const std::string& text, const std::string& name) {
  return Load(ConfigReader::FromString(text, name));
}

std::string ToString(TimeMode mode) { return EnumName(mode, TimeModeNames()); }

const EnumNames<ThreadMode>& ThreadModeNames() {
  static const EnumNames<ThreadMode> kNames = {{"per_agent", ThreadMode::kPerAgent}, {"pool", ThreadMode::kPool}};
  return kNames;
}

std::string ToString(ThreadMode mode) { return EnumName(mode, ThreadModeNames()); }

}  // namespace omniform::config
