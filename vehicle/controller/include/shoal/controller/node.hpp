#pragma once
// The controller's LCM adapter: subscribes <vehicle>.STATE, answers every new
// stamp with ControllerCore::Step on <vehicle>.COMMAND (same utime, run_id
// copied), and answers a repeated stamp with the cached COMMAND, byte for
// byte (same seq). It is not a time-protocol participant: sim time comes
// from STATE.utime only. It ends on SHOAL_RUN_END or SHOAL_ABORT carrying the
// run_id of the STATEs it answers (or the run_id given up front).
//
// Computing in the handler is allowed here (docs/ARCHITECTURE.md: handlers
// store inputs; this one computes the answer to a NEW stamp) because the answer is a pure function
// of the STATE and the core's state; no node ever waits on the controller
// except the vehicle, which needs exactly this answer.
#include <cstdint>
#include <functional>
#include <string>

#include "shoal/controller/core.hpp"
#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/participant.hpp"
#include "shoal/world/recent.hpp"
#include <shoal/vehicle_command_t.hpp>
#include <shoal/vehicle_state_t.hpp>

namespace shoal::controller {

inline std::string StateChannel(const std::string& vehicle) { return vehicle + ".STATE"; }
inline std::string CommandChannel(const std::string& vehicle) { return vehicle + ".COMMAND"; }

// LCM <-> core copies (the truth field is deliberately not copied). The
// command's VBS is relative to the model's neutral volume (vehicle_command_t):
// vbs_delta_m3 = Output::vbs_volume_m3 - vbs_neutral_m3.
Input ToInput(const shoal::vehicle_state_t& s);
shoal::vehicle_command_t ToCommand(const Output& o, const std::string& run_id, const std::string& sender,
                                   std::int64_t seq, double vbs_neutral_m3);

class ControllerNode {
 public:
  using EventSink = std::function<void(std::int64_t utime, const std::string& vehicle, const std::string& event)>;

  // run_id "" = adopt the run_id of the first STATE. Throws std::invalid_argument for mission external.
  ControllerNode(runtime::Bus& bus, std::string vehicle, ControllerConfig config, const world::Geodetic& origin,
                 std::string run_id = "");

  // Nothing is timed in a controller; present so the node fits an embedded
  // poll loop (the launcher's EmbeddedNode).
  void Poll(runtime::WallClock::time_point /*now*/) {}
  bool ended() const { return ended_; }
  bool aborted() const { return aborted_; }
  const std::string& end_reason() const { return end_reason_; }

  // Called for each mission event of a new COMMAND (e.g. to print a timeline).
  void OnEvent(EventSink sink) { on_event_ = std::move(sink); }

  const ControllerCore& core() const { return core_; }
  const std::string& vehicle() const { return vehicle_; }
  const std::string& run_id() const { return run_id_; }
  const std::string& sender() const { return sender_; }
  std::int64_t commands_sent() const { return seq_; }
  std::int64_t repeats_answered() const { return repeats_; }
  std::int64_t stale_ignored() const { return stale_; }

 private:
  void HandleState(const shoal::vehicle_state_t& s);
  void HandleEnd(const std::string& run_id, bool aborted, const std::string& reason);

  runtime::Bus& bus_;
  std::string vehicle_, sender_, command_channel_, run_id_;
  ControllerCore core_;
  world::Recent<shoal::vehicle_command_t> sent_{ControllerCore::kCacheDepth};  // by window start
  std::int64_t seq_{0};
  std::int64_t repeats_{0};
  std::int64_t stale_{0};
  bool ended_{false};
  bool aborted_{false};
  std::string end_reason_;
  EventSink on_event_;
};

}  // namespace shoal::controller
