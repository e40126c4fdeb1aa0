#include "omniform/formation/control_graph.h"

#include <algorithm>
#include <stdexcept>

#include "omniform/config/control_graph_rules.h"

namespace omniform::formation {

ControlGraph ControlGraph::Create(int robot_count, std::vector<config::EdgeConfig> edges) {
  if (robot_count < 1) {
    throw std::invalid_argument("control graph: expected at least one robot, got " +
                                std::to_string(robot_count));
  }
  if (const auto problem = config::FindControlGraphProblem(robot_count, edges)) {
    std::string where = "control graph";
    if (!problem->whole_graph) {
      const config::EdgeConfig& edge = edges[problem->edge];
      where += ": edge " + std::to_string(problem->edge) + " (" + std::to_string(edge.from) + " -> " +
               std::to_string(edge.to) + ")";
    }
    throw std::invalid_argument(where + ": " + problem->detail);
  }
  return ControlGraph(robot_count, std::move(edges));
}

ControlGraph ControlGraph::Convoy(int robot_count) {
  std::vector<config::EdgeConfig> edges;
  for (int j = 2; j <= robot_count; ++j) {
    config::EdgeConfig edge;
    edge.from = j - 1;
    edge.to = j;
    edge.controller = config::EdgeController::kSeparationBearing;
    edges.push_back(edge);
  }
  return Create(robot_count, std::move(edges));
}

ControlGraph::ControlGraph(int robot_count, std::vector<config::EdgeConfig> edges)
    : robot_count_(robot_count), edges_(std::move(edges)), leaders_(static_cast<size_t>(robot_count) + 1) {
  for (const config::EdgeConfig& edge : edges_) leaders_[static_cast<size_t>(edge.to)].push_back(edge.from);
  for (auto& leaders : leaders_) std::sort(leaders.begin(), leaders.end());
  // ControllerOf per robot and tick of every follower: the first edge into
  // each robot, found once (a scan of all edges each call is O(n²) a tick
  // for a team of n).
  first_edge_into_.assign(static_cast<size_t>(robot_count) + 1, -1);
  for (size_t k = edges_.size(); k-- > 0;) first_edge_into_[static_cast<size_t>(edges_[k].to)] = static_cast<int>(k);
}

std::vector<int> ControlGraph::Leaders(int robot) const {
  if (robot < 1 || robot > robot_count_) return {};
  return leaders_[static_cast<size_t>(robot)];
}

std::vector<int> ControlGraph::Followers(int robot) const {
  std::vector<int> followers;
  for (const config::EdgeConfig& edge : edges_) {
    if (edge.from == robot) followers.push_back(edge.to);
  }
  std::sort(followers.begin(), followers.end());
  return followers;
}

config::EdgeController ControlGraph::ControllerOf(int robot) const {
  if (robot >= 1 && robot <= robot_count_ && first_edge_into_[static_cast<size_t>(robot)] >= 0) {
    return edges_[static_cast<size_t>(first_edge_into_[static_cast<size_t>(robot)])].controller;
  }
  throw std::logic_error("ControlGraph::ControllerOf: robot " + std::to_string(robot) +
                         " has no incoming edge");
}

int ControlGraph::Depth(int robot) const {
  // Edges go to higher ids, so one pass in id order settles every depth.
  std::vector<int> depth(static_cast<size_t>(robot_count_) + 1, 0);
  for (int j = 2; j <= robot_count_; ++j) {
    for (int i : leaders_[static_cast<size_t>(j)]) {
      depth[static_cast<size_t>(j)] = std::max(depth[static_cast<size_t>(j)], depth[static_cast<size_t>(i)] + 1);
    }
  }
  return robot >= 1 && robot <= robot_count_ ? depth[static_cast<size_t>(robot)] : 0;
}

const config::EdgeConfig* ControlGraph::Edge(int from, int to) const {
  for (const config::EdgeConfig& edge : edges_) {
    if (edge.from == from && edge.to == to) return &edge;
  }
  return nullptr;
}

}  // namespace omniform::formation
