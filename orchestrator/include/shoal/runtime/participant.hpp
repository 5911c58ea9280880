#pragma once
// The participant side of the time protocol (docs/PROTOCOL.md; docs/ARCHITECTURE.md, the contracts).
//
//   JOIN (repeated until the first grant)  ->  orchestrator
//   GRANT(k: t0 -> t1)                     <-  orchestrator (re-sent until DONE(k))
//   node works; inputs it lacks are re-requested after `resend_after`
//   DONE(k, next_needed, state_hash)       ->  orchestrator
//   a repeated GRANT(k) after DONE(k)       ->  the cached DONE(k) again, when the
//                                              grant names it (or names nobody)
//   HEARTBEAT while inside a window (names what it waits on)
//
// The JOIN declares the stamped streams the node publishes (DeclareOutputs),
// so the orchestrator can follow a wait chain to its root.
//
// Handlers only record; the node's OnWindow runs from the handler of the
// first GRANT(k) and may finish later (Finish) once its inputs arrived, so
// no node ever blocks and any set of nodes can share one thread.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/retransmit.hpp"
#include <shoal/grant_t.hpp>
#include <shoal/done_t.hpp>

namespace shoal::runtime {



struct Window {
  std::int64_t index{-1};
  std::int64_t t0_utime{0};
  std::int64_t t1_utime{0};
  bool final{false};
};

struct ProtocolTiming {
  std::chrono::microseconds resend_after{20000};     // first retransmission timeout, before any round trip is measured
  std::chrono::microseconds heartbeat_every{250000}; // liveness while inside a window
  std::chrono::microseconds join_every{50000};       // JOIN repetition before the first grant
  // Every message arrives (an embedded run's in-process queue, no external
  // process): a timeout can only mean slow work, never a loss, so repeats
  // wait kLosslessRto instead of the adaptive timeout.
  bool lossless{false};
  static constexpr std::chrono::microseconds kLosslessRto{1'000'000};
  // The adaptive timeouts of every stream (runtime/retransmit.hpp).
  RtoParams Rto() const {
    RtoParams p;
    p.initial = resend_after;
    p.max = std::max(p.max, resend_after);
    if (lossless) p.initial = p.min = p.max = kLosslessRto;
    return p;
  }
};

struct ParticipantStats {
  std::int32_t resends_requested{0};
  std::int32_t duplicates_dropped{0};
  std::int32_t done_repeats{0};
  std::int64_t windows{0};
};

class Participant {
 public:
  using WindowHandler = std::function<void(const Window&)>;
  using EndHandler = std::function<void(bool aborted, const std::string& reason)>;

  Participant(Bus& bus, std::string name, std::string kind, std::string run_id,
              ProtocolTiming timing = {});

  void OnWindow(WindowHandler h) { on_window_ = std::move(h); }
  void OnEnd(EndHandler h) { on_end_ = std::move(h); }

  // The node has finished the current window.
  void Finish(std::int64_t next_needed_utime, std::uint64_t state_hash);
  // What the node is waiting for (reported in heartbeats; "" = working):
  // the channel of the stream it lacks, so the orchestrator can find its producer.
  void SetWaitingOn(std::string what) { waiting_on_ = std::move(what); }
  // The stamped streams this node publishes (sent in its JOIN).
  void DeclareOutputs(std::vector<std::string> channels) { outputs_ = std::move(channels); }

  // Timers: JOIN repetition, heartbeats. Call often (every loop turn).
  void Poll(WallClock::time_point now);

  const std::string& name() const { return name_; }
  const std::string& run_id() const { return run_id_; }
  bool ended() const { return ended_; }
  bool in_window() const { return in_window_; }
  const Window& window() const { return window_; }
  // One of the last 8 windows' grants came twice (the orchestrator doubles
  // under sustained loss): the node's DONEs and stamped streams go out twice too.
  bool redundant() const { return redundant_; }
  ParticipantStats& stats() { return stats_; }
  const ParticipantStats& stats() const { return stats_; }

 private:
  void HandleGrant(const shoal::grant_t& g);
  void SendDone();

  Bus& bus_;
  std::string name_, kind_, run_id_;
  ProtocolTiming timing_;
  WindowHandler on_window_;
  EndHandler on_end_;
  Window window_;
  bool in_window_{false};
  bool ended_{false};
  bool granted_once_{false};
  shoal::done_t last_done_{};
  bool have_done_{false};
  bool regranted_{false};  // the current grant was repeated while we worked
  int grant_copies_{0};     // copies of the current window's grant addressed to everyone
  std::uint8_t twice_{0};   // bit k: window (current - 1 - k)'s grant came twice
  bool redundant_{false};
  std::string waiting_on_;
  std::vector<std::string> outputs_;
  std::int64_t join_seq_{0}, hb_seq_{0};
  WallClock::time_point next_join_{}, next_heartbeat_{};
  ParticipantStats stats_;
};

}  // namespace shoal::runtime
