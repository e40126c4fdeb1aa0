#pragma once
// FormationCoordinator: the coordination protocol's change of formation
// (§IV, §VI-B.3, Fig. 18), as a pure core for the Coordinator agent on R_1.
//
// The team holds `initial` (an isosceles triangle in the paper) while
// nothing is ahead of the leader; when R_1's obstacle detector sees an
// obstacle ahead (within ahead_half_angle of its heading) nearer than
// switch_distance, the team switches to `on_obstacle` (an in-line convoy, to
// negotiate a narrow passage); once no obstacle has been nearer than
// switch_distance + hysteresis for clear_time seconds — ahead, and, while in
// `on_obstacle`, in any direction: the passage's walls are abeam of R_1 while
// it is in it and behind it on the way out — it switches back. clear_time
// must cover the rest of the convoy's way out (its length beyond
// switch_distance, at the leader's speed).
// Each change increments `seq` (formation_t.seq). Units: metres, radians,
// seconds of the run's clock.

#include <string>

#include "omniform/config/formation_config.h"
#include "omniform/formation/follower_mode_selector.h"
#include "omniform/hybrid/hysteresis.h"

namespace omniform::formation {

class FormationCoordinator {
 public:
  struct Decision {
    std::string formation;  ///< name of the active formation
    int seq = 0;            ///< changes so far
    bool changed = false;   ///< this update switched
    std::string guard;      ///< why it switched (or the last reason)
  };

  /// `hysteresis`: switching.hysteresis_m. With formations.on_obstacle empty
  /// the coordinator never leaves `initial`.
  FormationCoordinator(const config::FormationsConfig& formations, double hysteresis);

  /// One step with the leader's obstacle detector output at `time_s`.
  Decision Update(double time_s, const ObstacleObservation& leader_obstacle);

  const Decision& current() const { return current_; }

 private:
  std::string initial_;
  std::string on_obstacle_;
  double ahead_half_angle_;
  double clear_time_;
  double switch_distance_;
  double hysteresis_;
  hybrid::Hysteresis obstacle_ahead_;
  double clear_since_ = -1.0;  // time the obstacle was last seen ahead (or -1)
  Decision current_;
};

}  // namespace omniform::formation
