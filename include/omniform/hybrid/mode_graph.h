#pragma once
// The structure of a hierarchical hybrid automaton without its callables:
// the mode tree, the guarded transitions and their validation (§II of Das et
// al. 2002: modes, submodes, hierarchical composition). HybridAutomaton<> is
// built on it; few callers need it directly. Times are in seconds.

#include <string>
#include <vector>

namespace omniform::hybrid {

/// One mode as declared to the builder.
struct ModeDeclaration {
  std::string name;             ///< Unique over the whole automaton, non-empty, no '/'.
  std::string parent;           ///< Enclosing mode, declared earlier; "" for a top-level mode.
  std::string initial_submode;  ///< Required exactly when the mode has submodes.
  bool keep_history = false;    ///< Re-enter the submode that was active when last left.
  double dwell_time_s = 0.0;    ///< Minimum time in the mode before its own guards may fire.
  bool has_flow = false;
  bool has_invariant = false;
  std::string invariant_exit_target;  ///< Where the mode goes when its invariant fails.
};

/// One guarded transition as declared to the builder.
struct TransitionDeclaration {
  std::string name;      ///< Recorded when it fires; unique among the source's transitions.
  std::string source;
  std::string target;    ///< Any mode; a composite target is entered at its initial submode.
  int priority = 0;      ///< Higher is tried first among one mode's transitions; ties: declaration order.
  double hold_time_s = 0.0;  ///< Guard must hold continuously this long (debounce).
  bool allow_self = false;   ///< Permit source == target (exit and re-enter).
  bool has_guard = false;
};

/// Validated, index-resolved structure. Index 0 is the implicit root that holds
/// the top-level modes; mode i >= 1 is the i-th declaration, transition k the
/// k-th declaration.
class ModeGraph {
 public:
  static constexpr int kRoot = 0;
  static constexpr int kNone = -1;

  struct Mode {
    std::string name;
    std::string path;  ///< "formation/sbc": names from the top level down, '/'-separated.
    int parent = kNone;
    std::vector<int> children;
    int initial_child = kNone;
    bool keep_history = false;
    double dwell_time_s = 0.0;
    int invariant_exit_target = kNone;
    int flow_owner = kNone;        ///< This mode or the nearest ancestor with a flow.
    std::vector<int> transitions;  ///< Outgoing, in evaluation order.
  };
  struct Transition {
    std::string name;
    int source = kNone;
    int target = kNone;
    double hold_time_s = 0.0;
  };

  /// Throws std::invalid_argument, naming the mode or transition, for: empty
  /// or duplicate names, unknown or later-declared parents, a composite mode
  /// without an initial submode (or one that is not its submode), an unknown
  /// initial mode, unknown transition ends, a self-transition without
  /// allow_self, a missing guard, a duplicate transition name on one source,
  /// negative or non-finite times, an invariant whose exit target is unknown or
  /// inside the mode, and a leaf with no flow on itself or any ancestor.
  ModeGraph(const std::vector<ModeDeclaration>& modes,
            const std::vector<TransitionDeclaration>& transitions,
            const std::string& initial_mode);

  const Mode& mode(int index) const { return modes_[static_cast<size_t>(index)]; }
  const Transition& transition(int index) const {
    return transitions_[static_cast<size_t>(index)];
  }
  int ModeCount() const { return static_cast<int>(modes_.size()); }
  int TransitionCount() const { return static_cast<int>(transitions_.size()); }
  /// Index of the mode named `name`, or kNone.
  int FindMode(const std::string& name) const;
  /// True when `ancestor` is `mode` or encloses it.
  bool Contains(int ancestor, int mode) const;
  /// The deepest mode that strictly encloses both source and target: exits run
  /// from the active leaf up to it (exclusive), entries down from it to the
  /// target. So a self-transition or one to an ancestor exits and re-enters.
  int TransitionDomain(int source, int target) const;
  /// Modes from `domain` (exclusive) down to `target` (inclusive), outer first.
  std::vector<int> EntryChain(int domain, int target) const;

 private:
  std::vector<Mode> modes_;
  std::vector<Transition> transitions_;
};

}  // namespace omniform::hybrid
