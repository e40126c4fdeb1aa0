#pragma once
// ControlGraph: the control graph H of a formation F = (g, r, H) (paper §II,
// §IV-A). Nodes are robots 1..n, R_1 the lead robot; an edge i → j says R_j
// keeps a constraint with R_i through the edge's controller. The rules
// (lower → higher ids, hence acyclic; at most two incoming edges, as many as
// the controller takes; every follower reached) are those of
// config/control_graph_rules.h, checked once in Create().

#include <string>
#include <vector>

#include "omniform/config/formation_config.h"

namespace omniform::formation {

class ControlGraph {
 public:
  /// Throws std::invalid_argument naming the rule and the edge if `edges`
  /// break one (e.g. "edge 2 (3 -> 1): expected from < to ...").
  static ControlGraph Create(int robot_count, std::vector<config::EdgeConfig> edges);

  /// The convoy-like chain R_{i-1} → R_i, each with SB_{i-1,i}C (eqs. 10–11).
  static ControlGraph Convoy(int robot_count);

  int robot_count() const { return robot_count_; }
  const std::vector<config::EdgeConfig>& edges() const { return edges_; }

  /// The robots R_j follows, ascending (empty for R_1).
  std::vector<int> Leaders(int robot) const;
  /// The robots that follow R_i, ascending.
  std::vector<int> Followers(int robot) const;
  /// The controller on R_j's incoming edges; precondition robot >= 2.
  config::EdgeController ControllerOf(int robot) const;
  /// Edges on the longest path from R_1 to R_j (0 for R_1).
  int Depth(int robot) const;
  /// The edge i → j, or nullptr.
  const config::EdgeConfig* Edge(int from, int to) const;

 private:
  ControlGraph(int robot_count, std::vector<config::EdgeConfig> edges);

  int robot_count_ = 0;
  std::vector<config::EdgeConfig> edges_;
  std::vector<std::vector<int>> leaders_;  // index: robot id
  std::vector<int> first_edge_into_;       // index: robot id; into edges_, −1: none
};

}  // namespace omniform::formation
