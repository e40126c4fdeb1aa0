#include "omniform/formation/follower_control.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "omniform/controllers/autonomous_navigation.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/dilation_controller.h"
#include "omniform/controllers/grasp_pressure.h"
#include "omniform/controllers/lyapunov_functions.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/separation_bearing_controller.h"
#include "omniform/controllers/separation_obstacle_controller.h"
#include "omniform/controllers/separation_separation_controller.h"
#include "omniform/hybrid/hybrid_automaton.h"

namespace omniform::formation {

namespace {

struct Context {
  ControllerChoice proposed;
  double contact_bearing = 0.0;  ///< the collision detector's contact, latched on entering recovery
  bool current_leader_lost = false;  ///< a leader the active formation mode uses is not usable
  bool recovery_done = false;
  double lyapunov = std::numeric_limits<double>::quiet_NaN();
};

const char* ModeName(FollowerMode mode) {
  switch (mode) {
    case FollowerMode::kSeparationBearing: return "SBC";
    case FollowerMode::kSeparationSeparation: return "SSC";
    case FollowerMode::kDilation: return "DILATION";
    case FollowerMode::kSeparationObstacle: return "SDoC";
    case FollowerMode::kAutonomousNavigation: return "AutonNavig";
    case FollowerMode::kCollisionRecovery: return "CollisionRecovery";
  }
  return "AutonNavig";
}

constexpr FollowerMode kFormationModes[] = {FollowerMode::kSeparationBearing, FollowerMode::kSeparationSeparation,
                                            FollowerMode::kDilation};
bool IsFormationMode(FollowerMode mode) {
  return std::find(std::begin(kFormationModes), std::end(kFormationModes), mode) != std::end(kFormationModes);
}

constexpr FollowerMode kOtherModes[] = {FollowerMode::kSeparationObstacle, FollowerMode::kAutonomousNavigation,
                                        FollowerMode::kCollisionRecovery};

}  // namespace

struct FollowerControl::Machine {
  using Automaton = hybrid::HybridAutomaton<Context, ControllerChoice>;
  ControllerChoice current;
  double entered_at = 0.0;
  double contact_bearing = 0.0;  ///< of the contact that started the collision recovery
  std::optional<Automaton> automaton;
};

FollowerControl::FollowerControl(int robot, const config::ScenarioConfig& scenario, const FormationShape& formation)
    : robot_(robot),
      formation_(formation),
      gains_(controllers::GainsFromConfig(scenario.gains)),
      feed_forward_(scenario.gains.feed_forward),
      feed_forward_turn_rate_(scenario.gains.feed_forward_turn_rate),
      delta_o_(scenario.switching.delta_o),
      pass_(PassClearanceParams{scenario.switching.pass_clearance}),
      control_period_(scenario.run.control_period),
      transition_time_(scenario.formations.transition_time),
      selector_(robot, scenario.switching,
                robot >= 1 && robot <= static_cast<int>(scenario.robots.size())
                    ? 0.5 * scenario.Robot(robot).truck.width
                    : 0.0),
      machine_(std::make_unique<Machine>()) {
  if (robot < 2 || robot > static_cast<int>(scenario.robots.size())) {
    throw std::invalid_argument("follower control: robot " + std::to_string(robot) + " is not a follower of '" +
                                scenario.name + "'");
  }
  limits_ = controllers::TruckLimitsFromConfig(scenario.Robot(robot).truck);
  controllers::ValidateTruckLimits(limits_);
  grasp_offset_ = controllers::GraspSpeedOffsetFromConfig(scenario, robot);
  if (gains_.rejoin_fraction > 0.0) {
    // The rejoin closes at a rate this truck can stop from
    // (separation_bearing_controller.h): its acceleration limit, after its
    // lag and half a control period (a command is held over its period:
    // a zero-order hold acts, on average, half a period late).
    gains_.closing_deceleration = limits_.max_acceleration;
    gains_.closing_delay = limits_.velocity_time_constant + 0.5 * control_period_;
  }
  machine_->current.follower = robot;
  Machine* machine = machine_.get();
  using Automaton = Machine::Automaton;
  Automaton::Builder builder;
  const auto flow = [machine](const Context&) { return machine->current; };
  const auto enter = [machine](double time_s, const Context& context) {
    machine->current = context.proposed;
    machine->entered_at = time_s;
    if (context.proposed.mode == FollowerMode::kCollisionRecovery) machine->contact_bearing = context.contact_bearing;
  };
  const auto proposes = [](FollowerMode mode) {
    return [mode](const Context& context) { return context.proposed.mode == mode; };
  };
  const auto other_leaders = [machine](const Context& context) {
    return context.proposed.mode == machine->current.mode && context.proposed != machine->current;
  };
  builder.AddMode("formation").SetInitialSubmode("SBC");
  for (FollowerMode mode : kFormationModes) {
    builder.AddMode(ModeName(mode), "formation").SetFlow(flow).SetOnEntry(enter).SetDwellTime(scenario.switching.dwell);
  }
  // No dwell on SDoC: its collision transition must not wait (δ_safe has hysteresis).
  builder.AddMode("SDoC").SetFlow(flow).SetOnEntry(enter);
  builder.AddMode("AutonNavig").SetFlow(flow).SetOnEntry(enter);
  builder.AddMode("CollisionRecovery").SetFlow(flow).SetOnEntry(enter);
  // Between formation-keeping controllers: declared on each submode, so its dwell applies.
  for (FollowerMode from : kFormationModes) {
    for (FollowerMode to : kFormationModes) {
      if (from != to) builder.AddTransition(std::string("to_") + ModeName(to), ModeName(from), ModeName(to), proposes(to));
    }
    builder.AddTransition("leader_change", ModeName(from), ModeName(from), other_leaders).AllowSelfTransition();
  }
  // A leader the active formation mode uses is gone (not in view, stale, its
  // process lost): the mode cannot run, so the dwell that guards against
  // chatter between working modes does not apply. Declared on the composite,
  // to the proposed formation mode (re-entering it for another leader).
  for (FollowerMode to : kFormationModes) {
    // (The context is computed once per step; `machine->current` is what the
    // entry just set, so the guard holds once.)
    builder.AddTransition(std::string("leader_lost_to_") + ModeName(to), "formation", ModeName(to),
                          [to, machine](const Context& context) {
                            return context.current_leader_lost && context.proposed.mode == to &&
                                   context.proposed != machine->current;
                          });
  }
  // Out of formation keeping for obstacle, lost leaders or collision: on the composite mode.
  for (FollowerMode to : kOtherModes) {
    builder.AddTransition(std::string("to_") + ModeName(to), "formation", ModeName(to), proposes(to))
        .SetPriority(to == FollowerMode::kCollisionRecovery ? 10 : 1);
  }
  // From the other main modes to anything the selector proposes.
  for (FollowerMode from : kOtherModes) {
    for (FollowerMode to : {FollowerMode::kSeparationBearing, FollowerMode::kSeparationSeparation, FollowerMode::kDilation,
                            FollowerMode::kSeparationObstacle, FollowerMode::kAutonomousNavigation,
                            FollowerMode::kCollisionRecovery}) {
      if (from == to) continue;
      Machine::Automaton::Predicate guard = proposes(to);
      if (from == FollowerMode::kCollisionRecovery) {
        // The back-off-and-turn manoeuvre is finished before anything else.
        guard = [to](const Context& context) { return context.recovery_done && context.proposed.mode == to; };
      }
      builder.AddTransition(std::string("to_") + ModeName(to), ModeName(from), ModeName(to), guard)
          .SetPriority(to == FollowerMode::kCollisionRecovery ? 10 : 1);
    }
    if (from != FollowerMode::kCollisionRecovery) {
      builder.AddTransition("leader_change", ModeName(from), ModeName(from), other_leaders).AllowSelfTransition();
    }
  }
  builder.SetInitialMode("AutonNavig");
  builder.SetTransitionValue([](const Context& context) { return context.lyapunov; });
  machine_->automaton.emplace(builder.Build());
}

FollowerControl::~FollowerControl() = default;
FollowerControl::FollowerControl(FollowerControl&&) noexcept = default;

void FollowerControl::SetFormation(const FormationShape& formation) {
  // The transition starts at the next Step, from the measured (l, ψ) of
  // every leader then seen (StartTransition).
  transition_.start_time = std::numeric_limits<double>::quiet_NaN();
  transition_.from.clear();
  transition_.pending = true;
  formation_ = formation;
}

SeparationBearing FollowerControl::FinalTarget(int leader) const {
  const std::optional<SeparationBearing> edge = formation_.Target(leader, robot_);
  return edge ? *edge : formation_.Desired(leader, robot_);
}

double FollowerControl::LeadersDistance(int first, int second) const {
  // R_k's place seen from R_i: the edge i → k's target if H has it (a
  // config's l_m/psi_deg), else the shape's; P_k is its centre plus (d, 0)
  // at the equilibrium's aligned headings (formation_shape.h).
  const std::optional<SeparationBearing> edge = formation_.Target(first, second);
  const SeparationBearing place = edge ? *edge : formation_.Desired(first, second);
  return std::hypot(place.separation * std::cos(place.bearing) - formation_.d(),
                    place.separation * std::sin(place.bearing));
}

void FollowerControl::StartTransition(const FollowerInputs& inputs) {
  if (!transition_.pending) return;
  transition_.pending = false;
  transition_.start_time = inputs.time_s;
  transition_.from.clear();
  for (const LeaderView& view : inputs.leaders) {
    if (!view.usable || !std::isfinite(view.range) || !std::isfinite(view.bearing) ||
        !std::isfinite(view.relative_heading)) {
      continue;
    }
    const auto state =
        controllers::SeparationBearingFromFollowerView(view.range, view.bearing, view.relative_heading, gains_.d);
    if (!(state.separation > 0.0) || !std::isfinite(state.bearing)) continue;
    const SeparationBearing measured{state.separation, state.bearing};
    transition_.from[view.leader] =
        transition_time_ > 0.0 ? FromLeaderFrame(measured, view.relative_heading) : measured;
  }
}

TransitionReference FollowerControl::DesiredOf(int leader, double time_s) const {
  const SeparationBearing target = FinalTarget(leader);
  const auto it = transition_.from.find(leader);
  if (it == transition_.from.end() || !std::isfinite(transition_.start_time)) return {target, 0.0, 0.0, true};
  // P_j^d moves from where R_j was at the change to its new place.
  const double elapsed = time_s - transition_.start_time;
  if (transition_time_ > 0.0) return SmoothPlaceTransition(it->second, target, elapsed, transition_time_);
  return PolarRamp(it->second, target, elapsed, kPolarRampSpeed);
}

controllers::ControlOutput FollowerControl::Law(const ControllerChoice& choice, const FollowerInputs& inputs,
                                                double* lyapunov) {
  const auto view_of = [&](int leader) -> const LeaderView* {
    for (const LeaderView& view : inputs.leaders) {
      if (view.leader == leader && view.usable) return &view;
    }
    return nullptr;
  };
  const auto state_of = [&](const LeaderView& view) {
    return controllers::SeparationBearingFromFollowerView(view.range, view.bearing, view.relative_heading, gains_.d);
  };
  // Without feed-forward (gains.feed_forward false) every law runs on
  // v_i = ω_i = 0: pure feedback on the estimated relative state; with
  // gains.feed_forward_turn_rate false on ω_i = 0 only.
  const auto fed_forward = [this](const LeaderView& view) {
    return controllers::VelocityCommand{view.v, feed_forward_turn_rate_ ? view.omega : 0.0};
  };
  const auto velocity_of = [&](const LeaderView& view) -> std::optional<controllers::VelocityCommand> {
    if (!feed_forward_ || !view.velocity_valid) return std::nullopt;
    return fed_forward(view);
  };
  const auto desired = [&](int leader) { return DesiredOf(leader, inputs.time_s); };
  // The smooth transition's places are in the frame halfway between the two
  // headings (formation_transition.h); the laws' ψ are in R_i's.
  const auto in_leader_frame = [this](const TransitionReference& reference, const LeaderView& view) {
    return !reference.done && transition_time_ > 0.0 ? ToLeaderFrame(reference.desired, view.relative_heading)
                                                     : reference.desired;
  };
  // The place moved sideways past an obstacle beside the path (pass_clearance.h),
  // across the leader's frame: the shape's frame at the formation's equilibrium.
  const auto passing = [this](const SeparationBearing& place) {
    const double offset = pass_.offset();
    if (offset == 0.0) return place;
    const double x = place.separation * std::cos(place.bearing);
    const double y = place.separation * std::sin(place.bearing) + offset;
    return SeparationBearing{std::hypot(x, y), std::atan2(y, x)};
  };
  controllers::ControlOutput stop;
  switch (choice.mode) {
    case FollowerMode::kSeparationBearing: {
      const LeaderView* view = view_of(choice.leader);
      if (view == nullptr) return stop;
      const TransitionReference target = desired(choice.leader);
      const SeparationBearing place = passing(in_leader_frame(target, *view));
      const controllers::SeparationBearingTarget goal{place.separation, place.bearing, target.separation_rate,
                                                      target.bearing_rate};
      const auto state = state_of(*view);
      *lyapunov = controllers::LeaderFollowerLyapunov(state, goal);
      return controllers::SeparationBearingControl(state, goal, velocity_of(*view), gains_);
    }
    case FollowerMode::kSeparationSeparation:
    case FollowerMode::kDilation: {
      const LeaderView* first = view_of(choice.leader);
      const LeaderView* second = view_of(choice.second_leader);
      if (first == nullptr || second == nullptr) return stop;
      const TransitionReference reference_a = desired(choice.leader), reference_b = desired(choice.second_leader);
      SeparationBearing a = in_leader_frame(reference_a, *first), b = in_leader_frame(reference_b, *second);
      if (choice.mode == FollowerMode::kSeparationSeparation) {
        a = passing(a);
        b = passing(b);
      }
      const controllers::VelocityCommand middle =
          feed_forward_ && second->velocity_valid ? fed_forward(*second) : controllers::VelocityCommand{};
      const auto sa = state_of(*first), sb = state_of(*second);
      // V3 of eq. 23 without its orientation term: the separation errors.
      *lyapunov = 0.5 * (std::pow(a.separation - sa.separation, 2) + std::pow(b.separation - sb.separation, 2));
      if (choice.mode == FollowerMode::kSeparationSeparation) {
        return controllers::SeparationSeparationFollowerControl(
            sa, sb, a.separation, b.separation, velocity_of(*first), middle, gains_, {},
            {reference_a.separation_rate, reference_b.separation_rate});
      }
      return controllers::DilationFollowerControl(sa, sb, a.bearing, b.bearing, velocity_of(*first), middle, gains_);
    }
    case FollowerMode::kSeparationObstacle: {
      const LeaderView* view = view_of(choice.leader);
      if (view == nullptr || !inputs.obstacle.valid) return stop;
      const double x = inputs.obstacle.distance * std::cos(inputs.obstacle.direction);
      const double y = inputs.obstacle.distance * std::sin(inputs.obstacle.direction);
      const SeparationBearing target = desired(choice.leader).desired;
      return controllers::SeparationObstacleControl(state_of(*view), controllers::ObstacleStateFromBodyPoint(x, y, gains_.d),
                                                    {target.separation, delta_o_}, velocity_of(*view), gains_);
    }
    case FollowerMode::kAutonomousNavigation: {
      controllers::ObstacleReading reading;
      reading.valid = inputs.obstacle.valid;
      reading.nearest = {inputs.obstacle.distance * std::cos(inputs.obstacle.direction),
                         inputs.obstacle.distance * std::sin(inputs.obstacle.direction)};
      controllers::AutonomousNavigationParams navigation;
      std::optional<controllers::BodyPoint> goal;
      if (goal_) {
        goal = goal_->point;
        navigation.pursuit.standoff = goal_->standoff;
        navigation.pursuit.max_speed = std::min(navigation.pursuit.max_speed, limits_.max_speed);
      }
      controllers::ControlOutput out;
      out.command = controllers::NavigateAutonomously(goal, reading, navigation);
      return out;
    }
    case FollowerMode::kCollisionRecovery: {
      controllers::ControlOutput out;
      out.command = controllers::RecoverFromCollision(inputs.time_s - machine_->entered_at, machine_->contact_bearing,
                                                      recovery_)
                        .command;
      return out;
    }
  }
  return stop;
}

void FollowerControl::UpdateGoal(const FollowerInputs& inputs, const ControllerChoice& preferred) {
  const double dt = std::isfinite(previous_time_) ? std::clamp(inputs.time_s - previous_time_, 0.0, 1.0) : 0.0;
  // The leader to head for: H's, else the nearest with a usable estimate.
  const LeaderView* chosen = nullptr;
  for (const LeaderView& view : inputs.leaders) {
    if (!view.usable || !std::isfinite(view.range) || !std::isfinite(view.bearing)) continue;
    const bool preferred_leader = view.leader == preferred.leader || view.leader == preferred.second_leader;
    const bool chosen_preferred =
        chosen != nullptr && (chosen->leader == preferred.leader || chosen->leader == preferred.second_leader);
    if (chosen == nullptr || (preferred_leader && !chosen_preferred) ||
        (preferred_leader == chosen_preferred && view.range < chosen->range)) {
      chosen = &view;
    }
  }
  if (chosen != nullptr) {
    LeaderGoal goal;
    goal.point = {chosen->range * std::cos(chosen->bearing), chosen->range * std::sin(chosen->bearing)};
    goal.relative_heading = std::isfinite(chosen->relative_heading) ? chosen->relative_heading : 0.0;
    if (chosen->velocity_valid) goal.velocity = {chosen->v, chosen->omega};
    const std::optional<SeparationBearing> edge = formation_.Target(chosen->leader, robot_);
    goal.standoff = edge ? edge->separation : formation_.Desired(chosen->leader, robot_).separation;
    goal_ = goal;
    return;
  }
  if (!goal_) return;
  goal_->age += dt;
  if (goal_->age > kGoalLifetime) {
    goal_.reset();
    return;
  }
  // Dead reckoning over dt (first order): the leader moves along its heading
  // at its last estimated speed, the follower by the command it gave last.
  LeaderGoal& g = *goal_;
  const double leader_dx = g.velocity.v * dt * std::cos(g.relative_heading);
  const double leader_dy = g.velocity.v * dt * std::sin(g.relative_heading);
  const double x = g.point.x + leader_dx - previous_command_.v * dt;
  const double y = g.point.y + leader_dy;
  const double turn = -previous_command_.omega * dt;
  g.point = {std::cos(turn) * x - std::sin(turn) * y, std::sin(turn) * x + std::cos(turn) * y};
  g.relative_heading = controllers::WrapAngle(g.relative_heading + (g.velocity.omega - previous_command_.omega) * dt);
}

FollowerStep FollowerControl::Step(const FollowerInputs& inputs) {
  FollowerStep step;
  // What H asks of this robot in the active formation.
  const ControlGraph& graph = formation_.graph();
  const ControllerChoice preferred = robot_ <= graph.robot_count() && !graph.Leaders(robot_).empty()
                                         ? ChoiceFromEdges(robot_, graph.ControllerOf(robot_), graph.Leaders(robot_))
                                         : ControllerChoice{FollowerMode::kAutonomousNavigation, 0, 0, robot_};
  UpdateGoal(inputs, preferred);
  StartTransition(inputs);
  FollowerObservation observation;
  for (const LeaderView& view : inputs.leaders) {
    // The wake rule (follower_mode_selector.h) judges the formation's own
    // desired place, not a transition's intermediate one.
    const SeparationBearing target = FinalTarget(view.leader);
    observation.leaders.push_back(
        {view.leader, view.usable, view.range, view.bearing, target.separation, target.bearing});
  }
  observation.obstacle = inputs.obstacle;
  observation.safety_hold_bearing = inputs.safety_hold_bearing;
  observation.places_moving = transition_time_ > 0.0 && std::isfinite(transition_.start_time) &&
                              inputs.time_s - transition_.start_time < transition_time_;
  // The selector's leaders-in-place rule holds only where the laws hold the
  // shape while moving: with both leaders' velocities fed forward.
  const auto with_velocity = [&](int leader) {
    for (const LeaderView& view : inputs.leaders) {
      if (view.leader == leader) return view.velocity_valid;
    }
    return false;
  };
  if (preferred.LeaderCount() == 2 && feed_forward_ && with_velocity(preferred.leader) &&
      with_velocity(preferred.second_leader)) {
    observation.leaders_distance_desired = LeadersDistance(preferred.leader, preferred.second_leader);
  }
  const ModeDecision decision = selector_.Decide(observation, preferred);
  step.reason = decision.guard;

  Context context;
  context.proposed = decision.choice;
  // What the recovery backs away from: the point the safety filter holds the
  // robot short of, else the obstacle reading's contact.
  context.contact_bearing =
      std::isfinite(inputs.safety_hold_bearing) ? inputs.safety_hold_bearing : inputs.obstacle.direction;
  const auto usable = [&](int leader) {
    for (const LeaderView& view : inputs.leaders) {
      if (view.leader == leader) return view.usable;
    }
    return false;
  };
  const ControllerChoice& current = machine_->current;
  switch (current.mode) {
    case FollowerMode::kSeparationBearing: context.current_leader_lost = !usable(current.leader); break;
    case FollowerMode::kSeparationSeparation:
    case FollowerMode::kDilation:
      context.current_leader_lost = !usable(current.leader) || !usable(current.second_leader);
      break;
    default: break;
  }
  context.recovery_done = machine_->current.mode != FollowerMode::kCollisionRecovery ||
                          controllers::RecoverFromCollision(inputs.time_s - machine_->entered_at, 0.0, recovery_).done;
  machine_->automaton->Step(inputs.time_s, context);
  step.transitions = machine_->automaton->DrainTransitions();
  step.choice = machine_->current;
  step.mode = ToString(step.choice);

  {
    // The obstacle point from P, on the axes of the leader's frame (the
    // shape's at equilibrium): the track and the offset are the formation's,
    // not turned with the robot's own heading (pass_clearance.h).
    double heading = 0.0;  // θ_j − θ_i; the body's own axes without a leader in view
    for (const LeaderView& view : inputs.leaders) {
      if (view.usable && std::isfinite(view.relative_heading)) {
        heading = -view.relative_heading;
        break;
      }
    }
    const double x = inputs.obstacle.distance * std::cos(inputs.obstacle.direction) - gains_.d;
    const double y = inputs.obstacle.distance * std::sin(inputs.obstacle.direction);
    pass_.Update(inputs.time_s, inputs.obstacle.valid, std::cos(heading) * x - std::sin(heading) * y,
                 std::sin(heading) * x + std::cos(heading) * y);
  }
  controllers::ControlOutput law = Law(step.choice, inputs, &step.lyapunov);
  step.status = law.status;
  if (grasp_offset_ != 0.0 && law.status == controllers::ControlStatus::kOk && IsFormationMode(step.choice.mode)) {
    // The grasp's squeeze (controllers/grasp_pressure.h): pressed against
    // the carried object by its offset beyond the law's command, while the
    // leader it keeps its place to — whose pace the law fed forward — moves
    // forward; the law's curvature is kept.
    for (const LeaderView& view : inputs.leaders) {
      if (view.leader != step.choice.leader) continue;
      if (view.velocity_valid && view.v > 0.0) law.command = controllers::WithGraspPressure(law.command, grasp_offset_);
      break;
    }
  }
  step.saturation = controllers::SaturateCommand(law.command, limits_, previous_v_, control_period_);
  step.command = step.saturation.command;
  previous_v_ = step.command.v;
  previous_command_ = step.command;
  previous_time_ = inputs.time_s;
  return step;
}

}  // namespace omniform::formation
