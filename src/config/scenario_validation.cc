// ValidateScenarioConfig: the checks that involve more than one key. Ranges of
// single keys are checked while reading (scenario_config.cc). Key paths are
// rebuilt from vector indices, which follow the file's order.

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "omniform/config/control_graph_rules.h"
#include "omniform/config/scenario_config.h"

namespace omniform::config {
namespace {

constexpr double kGeometryTolerance = 1e-9;  // [m] or [m²]
constexpr double kMinCollarToViewpoint = 0.02;  // [m] below it, range from the image is ill-posed
// The end of a repeated-identity error: how a larger team is configured.
constexpr const char* kBeyondCollars =
    "; rendered vision tells at most 56 robots apart (two-band collars of the 8 colours); with "
    "sensing.mode: geometric teammates are known by robot id and collars may repeat";

std::string Number(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

std::string Indexed(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

class Validator {
 public:
  explicit Validator(const ScenarioConfig& config) : c_(config) {}

  void Run() {
    CheckRun();
    CheckSwitching();
    CheckColors();
    CheckRobots();
    CheckFormations();
    CheckLeader();
    CheckObstacles();
    CheckFaults();
  }

 private:
  [[noreturn]] void Fail(const std::string& path, const std::string& detail) const {
    throw ConfigError(c_.source, path, detail);
  }
  int RobotCount() const { return static_cast<int>(c_.robots.size()); }
  std::string IdRange() const { return "1.." + std::to_string(RobotCount()); }
  void CheckRobotId(const std::string& path, int id) const {
    if (id < 1 || id > RobotCount()) {
      Fail(path, "expected an existing robot id in " + IdRange() + ", got " + std::to_string(id));
    }
  }

  void CheckRun() const {
    const double ratio = c_.run.control_period / c_.run.physics_step;
    if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
      Fail("run.control_period_s", "expected a whole multiple of run.physics_step_s (" +
                                       Number(c_.run.physics_step) + "), got " +
                                       Number(c_.run.control_period));
    }
    // One late heartbeat must not make a live robot lost.
    if (!(c_.run.teammate_lost_after > 2 * c_.run.heartbeat_period)) {
      Fail("run.teammate_lost_after_s", "expected more than 2 x run.heartbeat_period_s (" +
                                            Number(2 * c_.run.heartbeat_period) + "), got " +
                                            Number(c_.run.teammate_lost_after));
    }
  }

  void CheckSwitching() const {
    const SwitchingParams& s = c_.switching;
    if (!(s.r1 < s.r2)) {
      Fail("switching.r1_m", "expected r1_m < r2_m (" + Number(s.r2) + "), got " + Number(s.r1));
    }
    if (!(s.delta_o < s.delta_safe)) {
      Fail("switching.delta_o_m", "expected delta_o_m < delta_safe_m (" + Number(s.delta_safe) +
                                      "), got " + Number(s.delta_o));
    }
    // The passing place clears SD_oC's region (formation/pass_clearance.h).
    if (s.pass_clearance > 0.0 && !(s.pass_clearance > s.delta_safe)) {
      Fail("switching.pass_clearance_m", "expected 0 (off) or above delta_safe_m (" + Number(s.delta_safe) +
                                             "), got " + Number(s.pass_clearance));
    }
  }

  void CheckColors() {
    if (c_.colors.size() > static_cast<std::size_t>(kMaxColors)) {
      Fail("colors", "expected at most " + std::to_string(kMaxColors) +
                         " colours (the segmenter's limit), got " + std::to_string(c_.colors.size()));
    }
    for (std::size_t i = 0; i < c_.colors.size(); ++i) {
      const ColorConfig& color = c_.colors[i];
      const std::string path = Indexed("colors", i);
      if (color.name.empty()) Fail(path + ".name", "expected a non-empty name");
      if (!color_index_.emplace(color.name, i).second) {
        Fail(path + ".name", "expected distinct colour names, got \"" + color.name +
                                 "\" again (also " + Indexed("colors", color_index_[color.name]) +
                                 ")");
      }
      const std::pair<const char*, std::array<int, 2>> channels[] = {
          {"y", color.y}, {"u", color.u}, {"v", color.v}};
      for (const auto& [channel, interval] : channels) {
        if (interval[0] > interval[1]) {
          Fail(path + "." + channel, "expected [min, max] with min <= max, got [" +
                                         std::to_string(interval[0]) + ", " +
                                         std::to_string(interval[1]) + "]");
        }
      }
    }
  }

  void CheckRobots() const {
    std::map<int, std::size_t> by_id;
    std::map<std::string, std::size_t> by_color;
    std::map<std::vector<std::string>, std::size_t> by_bands;
    std::map<std::string, std::size_t> band_wearer;  // a colour worn as a band, by the first robot that does
    std::string known_colors;
    for (const auto& entry : color_index_) known_colors += (known_colors.empty() ? "" : "|") + entry.first;
    // Rendered vision tells teammates apart by their collars alone, so every
    // identity (a colour, or an ordered pair of bands) is one robot's, and a
    // colour is a single collar or a band, not both (DESIGN.md "Vision"):
    // s single collars leave (8 - s)(7 - s) two-band ones, at most 56
    // robots (all two-band) with the segmenter's 8 colours. Geometric sensing
    // reports teammates by robot id from the truth (DESIGN.md "Geometric
    // sensing"): the collars must still be well formed and in the palette
    // (they are drawn and logged), but may repeat, and a team may be larger.
    const bool identified_by_collar = c_.sensing.mode != SensingMode::kGeometric;
    for (std::size_t i = 0; i < c_.robots.size(); ++i) {
      const RobotConfig& robot = c_.robots[i];
      const std::string path = Indexed("robots", i);
      if (robot.id < 1 || robot.id > RobotCount()) {
        Fail(path + ".id", "expected an id in " + IdRange() +
                               " (ids are 1..n for n robots, 1 the leader), got " +
                               std::to_string(robot.id));
      }
      if (!by_id.emplace(robot.id, i).second) {
        Fail(path + ".id", "expected unique ids, got " + std::to_string(robot.id) + " again (also " +
                               Indexed("robots", by_id.at(robot.id)) + ")");
      }
      if (robot.HasTwoBandCollar()) {
        CheckTwoBandCollar(path, i, known_colors, &by_bands, &band_wearer);
      } else {
        if (color_index_.count(robot.color) == 0) {
          Fail(path + ".color", "expected one of the colors (" + known_colors + "), got \"" +
                                    robot.color + "\"");
        }
        if (identified_by_collar && !by_color.emplace(robot.color, i).second) {
          Fail(path + ".color", "expected distinct collar colours (teammates are told apart by "
                                "colour), got \"" + robot.color + "\" again (also " +
                                    Indexed("robots", by_color.at(robot.color)) + ")" + kBeyondCollars);
        }
      }
      for (const RobotConfig& observer : c_.robots) {
        if (&observer != &robot &&
            std::abs(observer.camera.mount_height - robot.collar.height) < kMinCollarToViewpoint) {
          Fail(path + ".collar.height_m",
               "expected a collar height at least " + Number(kMinCollarToViewpoint) +
                   " m from the cameras' mount_height_m (" + Number(observer.camera.mount_height) +
                   ") so that range follows from the image, got " + Number(robot.collar.height));
        }
      }
    }
    // A colour is a single collar or a band, not both: one band seen alone
    // (its partner hidden) could not be told from the single collar.
    if (!identified_by_collar) return;
    for (const auto& [color, i] : by_color) {
      const auto band = band_wearer.find(color);
      if (band == band_wearer.end()) continue;
      const std::size_t first = std::min(i, band->second), second = std::max(i, band->second);
      const bool second_is_single = second == i;
      Fail(Indexed("robots", second) + (second_is_single ? ".color" : ".collar_bands"),
           "expected a colour that is no other robot's " +
               std::string(second_is_single ? "collar band" : "single collar") + ", got \"" + color + "\" (" +
               Indexed("robots", first) + (second_is_single ? " wears it as a band" : " wears it alone") +
               "; a band seen without its partner could not be told from the single collar)");
    }
  }

  // robots[i] has a two-band collar: both bands in the palette, different,
  // and the ordered pair no other robot's.
  void CheckTwoBandCollar(const std::string& path, std::size_t i, const std::string& known_colors,
                          std::map<std::vector<std::string>, std::size_t>* by_bands,
                          std::map<std::string, std::size_t>* band_wearer) const {
    const RobotConfig& robot = c_.robots[i];
    if (!robot.color.empty()) {
      Fail(path + ".collar_bands", "expected either color (a single-colour collar) or collar_bands (a two-band "
                                   "collar), not both");
    }
    if (robot.collar_bands.size() != 2) {
      Fail(path + ".collar_bands", "expected [upper, lower], 2 colour names, got " +
                                       std::to_string(robot.collar_bands.size()));
    }
    for (std::size_t b = 0; b < 2; ++b) {
      if (color_index_.count(robot.collar_bands[b]) == 0) {
        Fail(Indexed(path + ".collar_bands", b), "expected one of the colors (" + known_colors + "), got \"" +
                                                     robot.collar_bands[b] + "\"");
      }
    }
    if (robot.collar_bands[0] == robot.collar_bands[1]) {
      Fail(path + ".collar_bands", "expected two different colours (upper, lower), got \"" +
                                       robot.collar_bands[0] + "\" twice (a one-colour collar is `color`)");
    }
    if (c_.sensing.mode != SensingMode::kGeometric && !by_bands->emplace(robot.collar_bands, i).second) {
      Fail(path + ".collar_bands", "expected distinct collar identities (teammates are told apart by their "
                                   "collars), got " + robot.CollarIdentity() + " again (also " +
                                       Indexed("robots", by_bands->at(robot.collar_bands)) + ")" + kBeyondCollars);
    }
    for (const std::string& band : robot.collar_bands) band_wearer->emplace(band, i);
  }

  void CheckFormations() const {
    const FormationsConfig& f = c_.formations;
    if (RobotCount() >= 2 && f.shapes.empty()) {
      Fail("formations.shapes", "required for 2 or more robots (expected at least one formation)");
    }
    std::string names;
    std::set<std::string> seen;
    for (std::size_t k = 0; k < f.shapes.size(); ++k) {
      const std::string path = Indexed("formations.shapes", k);
      if (!seen.insert(f.shapes[k].name).second) {
        Fail(path + ".name", "expected distinct formation names, got \"" + f.shapes[k].name + "\" again");
      }
      names += (names.empty() ? "" : "|") + f.shapes[k].name;
      CheckFormation(path, f.shapes[k]);
    }
    if (!f.shapes.empty() && seen.count(f.initial) == 0) {
      Fail("formations.initial", "expected one of " + names + ", got \"" + f.initial + "\"");
    }
    if (!f.on_obstacle.empty() && seen.count(f.on_obstacle) == 0) {
      Fail("formations.on_obstacle", "expected one of " + names + ", got \"" + f.on_obstacle + "\"");
    }
  }

  void CheckFormation(const std::string& path, const FormationConfig& formation) const {
    std::map<int, std::array<double, 2>> where;
    for (std::size_t p = 0; p < formation.shape.size(); ++p) {
      const ShapePoint& point = formation.shape[p];
      const std::string point_path = Indexed(path + ".shape", p) + ".robot";
      CheckRobotId(point_path, point.robot);
      if (!where.emplace(point.robot, std::array<double, 2>{point.x, point.y}).second) {
        Fail(point_path, "expected one shape vector per robot, got robot " +
                             std::to_string(point.robot) + " again");
      }
    }
    for (int id = 1; id <= RobotCount(); ++id) {
      if (where.count(id) == 0) {
        Fail(path + ".shape", "expected a shape vector for every robot, robot " +
                                  std::to_string(id) + " has none");
      }
    }
    if (const auto problem = FindControlGraphProblem(RobotCount(), formation.edges)) {
      const std::string edge_path = Indexed(path + ".edges", problem->edge);
      Fail(problem->whole_graph ? path + ".edges"
                                : problem->field.empty() ? edge_path : edge_path + "." + problem->field,
           problem->detail);
    }
    std::map<int, std::vector<std::size_t>> incoming;
    for (std::size_t e = 0; e < formation.edges.size(); ++e) {
      const EdgeConfig& edge = formation.edges[e];
      incoming[edge.to].push_back(e);
      const auto& a = where.at(edge.from);
      const auto& b = where.at(edge.to);
      if (!edge.separation && std::hypot(a[0] - b[0], a[1] - b[1]) < kGeometryTolerance) {
        Fail(Indexed(path + ".edges", e), "expected distinct shape vectors for robots " +
                                              std::to_string(edge.from) + " and " +
                                              std::to_string(edge.to) + " (separation 0)");
      }
    }
    for (const auto& [id, into] : incoming) {
      const EdgeController controller = formation.edges[into.front()].controller;
      const bool two = LeaderCount(controller) == 2;
      if (two) {
        // Remark 2: collinear robots make G of the two-leader controllers singular.
        const auto& i = where.at(formation.edges[into[0]].from);
        const auto& j = where.at(formation.edges[into[1]].from);
        const auto& k = where.at(id);
        const double cross = (j[0] - i[0]) * (k[1] - i[1]) - (j[1] - i[1]) * (k[0] - i[0]);
        if (std::abs(cross) < kGeometryTolerance) {
          Fail(path + ".shape", "expected robots " + std::to_string(formation.edges[into[0]].from) +
                                    ", " + std::to_string(formation.edges[into[1]].from) + ", " +
                                    std::to_string(id) + " not collinear for " +
                                    ToString(controller) + " (Remark 2: G is singular)");
        }
      }
    }
  }

  void CheckLeader() const {
    if (c_.robots.empty()) return;
    const TruckParams& truck = c_.robots.front().truck;
    for (std::size_t s = 0; s < c_.leader.segments.size(); ++s) {
      const SegmentConfig& segment = c_.leader.segments[s];
      const std::string path = Indexed("leader.segments", s);
      if (segment.speed > truck.max_speed) {
        Fail(path + ".speed_mps", "expected at most the leader's truck.max_speed_mps (" +
                                      Number(truck.max_speed) + "), got " + Number(segment.speed));
      }
      const bool turns = segment.type == SegmentType::kArc || segment.type == SegmentType::kCircle;
      if (turns && segment.radius < truck.MinTurningRadius()) {
        Fail(path + ".radius_m", "expected at least the leader's minimum turning radius (" +
                                     Number(truck.MinTurningRadius()) + "), got " +
                                     Number(segment.radius));
      }
    }
  }

  void CheckObstacles() const {
    for (std::size_t i = 0; i < c_.obstacles.size(); ++i) {
      const ObstacleConfig& o = c_.obstacles[i];
      const std::string path = Indexed("obstacles", i);
      if (o.type == ObstacleType::kWall &&
          std::hypot(o.to[0] - o.from[0], o.to[1] - o.from[1]) < kGeometryTolerance) {
        Fail(path + ".to_m", "expected a wall of non-zero length (to_m != from_m)");
      }
      if (o.type != ObstacleType::kPolygon) continue;
      const std::size_t n = o.vertices.size();
      if (n < 3 || n > 8) {
        Fail(path + ".vertices_m", "expected 3 to 8 vertices, got " + std::to_string(n));
      }
      int sign = 0;
      for (std::size_t v = 0; v < n; ++v) {
        const auto& a = o.vertices[v];
        const auto& b = o.vertices[(v + 1) % n];
        const auto& d = o.vertices[(v + 2) % n];
        const double cross = (b[0] - a[0]) * (d[1] - b[1]) - (b[1] - a[1]) * (d[0] - b[0]);
        const int turn = cross > kGeometryTolerance ? 1 : cross < -kGeometryTolerance ? -1 : 0;
        if (turn == 0 || (sign != 0 && turn != sign)) {
          Fail(path + ".vertices_m",
               "expected a convex polygon without repeated or collinear vertices (Box2D's shapes)");
        }
        sign = turn;
      }
    }
  }

  void CheckFaults() const {
    for (std::size_t i = 0; i < c_.faults.size(); ++i) {
      const FaultConfig& fault = c_.faults[i];
      const std::string path = Indexed("faults", i);
      CheckRobotId(path + ".robot", fault.robot);
      if (!(fault.end > fault.start)) {
        Fail(path + ".end_s", "expected end_s > start_s (" + Number(fault.start) + "), got " +
                                  Number(fault.end));
      }
    }
  }

  const ScenarioConfig& c_;
  std::map<std::string, std::size_t> color_index_;
};

}  // namespace

void ValidateScenarioConfig(const ScenarioConfig& config) { Validator(config).Run(); }

}  // namespace omniform::config
