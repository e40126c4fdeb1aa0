#pragma once
// The live view's hand on the bus (formation_view, formation_sim --view;
// live_view.h): a live object that passes each message to a LiveViewModel and
// does nothing else, so that the bus and a lockstep run never wait for the
// drawing (docs/DESIGN.md "Live objects", "Command-line tools").
//
// @system LiveViewAgent
// @input  R<i>.POSE_TRUTH, R<i>.MODE, R<i>.IMAGE for each robot i given;
//         TEAM.POSE, SIM.CLOCK, SIM.RUN_INFO
// @output the model's state (no message)
// @endsystem
//
// Each handler takes O(1) under the model's lock (a frame is copied once into
// a shared message, outside the lock, never decoded here). The mailboxes are
// bounded: one frame per robot waits at most (the newest), a few small
// messages per channel; what the bound drops is counted (MailboxDrops()) and
// the drawing side adds it to the model's dropped updates.
#include <cstdint>
#include <vector>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/live_object.h"
#include "omniform/report/live_view.h"

namespace omniform::report {

class LiveViewAgent final : public agents::LiveObject {
 public:
  /// Subscribes for robots `robots` (ids; empty: 1..kMaxLiveRobots). `model`
  /// must outlive the agent.
  LiveViewAgent(agents::Bus& bus, agents::Clock& clock, LiveViewModel& model, std::vector<int> robots);
  ~LiveViewAgent() override;

  /// Messages the bounded mailboxes dropped so far. Thread-safe.
  uint64_t MailboxDrops() const;

 private:
  LiveViewModel& model_;
  std::vector<agents::Bus::SubscriptionId> subscriptions_;
};

}  // namespace omniform::report
