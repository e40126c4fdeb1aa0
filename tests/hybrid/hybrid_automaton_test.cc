#include "omniform/hybrid/hybrid_automaton.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "omniform/hybrid/hysteresis.h"
#include "omniform/hybrid/transition_log.h"

namespace omniform::hybrid {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A context with a few switches and one signal, enough to drive every guard.
struct Signals {
  bool collided = false;
  bool obstacle = false;
  bool both_leaders_visible = false;
  bool invariant_holds = true;
  double distance_m = 1.0;
  double lyapunov = 0.0;
};
using Automaton = HybridAutomaton<Signals, std::string>;

bool Always(const Signals&) { return true; }
std::function<std::string(const Signals&)> Named(const std::string& name) {
  return [name](const Signals&) { return name; };
}
template <typename Build>
std::string BuildError(Build&& build) {
  try {
    build();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "<no exception>";
}
std::vector<std::string> Guards(const std::vector<TransitionRecord>& records) {
  std::vector<std::string> guards;
  for (const TransitionRecord& record : records) guards.push_back(record.guard);
  return guards;
}

// Fig. 1 in miniature: formation keeping {sbc, ssc} and collision recovery
// {back_up, turn}, each action appending to `trace`.
Automaton::Builder TwoLevelBuilder(std::vector<std::string>* trace) {
  Automaton::Builder builder;
  auto traced = [trace](const std::string& name, Automaton::ModeBuilder& mode) {
    mode.SetOnEntry([trace, name](double, const Signals&) { trace->push_back("enter:" + name); })
        .SetOnExit([trace, name](double, const Signals&) { trace->push_back("exit:" + name); });
  };
  traced("formation", builder.AddMode("formation").SetInitialSubmode("sbc"));
  traced("sbc", builder.AddMode("sbc", "formation").SetFlow(Named("sbc")));
  traced("ssc", builder.AddMode("ssc", "formation").SetFlow(Named("ssc")));
  traced("recovery", builder.AddMode("recovery").SetInitialSubmode("back_up"));
  traced("back_up", builder.AddMode("back_up", "recovery").SetFlow(Named("back_up")));
  traced("turn", builder.AddMode("turn", "recovery").SetFlow(Named("turn")));
  builder.SetInitialMode("formation");
  builder.AddTransition("both_visible", "sbc", "ssc",
                        [](const Signals& s) { return s.both_leaders_visible; });
  builder.AddTransition("collision", "formation", "turn",
                        [](const Signals& s) { return s.collided; });
  return builder;
}

TEST(HybridAutomaton, RunsEntryAndExitActionsInHierarchyOrder) {
  std::vector<std::string> trace;
  Automaton automaton = TwoLevelBuilder(&trace).Build();
  Signals signals;
  automaton.Step(0.0, signals);
  EXPECT_THAT(trace, ElementsAre("enter:formation", "enter:sbc"));

  trace.clear();
  signals.both_leaders_visible = true;
  automaton.Step(0.05, signals);  // A sibling switch does not leave the parent.
  EXPECT_THAT(trace, ElementsAre("exit:sbc", "enter:ssc"));

  trace.clear();
  signals.collided = true;
  automaton.Step(0.10, signals);  // Leaf upward to the common ancestor, then down.
  EXPECT_THAT(trace, ElementsAre("exit:ssc", "exit:formation", "enter:recovery", "enter:turn"));
  EXPECT_EQ(automaton.ActiveLeafPath(), "recovery/turn");
  EXPECT_TRUE(automaton.IsActive("recovery"));
  EXPECT_FALSE(automaton.IsActive("formation"));
}

TEST(HybridAutomaton, RecordsGuardNameTimeLeavesAndAttachedValue) {
  std::vector<std::string> trace;
  Automaton::Builder builder = TwoLevelBuilder(&trace);
  builder.SetTransitionValue([](const Signals& s) { return s.lyapunov; });
  Automaton automaton = builder.Build();
  Signals signals;
  signals.lyapunov = 2.5;
  automaton.Step(0.0, signals);
  signals.both_leaders_visible = true;
  signals.lyapunov = 0.75;
  automaton.Step(1.25, signals);

  const std::vector<TransitionRecord> records = automaton.DrainTransitions();
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[0].guard, "initial");
  EXPECT_EQ(records[0].cause, TransitionCause::kInitial);
  EXPECT_EQ(records[0].from_leaf, "");
  EXPECT_EQ(records[0].to_leaf, "formation/sbc");
  EXPECT_DOUBLE_EQ(records[0].value, 2.5);
  EXPECT_EQ(records[1].guard, "both_visible");
  EXPECT_EQ(records[1].cause, TransitionCause::kGuard);
  EXPECT_DOUBLE_EQ(records[1].time_s, 1.25);
  EXPECT_EQ(records[1].from_leaf, "formation/sbc");
  EXPECT_EQ(records[1].to_leaf, "formation/ssc");
  EXPECT_DOUBLE_EQ(records[1].value, 0.75);
  EXPECT_EQ(FormatTransitionRecord(records[1]),
            "t=1.250 s formation/sbc -> formation/ssc [both_visible] value=0.75");
  EXPECT_TRUE(automaton.DrainTransitions().empty());
}

TEST(HybridAutomaton, DwellTimeBlocksEarlyGuardButNotInvariantViolation) {
  Automaton::Builder builder;
  builder.AddMode("ssc")
      .SetFlow(Named("ssc"))
      .SetDwellTime(1.0)
      .SetInvariant([](const Signals& s) { return s.invariant_holds; }, "auton_navig");
  builder.AddMode("sbc").SetFlow(Named("sbc"));
  builder.AddMode("auton_navig").SetFlow(Named("auton_navig"));
  builder.AddTransition("one_leader_lost", "ssc", "sbc", Always);
  builder.SetInitialMode("ssc");
  const Automaton prototype = builder.Build();

  Automaton guarded = prototype;
  Signals signals;
  guarded.Step(0.0, signals);
  guarded.Step(0.5, signals);
  EXPECT_EQ(guarded.ActiveLeaf(), "ssc");
  guarded.Step(0.99, signals);
  EXPECT_EQ(guarded.ActiveLeaf(), "ssc");
  guarded.Step(1.0, signals);
  EXPECT_EQ(guarded.ActiveLeaf(), "sbc");

  Automaton violated = prototype;
  violated.Step(0.0, signals);
  signals.invariant_holds = false;  // Collinear robots: SSC undefined (§IV-A).
  const Automaton::StepResult result = violated.Step(0.2, signals);
  EXPECT_EQ(result.output, "auton_navig");
  const std::vector<TransitionRecord> records = violated.DrainTransitions();
  ASSERT_EQ(records.size(), 2u);
  EXPECT_EQ(records[1].guard, "invariant:ssc");
  EXPECT_EQ(records[1].cause, TransitionCause::kInvariant);
  EXPECT_DOUBLE_EQ(records[1].time_s, 0.2);
}

TEST(HybridAutomaton, HoldTimeDebouncesAGuard) {
  Automaton::Builder builder;
  builder.AddMode("sbc").SetFlow(Named("sbc"));
  builder.AddMode("sdoc").SetFlow(Named("sdoc"));
  builder.AddTransition("obstacle", "sbc", "sdoc", [](const Signals& s) { return s.obstacle; })
      .SetHoldTime(0.1);
  builder.SetInitialMode("sbc");
  Automaton automaton = builder.Build();
  Signals signals;
  automaton.Step(0.0, signals);
  signals.obstacle = true;
  automaton.Step(0.05, signals);
  signals.obstacle = false;  // A one-sample blip restarts the timer.
  automaton.Step(0.10, signals);
  signals.obstacle = true;
  automaton.Step(0.15, signals);
  automaton.Step(0.20, signals);
  EXPECT_EQ(automaton.ActiveLeaf(), "sbc");
  automaton.Step(0.25, signals);
  EXPECT_EQ(automaton.ActiveLeaf(), "sdoc");
}

// §IV-A: SDoC when δ < δ_safe, SBC when δ > δ_safe, with δ noisy around δ_safe.
int CountSwitches(bool use_schmitt_trigger) {
  constexpr double kSafeDistance = 1.0;
  Hysteresis near_obstacle(kSafeDistance - 0.15, kSafeDistance + 0.15,
                           HysteresisSense::kOnBelowLow);
  Automaton::Builder builder;
  builder.AddMode("sbc").SetFlow(Named("sbc"));
  builder.AddMode("sdoc").SetFlow(Named("sdoc"));
  builder.SetInitialMode("sbc");
  builder.AddTransition("obstacle_near", "sbc", "sdoc", [&](const Signals& s) {
    return use_schmitt_trigger ? s.obstacle : s.distance_m < kSafeDistance;
  });
  builder.AddTransition("obstacle_clear", "sdoc", "sbc", [&](const Signals& s) {
    return use_schmitt_trigger ? !s.obstacle : s.distance_m > kSafeDistance;
  });
  Automaton automaton = builder.Build();
  std::mt19937 generator(20020601);
  std::uniform_real_distribution<double> noise(-0.1, 0.1);
  int switches = 0;
  for (int k = 0; k <= 2000; ++k) {
    // True distance: 2 m down to 0 m at k = 1000 and back: two real crossings.
    Signals signals;
    signals.distance_m = std::abs(1000 - k) * 0.002 + noise(generator);
    signals.obstacle = near_obstacle.Update(signals.distance_m);
    switches += automaton.Step(0.05 * k, signals).transitions_fired;
  }
  return switches;
}

TEST(HybridAutomaton, SchmittTriggerSwitchesOncePerRealCrossingWherePlainThresholdChatters) {
  EXPECT_GT(CountSwitches(false), 10);
  EXPECT_EQ(CountSwitches(true), 2);
}

TEST(HybridAutomaton, HysteresisSensesAndValidation) {
  Hysteresis above(0.0, 1.0, HysteresisSense::kOnAboveHigh);
  EXPECT_FALSE(above.Update(0.9));
  EXPECT_TRUE(above.Update(1.1));
  EXPECT_TRUE(above.Update(0.1));
  EXPECT_TRUE(above.Update(std::nan("")));
  EXPECT_FALSE(above.Update(-0.1));
  EXPECT_THAT(BuildError([] { Hysteresis(1.0, 1.0, HysteresisSense::kOnBelowLow); }),
              HasSubstr("expected finite values with low < high"));
  EXPECT_THAT(BuildError([] { Hysteresis(2.0, 1.0, HysteresisSense::kOnBelowLow); }),
              HasSubstr("low=2.0"));
}

TEST(HybridAutomaton, OuterTransitionsPreemptInnerOnes) {
  std::vector<std::string> trace;
  Automaton automaton = TwoLevelBuilder(&trace).Build();
  Signals signals;
  automaton.Step(0.0, signals);
  signals.both_leaders_visible = true;  // Inner: sbc -> ssc.
  signals.collided = true;              // Outer: formation -> turn.
  const Automaton::StepResult result = automaton.Step(0.05, signals);
  EXPECT_EQ(result.transitions_fired, 1);
  EXPECT_EQ(result.output, "turn");
  EXPECT_THAT(Guards(automaton.DrainTransitions()), ElementsAre("initial", "collision"));
}

TEST(HybridAutomaton, PriorityOrdersTransitionsOfOneModeThenDeclarationOrder) {
  for (const int sdoc_priority : {0, 1, 5}) {
    Automaton::Builder builder;
    builder.AddMode("sbc").SetFlow(Named("sbc"));
    builder.AddMode("auton_navig").SetFlow(Named("auton_navig"));
    builder.AddMode("sdoc").SetFlow(Named("sdoc"));
    builder.AddTransition("leader_lost", "sbc", "auton_navig", Always).SetPriority(1);
    builder.AddTransition("obstacle", "sbc", "sdoc", Always).SetPriority(sdoc_priority);
    builder.SetInitialMode("sbc");
    builder.SetMaxTransitionsPerStep(1);
    Automaton automaton = builder.Build();
    automaton.Step(0.0, Signals{});
    // A tie (priority 1) goes to the one declared first.
    EXPECT_EQ(automaton.ActiveLeaf(), sdoc_priority > 1 ? "sdoc" : "auton_navig")
        << "sdoc priority " << sdoc_priority;
  }
}

TEST(HybridAutomaton, BoundsTransitionsPerStepAndReportsIt) {
  Automaton::Builder builder;
  builder.AddMode("a").SetFlow(Named("a"));
  builder.AddMode("b").SetFlow(Named("b"));
  builder.AddTransition("a_to_b", "a", "b", Always);
  builder.AddTransition("b_to_a", "b", "a", Always);
  builder.SetInitialMode("a");
  Automaton automaton = builder.Build();
  const Automaton::StepResult result = automaton.Step(0.0, Signals{});
  EXPECT_EQ(result.transitions_fired, Automaton::kDefaultMaxTransitionsPerStep);
  EXPECT_TRUE(result.transition_limit_reached);
  EXPECT_EQ(automaton.TransitionLimitCount(), 1);
  EXPECT_EQ(automaton.DrainTransitions().size(),
            1u + static_cast<size_t>(Automaton::kDefaultMaxTransitionsPerStep));

  builder.SetMaxTransitionsPerStep(3);
  Automaton limited = builder.Build();
  EXPECT_EQ(limited.Step(0.0, Signals{}).transitions_fired, 3);
  EXPECT_EQ(limited.ActiveLeaf(), "b");
}

TEST(HybridAutomaton, TransitionLogIsBoundedAndCountsDrops) {
  Automaton::Builder builder;
  builder.AddMode("a").SetFlow(Named("a"));
  builder.AddMode("b").SetFlow(Named("b"));
  builder.AddTransition("a_to_b", "a", "b", Always);
  builder.AddTransition("b_to_a", "b", "a", Always);
  builder.SetInitialMode("a").SetMaxTransitionsPerStep(1).SetTransitionLogCapacity(4);
  Automaton automaton = builder.Build();
  for (int k = 0; k < 10; ++k) automaton.Step(0.1 * k, Signals{});
  const std::vector<TransitionRecord> records = automaton.DrainTransitions();
  ASSERT_EQ(records.size(), 4u);  // 11 recorded: "initial" and 10 switches.
  EXPECT_EQ(automaton.DroppedTransitionCount(), 7u);
  EXPECT_DOUBLE_EQ(records.back().time_s, 0.9);
}

TEST(HybridAutomaton, OutputIsTheFlowOfTheActiveLeaf) {
  Automaton::Builder builder;
  builder.AddMode("formation").SetInitialSubmode("sbc").SetFlow(Named("formation"));
  builder.AddMode("sbc", "formation").SetFlow(Named("sbc"));
  builder.AddMode("dilation", "formation");  // Inherits the flow of "formation".
  builder.AddTransition("dilate", "sbc", "dilation", [](const Signals& s) { return s.obstacle; });
  builder.SetInitialMode("formation");
  Automaton automaton = builder.Build();
  Signals signals;
  EXPECT_EQ(automaton.ComputeOutput(signals), "sbc");  // The initial leaf, before any Step.
  EXPECT_EQ(automaton.Step(0.0, signals).output, "sbc");
  signals.obstacle = true;
  EXPECT_EQ(automaton.Step(0.05, signals).output, "formation");
  EXPECT_EQ(automaton.ComputeOutput(signals), "formation");
}

TEST(HybridAutomaton, KeepHistoryReentersTheLastSubmode) {
  for (const bool keep_history : {false, true}) {
    Automaton::Builder with_history;
    Automaton::ModeBuilder& formation = with_history.AddMode("formation");
    formation.SetInitialSubmode("sbc");
    if (keep_history) formation.KeepHistory();
    with_history.AddMode("sbc", "formation").SetFlow(Named("sbc"));
    with_history.AddMode("ssc", "formation").SetFlow(Named("ssc"));
    with_history.AddMode("recovery").SetFlow(Named("recovery"));
    with_history.AddTransition("both_visible", "sbc", "ssc",
                               [](const Signals& s) { return s.both_leaders_visible; });
    with_history.AddTransition("collision", "formation", "recovery",
                               [](const Signals& s) { return s.collided; });
    with_history.AddTransition("recovered", "recovery", "formation",
                               [](const Signals& s) { return !s.collided; });
    with_history.SetInitialMode("formation").SetMaxTransitionsPerStep(1);
    Automaton automaton = with_history.Build();
    Signals signals;
    signals.both_leaders_visible = true;
    automaton.Step(0.0, signals);  // sbc -> ssc.
    signals.both_leaders_visible = false;
    signals.collided = true;
    automaton.Step(0.1, signals);
    EXPECT_EQ(automaton.ActiveLeaf(), "recovery");
    signals.collided = false;
    automaton.Step(0.2, signals);
    EXPECT_EQ(automaton.ActiveLeaf(), keep_history ? "ssc" : "sbc");
  }
}

TEST(HybridAutomaton, RejectsBadConstructionWithMessagesNamingTheCulprit) {
  auto base = [] {
    Automaton::Builder builder;
    builder.AddMode("formation").SetInitialSubmode("sbc");
    builder.AddMode("sbc", "formation").SetFlow(Named("sbc"));
    builder.AddMode("ssc", "formation").SetFlow(Named("ssc"));
    builder.SetInitialMode("formation");
    return builder;
  };
  EXPECT_EQ(BuildError([&] { base().Build(); }), "<no exception>");
  {
    Automaton::Builder builder = base();
    builder.AddTransition("obstacle_near", "sbc", "sdoc", Always);
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                HasSubstr("transition 'obstacle_near' names unknown target mode 'sdoc'"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddMode("sbc").SetFlow(Named("sbc"));
    EXPECT_THAT(BuildError([&] { builder.Build(); }), HasSubstr("duplicate mode name 'sbc'"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddMode("recovery");
    builder.AddMode("back_up", "recovery").SetFlow(Named("back_up"));
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                HasSubstr("composite mode 'recovery' has no initial submode"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddTransition("reset", "sbc", "sbc", Always);
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                testing::MatchesRegex(".*transition 'reset' goes from mode 'sbc' to itself.*"));
    builder = base();
    builder.AddTransition("reset", "sbc", "sbc", Always).AllowSelfTransition();
    EXPECT_EQ(BuildError([&] { builder.Build(); }), "<no exception>");
  }
  {
    Automaton::Builder builder = base();
    builder.AddMode("idle");
    EXPECT_THAT(BuildError([&] { builder.Build(); }), HasSubstr("leaf mode 'idle' has no flow"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddMode("sdoc", "sbc_typo").SetFlow(Named("sdoc"));
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                HasSubstr("mode 'sdoc' names parent 'sbc_typo'"));
  }
  {
    Automaton::Builder builder = base();
    builder.SetInitialMode("sbc");
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                HasSubstr("initial mode 'sbc' is not a top-level mode"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddTransition("late", "sbc", "ssc", Always);
    builder.AddTransition("late", "sbc", "formation", Always);
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                HasSubstr("duplicate transition 'late' on mode 'sbc'"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddMode("sdoc", "formation").SetFlow(Named("sdoc")).SetDwellTime(-0.5);
    EXPECT_THAT(BuildError([&] { builder.Build(); }), HasSubstr("mode 'sdoc' has dwell time"));
  }
  {
    Automaton::Builder builder = base();
    builder.AddMode("sdoc", "formation").SetFlow(Named("sdoc")).SetInvariant(Always, "sdoc");
    EXPECT_THAT(BuildError([&] { builder.Build(); }),
                HasSubstr("invariant of mode 'sdoc' exits to 'sdoc'"));
  }
  {
    Automaton::Builder builder = base();
    builder.SetMaxTransitionsPerStep(0);
    EXPECT_THAT(BuildError([&] { builder.Build(); }), HasSubstr("max transitions per step"));
  }
}

}  // namespace
}  // namespace omniform::hybrid
