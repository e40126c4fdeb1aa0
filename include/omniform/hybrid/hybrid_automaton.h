#pragma once
// HybridAutomaton<Context, Output>: a hierarchical hybrid automaton (§II of
// Das et al. 2002; DESIGN.md, "Hybrid modes"). A mode is a discrete state with
// a flow (the control law Output(const Context&)), an invariant, entry and exit
// actions and guarded transitions; a mode may hold submodes. The active
// configuration is a path from a top-level mode down to a leaf. Pure: no
// threads, no I/O, no clock — time (seconds of the run's clock, simulated or
// wall, non-decreasing) is passed to Step.
//
// Evaluation of Step(time_s, context):
//  1. The first Step enters the initial configuration (entry actions outer to
//     inner) and records guard "initial".
//  2. Then, at most max_transitions_per_step times (kDefaultMaxTransitionsPerStep):
//     a. Invariants, outermost active mode first. The first mode whose
//        invariant is false is left for its exit target, whatever its dwell
//        time; recorded as "invariant:<mode>".
//     b. Otherwise guards, OUTERMOST active mode first; within one mode by
//        priority (higher first), ties in declaration order. The first guard
//        that holds — for its hold time, and with its source mode active for at
//        least the source's dwell time — fires. Dwell time guards only the
//        transitions declared on that mode: an inner mode's dwell never delays
//        an outer transition.
//     c. If nothing fires, stop. If the limit is hit with a transition still
//        pending, the step ends with transition_limit_reached (counted in
//        TransitionLimitCount()); the switch continues at the next Step.
//  3. The output is the flow of the active leaf, or of its nearest enclosing
//     mode that has one.
// Why outer first: outer modes carry the conditions with the widest
// consequence (collision, lost leader, obstacle: the main submodes of Fig. 1),
// and an inner switch made in the same step (say SBC -> SSC) would be undone
// at once when the outer transition exits its parent, running entry and exit
// actions and recording a transition that never took effect. A submode cannot
// veto the safety transition of an enclosing mode.
//
// Firing a transition source -> target: the domain is the deepest mode that
// strictly encloses both; exit actions run from the active leaf up to the
// domain (exclusive), entry actions from below the domain down to the target
// and on into its initial submodes (or, with KeepHistory(), the submode
// active when it was last left). A self-transition, or one to an enclosing
// mode, exits and re-enters. Entering a mode restarts its dwell time and the
// hold timers of its transitions.
//
// Construction is validated once by Builder::Build (std::invalid_argument,
// naming the mode or transition; see ModeGraph). At run time nothing throws,
// except what the caller's own callables throw.

#include <cmath>
#include <cstddef>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "omniform/hybrid/mode_graph.h"
#include "omniform/hybrid/transition_log.h"

namespace omniform::hybrid {

template <typename Context, typename Output>
class HybridAutomaton {
 public:
  using FlowFunction = std::function<Output(const Context&)>;
  using Predicate = std::function<bool(const Context&)>;
  using Action = std::function<void(double time_s, const Context&)>;
  /// Evaluated once per transition, before its exit actions; NaN = no value.
  using ValueFunction = std::function<double(const Context&)>;

  static constexpr int kDefaultMaxTransitionsPerStep = 8;
  static constexpr size_t kDefaultTransitionLogCapacity = 1024;

  struct StepResult {
    Output output;                          ///< Flow of the active leaf after the step.
    int transitions_fired = 0;              ///< Guard and invariant transitions, not "initial".
    bool transition_limit_reached = false;  ///< A transition was still pending at the limit.
  };

