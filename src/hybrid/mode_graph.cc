#include "omniform/hybrid/mode_graph.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace omniform::hybrid {
namespace {

[[noreturn]] void Reject(const std::string& what) {
  throw std::invalid_argument("hybrid automaton: " + what);
}

void CheckDuration(double seconds, const std::string& owner, const char* field) {
  if (!std::isfinite(seconds) || seconds < 0.0) {
    Reject(owner + " has " + field + " " + std::to_string(seconds) +
           " s; expected a finite value >= 0");
  }
}

}  // namespace

ModeGraph::ModeGraph(const std::vector<ModeDeclaration>& modes,
                     const std::vector<TransitionDeclaration>& transitions,
                     const std::string& initial_mode) {
  if (modes.empty()) Reject("no modes declared");
  modes_.resize(1);  // The implicit root; it has no name and no flow.
  for (const ModeDeclaration& declared : modes) {
    const std::string quoted = "mode '" + declared.name + "'";
    if (declared.name.empty() || declared.name.find('/') != std::string::npos) {
      Reject("mode name '" + declared.name + "' must be non-empty and contain no '/'");
    }
    if (FindMode(declared.name) != kNone) Reject("duplicate mode name '" + declared.name + "'");
    Mode mode;
    mode.name = declared.name;
    mode.parent = declared.parent.empty() ? kRoot : FindMode(declared.parent);
    // Parents must come first; that also rules out cycles in the tree.
    if (mode.parent == kNone) {
      Reject(quoted + " names parent '" + declared.parent +
             "', which is not a mode declared before it");
    }
    const Mode& parent = modes_[static_cast<size_t>(mode.parent)];
    mode.path = parent.path.empty() ? mode.name : parent.path + "/" + mode.name;
    mode.keep_history = declared.keep_history;
    CheckDuration(declared.dwell_time_s, quoted, "dwell time");
    mode.dwell_time_s = declared.dwell_time_s;
    mode.flow_owner = declared.has_flow ? ModeCount() : parent.flow_owner;
    modes_[static_cast<size_t>(mode.parent)].children.push_back(ModeCount());
    modes_.push_back(mode);
  }
  // Second pass: names that may refer to modes declared later.
  for (size_t i = 0; i < modes.size(); ++i) {
    const ModeDeclaration& declared = modes[i];
    Mode& mode = modes_[i + 1];
    const std::string quoted = "mode '" + declared.name + "'";
    if (!mode.children.empty() && declared.initial_submode.empty()) {
      Reject("composite " + quoted + " has no initial submode");
    }
    if (!declared.initial_submode.empty()) {
      mode.initial_child = FindMode(declared.initial_submode);
      if (mode.initial_child == kNone || modes_[static_cast<size_t>(mode.initial_child)].parent !=
                                             static_cast<int>(i + 1)) {
        Reject("initial submode '" + declared.initial_submode + "' of " + quoted +
               " is not one of its submodes");
      }
    }
    if (mode.children.empty() && mode.flow_owner == kNone) {
      Reject("leaf " + quoted + " has no flow, and no enclosing mode defines one");
    }
    if (declared.has_invariant) {
      mode.invariant_exit_target = FindMode(declared.invariant_exit_target);
      if (mode.invariant_exit_target == kNone) {
        Reject("invariant of " + quoted + " has unknown exit target mode '" +
               declared.invariant_exit_target + "'");
      }
      if (Contains(static_cast<int>(i + 1), mode.invariant_exit_target)) {
        Reject("invariant of " + quoted + " exits to '" + declared.invariant_exit_target +
               "', which lies inside the mode it must leave");
      }
    }
  }
  modes_[kRoot].initial_child = FindMode(initial_mode);
  if (initial_mode.empty()) Reject("no initial mode set");
  if (modes_[kRoot].initial_child == kNone || mode(modes_[kRoot].initial_child).parent != kRoot) {
    Reject("initial mode '" + initial_mode + "' is not a top-level mode");
  }

  std::vector<int> priorities;
  for (const TransitionDeclaration& declared : transitions) {
    const std::string quoted = "transition '" + declared.name + "'";
    if (declared.name.empty()) Reject("a transition from '" + declared.source + "' has no name");
    Transition transition;
    transition.name = declared.name;
    transition.source = FindMode(declared.source);
    transition.target = FindMode(declared.target);
    if (transition.source == kNone) {
      Reject(quoted + " names unknown source mode '" + declared.source + "'");
    }
    if (transition.target == kNone) {
      Reject(quoted + " names unknown target mode '" + declared.target + "'");
    }
    if (transition.source == transition.target && !declared.allow_self) {
      Reject(quoted + " goes from mode '" + declared.source +
             "' to itself; call AllowSelfTransition() if re-entry is intended");
    }
    if (!declared.has_guard) Reject(quoted + " has no guard");
    CheckDuration(declared.hold_time_s, quoted, "hold time");
    transition.hold_time_s = declared.hold_time_s;
    for (int other : modes_[static_cast<size_t>(transition.source)].transitions) {
      if (transitions_[static_cast<size_t>(other)].name == declared.name) {
        Reject("duplicate " + quoted + " on mode '" + declared.source + "'");
      }
    }
    modes_[static_cast<size_t>(transition.source)].transitions.push_back(TransitionCount());
    transitions_.push_back(transition);
    priorities.push_back(declared.priority);
  }
  for (Mode& mode : modes_) {
    std::stable_sort(mode.transitions.begin(), mode.transitions.end(), [&](int a, int b) {
      return priorities[static_cast<size_t>(a)] > priorities[static_cast<size_t>(b)];
    });
  }
}

int ModeGraph::FindMode(const std::string& name) const {
  for (int i = 1; i < ModeCount(); ++i) {
    if (modes_[static_cast<size_t>(i)].name == name) return i;
  }
  return kNone;
}

bool ModeGraph::Contains(int ancestor, int mode_index) const {
  for (int m = mode_index; m != kNone; m = mode(m).parent) {
    if (m == ancestor) return true;
  }
  return false;
}

int ModeGraph::TransitionDomain(int source, int target) const {
  int domain = mode(source).parent;
  while (domain == target || !Contains(domain, target)) domain = mode(domain).parent;
  return domain;
}

std::vector<int> ModeGraph::EntryChain(int domain, int target) const {
  std::vector<int> chain;
  for (int m = target; m != domain; m = mode(m).parent) chain.push_back(m);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

}  // namespace omniform::hybrid
