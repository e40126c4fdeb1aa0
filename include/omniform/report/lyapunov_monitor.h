#pragma once
// The stability monitor of paper §IV-B on the simulator's truth: each
// follower's Lyapunov function over the run, its mode switches (R<i>.MODE
// transitions), and whether V rose at them. The paper's claim (eq. 23 and the
// argument after eq. 24): V3 is a common Lyapunov function of the modes q1–q3
// of R3, so V does not rise when R3 switches between them; V is allowed to
// rise only where the switching strategy leaves the formation on purpose, for
// an obstacle (SD_oC, eqs. 12–13). The controllers publish a V computed from
// their estimates (mode_t.lyapunov); this one is computed from the truth of
// run_series.h at every row, so that estimation error cannot hide a rise.
//
// The function of a follower R_i at a row, from the edges of the formation
// then in force into R_i (the leaders with a desired separation, run_series.h):
//   one edge j → i (SB_jiC, or SD_jioC's pair; a convoy link, eq. 10's term):
//       eq. 8 with P12 = ½ I:  V = ½ (e_l² + e_ψ² + (θ_j − θ_i)²),
//       e_l = l_ji^d − l_ji, e_ψ = wrap(ψ_ji^d − ψ_ji)
//       — R2 of the triangle (V12 of eq. 23), every follower of the in-line convoy;
//   two edges a → i, b → i, a < b (S_ai S_bi C, dilation):
//       V3 of eq. 23: V = ½ (e1² + e4² + e3²), e1 = l_ai^d − l_ai,
//       e4 = l_bi^d − l_bi, e3 = θ_a − θ_i — R3 of the triangle (a = 1, b = 2).
// For the three-robot triangle the team's V of eq. 23 is V(R2) + V(R3). The
// desired values are those of the formation's edges, not of the mode the
// follower is in: the function is common to the modes q1–q3 (SB13C, SB23C
// and S13S23C are judged by the same V3), as the paper's argument requires.
// A row without the truth of a leader in force, or without any edge in
// force, has no V.
//
// A switch at t_s is judged by the V samples around it. The truth is
// continuous through a mode switch, and so is V (its function does not
// change with the mode): a switch cannot make V jump, only change its slope.
// So "V rose at the switch" compares
//   V_before = V at the last row before t_s, with
//   V_after  = max V over the rows in [t_s, t_s + kLyapunovRiseWindow],
// and the switch is a rise when V_after > V_before + tolerance, tolerance =
// max(kLyapunovRiseFloor, kLyapunovRiseRelative · V_before). The window is
// the controller's dwell (switching.dwell_s, 0.5 s by default): the new mode
// alone acts in it, for more than three of the truck's velocity time
// constants (0.15 s). The floor is what the estimates allow: the controllers
// drive their *estimated* errors down (V̇ ≤ 0 holds for those, Theorems 1
// and 3), and the truth differs from the estimate by the paper's 3.2–5.5 %
// separation error — ½ (0.045 m)² ≈ 1e-3 on a 1 m separation. The relative
// part lets V move by the same share of its value when it is large.
// A switch is not judged when the function changes in [t_s −
// kFormationChangeGrace, t_s + kLyapunovRiseWindow] (a formation change:
// other edges or desired values — V of another formation, whose
// equilibrium the team has only begun to approach; the follower's switch
// follows the TEAM.FORMATION that causes it by a tick or more; the grace is
// the verdict's, run_metrics.h), when a side of it is AutonNavig or
// CollisionRecovery (no leader: outside the paper's argument), when V is
// missing in the window or before it, or when the window reaches past the
// end of the run.
//
// Obstacle encounters: a maximal stretch of the follower's obstacle-avoidance
// modes (IsObstacleAvoidanceMode, run_metrics.h) whose gaps are shorter than
// kObstacleEncounterGap — the follower has not re-converged to its formation
// between them. A switch is inside an encounter when it lies in
// [start − kObstacleEncounterMargin, end + kObstacleEncounterMargin] of one
// (the approach and the re-convergence belong to the encounter; the margin is
// kFormationChangeGrace's e⁻³ ≈ 5 % of the closed loop ż = k (z_d − z) at
// k = 1/s); else outside. An encounter's switches are those in [start, end]:
// its entry and its exit, two when it does not chatter.
//
// Units: seconds since the run's start, metres, radians; V mixes them as the
// paper does. Pure: no I/O.
#include <optional>
#include <string>
#include <vector>

#include "omniform/report/run_series.h"

namespace omniform::report {

inline constexpr double kLyapunovRiseWindow = 0.5;    ///< [s] (above)
inline constexpr double kLyapunovRiseFloor = 1e-3;    ///< V units (above)
inline constexpr double kLyapunovRiseRelative = 0.1;  ///< share of V_before (above)
inline constexpr double kObstacleEncounterGap = 3.0;     ///< [s]
inline constexpr double kObstacleEncounterMargin = 3.0;  ///< [s]

/// V of one row; empty where it has none (above).
struct LyapunovSample {
  double t = 0.0;            ///< [s]
  std::optional<double> v;
  /// "eq. 8" (one edge in force) or "eq. 23" (V3, two edges in force); "" without V.
  std::string function;
};

struct LyapunovSwitch {
  double t = 0.0;  ///< [s] start of the new mode
  std::string from, to;
  std::optional<double> v_before;  ///< V at the last row before t
  std::optional<double> v_after;   ///< max V over [t, t + kLyapunovRiseWindow]
  bool judged = false;             ///< false: see above (then `rose` is false)
  bool at_formation_change = false;  ///< not judged because the function changed near it
  bool rose = false;
  bool in_obstacle_encounter = false;
};

struct ObstacleEncounter {
  double start = 0.0, end = 0.0;  ///< [s] first obstacle mode's start, last one's end
  int switches = 0;               ///< in [start, end]
};

struct FollowerLyapunov {
  int id = 0;
  std::vector<LyapunovSample> samples;  ///< one per row of the follower, same order
  std::vector<LyapunovSwitch> switches;  ///< every mode switch (RobotSeries::modes after the first)
  std::vector<ObstacleEncounter> encounters;
  int judged = 0;
  int rises = 0;
  int rises_in_obstacles = 0;
  int rises_outside_obstacles = 0;
  int at_formation_change = 0;
  /// The largest V_after − V_before over the judged switches outside encounters; empty without one.
  std::optional<double> largest_rise_outside_obstacles;
  /// The most switches in one encounter; empty without an encounter.
  std::optional<int> encounter_switches_max;
};

/// The monitor of every follower (a robot with leaders) with R<i>.MODE, ascending id.
std::vector<FollowerLyapunov> MonitorLyapunov(const RunSeries& series);

/// V of `robot` at each of its rows (above), the leaders' truth taken from
/// `series` at the same utime.
std::vector<LyapunovSample> LyapunovSamples(const RunSeries& series, const RobotSeries& robot);

}  // namespace omniform::report