  /// Settings of one mode; every setter returns *this for chaining.
  class ModeBuilder {
   public:
    ModeBuilder& SetFlow(FlowFunction flow) { flow_ = std::move(flow); return *this; }
    /// When `invariant` is false the mode is left for `exit_target` (outside it).
    ModeBuilder& SetInvariant(Predicate invariant, std::string exit_target) {
      invariant_ = std::move(invariant);
      declaration_.invariant_exit_target = std::move(exit_target);
      return *this;
    }
    ModeBuilder& SetOnEntry(Action action) { on_entry_ = std::move(action); return *this; }
    ModeBuilder& SetOnExit(Action action) { on_exit_ = std::move(action); return *this; }
    ModeBuilder& SetDwellTime(double seconds) { declaration_.dwell_time_s = seconds; return *this; }
    ModeBuilder& SetInitialSubmode(std::string name) {
      declaration_.initial_submode = std::move(name);
      return *this;
    }
    ModeBuilder& KeepHistory() { declaration_.keep_history = true; return *this; }

   private:
    friend class HybridAutomaton;
    ModeDeclaration declaration_;
    FlowFunction flow_;
    Predicate invariant_;
    Action on_entry_;
    Action on_exit_;
  };

  /// Settings of one transition; every setter returns *this for chaining.
  class TransitionBuilder {
   public:
    TransitionBuilder& SetPriority(int priority) { declaration_.priority = priority; return *this; }
    /// The guard must hold at every Step for `seconds` before it may fire.
    TransitionBuilder& SetHoldTime(double seconds) {
      declaration_.hold_time_s = seconds;
      return *this;
    }
    TransitionBuilder& AllowSelfTransition() { declaration_.allow_self = true; return *this; }

   private:
    friend class HybridAutomaton;
    TransitionDeclaration declaration_;
    Predicate guard_;
  };

  class Builder {
   public:
    /// Declares a mode inside `parent` ("" = top level); parents come first.
    ModeBuilder& AddMode(std::string name, std::string parent = "") {
      ModeBuilder& mode = modes_.emplace_back();
      mode.declaration_.name = std::move(name);
      mode.declaration_.parent = std::move(parent);
      return mode;
    }
    TransitionBuilder& AddTransition(std::string name, std::string source, std::string target,
                                     Predicate guard) {
      TransitionBuilder& transition = transitions_.emplace_back();
      transition.declaration_.name = std::move(name);
      transition.declaration_.source = std::move(source);
      transition.declaration_.target = std::move(target);
      transition.guard_ = std::move(guard);
      return transition;
    }
    /// The top-level mode entered by the first Step.
    Builder& SetInitialMode(std::string name) { initial_mode_ = std::move(name); return *this; }
    Builder& SetMaxTransitionsPerStep(int count) { max_transitions_per_step_ = count; return *this; }
    Builder& SetTransitionLogCapacity(size_t capacity) { log_capacity_ = capacity; return *this; }
    Builder& SetTransitionValue(ValueFunction value) { value_ = std::move(value); return *this; }

    /// Throws std::invalid_argument naming the offending mode or transition.
    HybridAutomaton Build() const {
      if (max_transitions_per_step_ < 1) {
        throw std::invalid_argument("hybrid automaton: max transitions per step is " +
                                    std::to_string(max_transitions_per_step_) +
                                    "; expected >= 1");
      }
      if (log_capacity_ < 1) {
        throw std::invalid_argument("hybrid automaton: transition log capacity must be >= 1");
      }
      std::vector<ModeDeclaration> modes;
      std::vector<TransitionDeclaration> transitions;
      for (const ModeBuilder& mode : modes_) {
        modes.push_back(mode.declaration_);
        modes.back().has_flow = static_cast<bool>(mode.flow_);
        modes.back().has_invariant = static_cast<bool>(mode.invariant_);
      }
      for (const TransitionBuilder& transition : transitions_) {
        transitions.push_back(transition.declaration_);
        transitions.back().has_guard = static_cast<bool>(transition.guard_);
      }
      return HybridAutomaton(*this, ModeGraph(modes, transitions, initial_mode_));
    }

   private:
    friend class HybridAutomaton;
    std::deque<ModeBuilder> modes_;  // A deque keeps returned references valid.
    std::deque<TransitionBuilder> transitions_;
    std::string initial_mode_;
    int max_transitions_per_step_ = kDefaultMaxTransitionsPerStep;
    size_t log_capacity_ = kDefaultTransitionLogCapacity;
    ValueFunction value_;
  };

