#pragma once
// The rules a control graph H must keep (paper §II, §IV-A): the one
// implementation, used by the config validator (with YAML key paths) and by
// the formation library for graphs built at run time.
//
//  - robot ids in 1..n;
//  - edges from a lower to a higher id (which also makes H acyclic: a cycle
//    needs at least one edge back to a lower id);
//  - each edge once;
//  - at most two incoming edges per robot, all with the same controller, and
//    as many as that controller takes (SBC, SDOC: one; SSC, DILATION: two);
//  - every follower (ids 2..n) has an incoming edge; robot 1 has none.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/formation_config.h"

namespace omniform::config {

struct ControlGraphProblem {
  std::size_t edge = 0;   ///< index of the offending edge (or of the last edge into the robot)
  bool whole_graph = false;  ///< the problem is not one edge's (a follower without leader)
  std::string field;      ///< "from", "to", "controller" or "" (the edge as a whole)
  std::string detail;     ///< "expected …, got …"
};

/// Incoming edges a controller takes: 1 for SBC and SDOC, 2 for SSC and DILATION.
int LeaderCount(EdgeController controller);

/// The first rule `edges` breaks for a team of `robot_count`, or nothing.
std::optional<ControlGraphProblem> FindControlGraphProblem(int robot_count,
                                                          const std::vector<EdgeConfig>& edges);

}  // namespace omniform::config
