#include "omniform/config/control_graph_rules.h"

#include <map>
#include <set>

namespace omniform::config {

int LeaderCount(EdgeController controller) {
  return controller == EdgeController::kSeparationSeparation || controller == EdgeController::kDilation
             ? 2
             : 1;
}

std::optional<ControlGraphProblem> FindControlGraphProblem(int robot_count,
                                                          const std::vector<EdgeConfig>& edges) {
  const auto problem = [](std::size_t edge, std::string field, std::string detail) {
    return ControlGraphProblem{edge, false, std::move(field), std::move(detail)};
  };
  const std::string range = "1.." + std::to_string(robot_count);
  std::map<int, std::vector<std::size_t>> incoming;
  std::set<std::pair<int, int>> pairs;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const EdgeConfig& edge = edges[e];
    if (edge.from < 1 || edge.from > robot_count) {
      return problem(e, "from", "expected an existing robot id in " + range + ", got " +
                                    std::to_string(edge.from));
    }
    if (edge.to < 1 || edge.to > robot_count) {
      return problem(e, "to", "expected an existing robot id in " + range + ", got " +
                                  std::to_string(edge.to));
    }
    if (edge.from >= edge.to) {
      return problem(e, "to", "expected from < to (edges go from lower to higher id), got " +
                                  std::to_string(edge.from) + " -> " + std::to_string(edge.to));
    }
    if (!pairs.emplace(edge.from, edge.to).second) {
      return problem(e, "", "expected each edge once, got " + std::to_string(edge.from) + " -> " +
                                std::to_string(edge.to) + " again");
    }
    std::vector<std::size_t>& into = incoming[edge.to];
    into.push_back(e);
    if (into.size() > 2) {
      return problem(e, "to", "expected at most two incoming edges per robot, robot " +
                                  std::to_string(edge.to) + " has more");
    }
    const EdgeController first = edges[into.front()].controller;
    if (edge.controller != first) {
      return problem(e, "controller", "expected the same controller on all edges into robot " +
                                          std::to_string(edge.to) + " (" + ToString(first) +
                                          "), got " + ToString(edge.controller));
    }
  }
  for (int id = 2; id <= robot_count; ++id) {
    const auto found = incoming.find(id);
    if (found == incoming.end()) {
      return ControlGraphProblem{0, true, "", "expected an incoming edge for every follower, robot " +
                                                  std::to_string(id) + " has none"};
    }
    const std::vector<std::size_t>& into = found->second;
    const EdgeController controller = edges[into.front()].controller;
    const int wanted = LeaderCount(controller);
    if (static_cast<int>(into.size()) != wanted) {
      return problem(into.back(), "controller",
                     ToString(controller) + " into robot " + std::to_string(id) + " expects " +
                         (wanted == 2 ? "two incoming edges" : "one incoming edge") + ", got " +
                         std::to_string(into.size()));
    }
  }
  return std::nullopt;
}

}  // namespace omniform::config