  /// Advances the automaton to `time_s` (see the evaluation order above).
  StepResult Step(double time_s, const Context& context) {
    if (!started_) Start(time_s, context);
    int fired = 0;
    bool limit_reached = false;
    while (const std::optional<Choice> choice = Select(time_s, context)) {
      if (fired == max_transitions_per_step_) {
        limit_reached = true;
        ++transition_limit_count_;
        break;
      }
      Fire(*choice, time_s, context);
      ++fired;
    }
    return StepResult{ComputeOutput(context), fired, limit_reached};
  }

  /// The flow of the active leaf (before the first Step: of the initial leaf).
  Output ComputeOutput(const Context& context) const {
    return flows_[static_cast<size_t>(graph_.mode(active_leaf_).flow_owner)](context);
  }

  /// Name of the active leaf; before the first Step, the initial leaf.
  const std::string& ActiveLeaf() const { return graph_.mode(active_leaf_).name; }
  /// "formation/sbc": the active configuration, top level first.
  const std::string& ActiveLeafPath() const { return graph_.mode(active_leaf_).path; }
  /// True when `mode` is on the active path (the leaf or one enclosing it).
  bool IsActive(const std::string& mode) const {
    const int index = graph_.FindMode(mode);
    return index != ModeGraph::kNone && graph_.Contains(index, active_leaf_);
  }
  bool Started() const { return started_; }
  /// Time at which the active leaf was entered; NaN before the first Step.
  double ActiveLeafEntryTime() const { return entry_time_s_[static_cast<size_t>(active_leaf_)]; }

  /// The records since the last drain, oldest first (the log keeps the newest
  /// `transition log capacity` records and counts the dropped ones).
  std::vector<TransitionRecord> DrainTransitions() { return log_.Drain(); }
  size_t DroppedTransitionCount() const { return log_.DroppedCount(); }
  /// Steps that ended with transition_limit_reached.
  int TransitionLimitCount() const { return transition_limit_count_; }
  const ModeGraph& graph() const { return graph_; }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  struct Choice {
    int source;
    int target;
    int transition;  // ModeGraph::kNone for an invariant violation.
  };

  HybridAutomaton(const Builder& builder, ModeGraph graph)
      : graph_(std::move(graph)),
        value_(builder.value_),
        max_transitions_per_step_(builder.max_transitions_per_step_),
        log_(builder.log_capacity_),
        entry_time_s_(static_cast<size_t>(graph_.ModeCount()), kNaN),
        history_child_(static_cast<size_t>(graph_.ModeCount()), ModeGraph::kNone),
        guard_true_since_s_(builder.transitions_.size(), kNaN) {
    flows_.emplace_back();  // Root slots: no callables.
    invariants_.emplace_back();
    on_entry_.emplace_back();
    on_exit_.emplace_back();
    for (const ModeBuilder& mode : builder.modes_) {
      flows_.push_back(mode.flow_);
      invariants_.push_back(mode.invariant_);
      on_entry_.push_back(mode.on_entry_);
      on_exit_.push_back(mode.on_exit_);
    }
    for (const TransitionBuilder& transition : builder.transitions_) {
      guards_.push_back(transition.guard_);
    }
    active_leaf_ = ModeGraph::kRoot;
    while (!graph_.mode(active_leaf_).children.empty()) {
      active_leaf_ = graph_.mode(active_leaf_).initial_child;
    }
  }

  std::vector<int> ActivePathIndices() const {
    std::vector<int> path;
    for (int m = active_leaf_; m != ModeGraph::kRoot; m = graph_.mode(m).parent) path.push_back(m);
    return std::vector<int>(path.rbegin(), path.rend());
  }

  std::optional<Choice> Select(double time_s, const Context& context) {
    const std::vector<int> path = ActivePathIndices();
    for (int m : path) {
      const Predicate& invariant = invariants_[static_cast<size_t>(m)];
      if (invariant && !invariant(context)) {
        return Choice{m, graph_.mode(m).invariant_exit_target, ModeGraph::kNone};
      }
    }
    for (int m : path) {
      const bool dwelled =
          time_s - entry_time_s_[static_cast<size_t>(m)] >= graph_.mode(m).dwell_time_s;
      for (int t : graph_.mode(m).transitions) {
        double& since = guard_true_since_s_[static_cast<size_t>(t)];
        if (!guards_[static_cast<size_t>(t)](context)) {
          since = kNaN;
          continue;
        }
        if (std::isnan(since)) since = time_s;
        if (dwelled && time_s - since >= graph_.transition(t).hold_time_s) {
          return Choice{m, graph_.transition(t).target, t};
        }
      }
    }
    return std::nullopt;
  }

  void Enter(int mode, double time_s, const Context& context) {
    entry_time_s_[static_cast<size_t>(mode)] = time_s;
    for (int t : graph_.mode(mode).transitions) guard_true_since_s_[static_cast<size_t>(t)] = kNaN;
    if (const Action& action = on_entry_[static_cast<size_t>(mode)]) action(time_s, context);
  }

  // Enters initial (or history) submodes below `mode`; returns the leaf.
  int EnterDefaultDescendants(int mode, double time_s, const Context& context) {
    while (!graph_.mode(mode).children.empty()) {
      const int history = history_child_[static_cast<size_t>(mode)];
      mode = graph_.mode(mode).keep_history && history != ModeGraph::kNone
                 ? history
                 : graph_.mode(mode).initial_child;
      Enter(mode, time_s, context);
    }
    return mode;
  }

  void Start(double time_s, const Context& context) {
    started_ = true;
    TransitionRecord record;
    record.time_s = time_s;
    record.guard = "initial";
    record.cause = TransitionCause::kInitial;
    if (value_) record.value = value_(context);
    active_leaf_ = EnterDefaultDescendants(ModeGraph::kRoot, time_s, context);
    record.to_leaf = ActiveLeafPath();
    log_.Append(std::move(record));
  }

  void Fire(const Choice& choice, double time_s, const Context& context) {
    TransitionRecord record;
    record.time_s = time_s;
    record.from_leaf = ActiveLeafPath();
    if (choice.transition == ModeGraph::kNone) {
      record.guard = "invariant:" + graph_.mode(choice.source).name;
      record.cause = TransitionCause::kInvariant;
    } else {
      record.guard = graph_.transition(choice.transition).name;
      record.cause = TransitionCause::kGuard;
    }
    if (value_) record.value = value_(context);
    const int domain = graph_.TransitionDomain(choice.source, choice.target);
    for (int m = active_leaf_; m != domain; m = graph_.mode(m).parent) {
      history_child_[static_cast<size_t>(graph_.mode(m).parent)] = m;
      if (const Action& action = on_exit_[static_cast<size_t>(m)]) action(time_s, context);
    }
    for (int m : graph_.EntryChain(domain, choice.target)) Enter(m, time_s, context);
    active_leaf_ = EnterDefaultDescendants(choice.target, time_s, context);
    record.to_leaf = ActiveLeafPath();
    log_.Append(std::move(record));
  }

  ModeGraph graph_;
  std::vector<FlowFunction> flows_;  // Indexed by mode; [0] is the root.
  std::vector<Predicate> invariants_;
  std::vector<Action> on_entry_;
  std::vector<Action> on_exit_;
  std::vector<Predicate> guards_;  // Indexed by transition.
  ValueFunction value_;
  int max_transitions_per_step_;
  TransitionLog log_;
  bool started_ = false;
  int active_leaf_ = ModeGraph::kRoot;
  int transition_limit_count_ = 0;
  std::vector<double> entry_time_s_;
  std::vector<int> history_child_;
  std::vector<double> guard_true_since_s_;  // NaN while the guard does not hold.
};

}  // namespace omniform::hybrid
