#pragma once
// The time orchestrator: owns the sim clock and grants windows [t0, t1).
//
// It waits until every expected participant has joined, then grants window
// k, waits for DONE(k) from all, and grants k+1 at once (or at the pace of
// --rtf). Window length: next-event scheduling, t1 = min over participants
// of their next-needed time, bounded by max_window and the run's end (never
// shorter than 1 us). Grants are re-sent to participants whose DONE is
// missing after `resend_after`; a participant silent (no DONE, no
// heartbeat) past `hard_timeout` aborts the run, naming it and the last
// window it finished.
#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/participant.hpp"
#include <shoal/grant_t.hpp>

namespace shoal::orchestrator {

using runtime::WallClock;

struct OrchestratorParams {
  std::string run_id;
  std::vector<std::string> participants;       // expected names
  std::int64_t duration_utime{60'000'000};      // run length, sim us
  std::int64_t max_window_utime{200'000};       // longest window granted, sim us
  double rtf{0.0};                              // 0 = as fast as possible, else sim s per wall s
  std::chrono::microseconds resend_after{20000};
  std::chrono::microseconds hard_timeout{3'000'000};
  std::chrono::microseconds join_timeout{10'000'000};  // all participants must join within this
};

struct ParticipantRecord {
  std::string name;
  std::string kind;
  bool joined{false};
  std::int64_t last_done_window{-1};
  std::int64_t next_needed_utime{-1};
  std::int64_t windows{0};
  std::int64_t grant_resends{0};          // grants re-sent because this DONE was late
  std::int64_t duplicate_dones{0};        // DONE(k) received more than once
  std::int32_t resends_requested{0};      // as reported by the participant
  std::int32_t duplicates_dropped{0};     // as reported by the participant
  std::int32_t done_repeats{0};           // as reported by the participant
  std::vector<std::uint64_t> state_hashes; // state hash after every window (determinism)
  WallClock::time_point last_heard{};
  std::string waiting_on;
};

enum class RunStatus { kWaitingForJoins, kRunning, kComplete, kAborted };

class Orchestrator {
 public:
  Orchestrator(runtime::Bus& bus, OrchestratorParams params);

  // Timers: grant retransmission, pacing, timeouts. Call every loop turn.
  void Poll(WallClock::time_point now);

  RunStatus status() const { return status_; }
  bool finished() const { return status_ == RunStatus::kComplete || status_ == RunStatus::kAborted; }
  std::int64_t sim_utime() const { return t0_; }
  std::int64_t windows() const { return window_ + 1; }
  const std::string& abort_reason() const { return abort_reason_; }
  const std::string& culprit() const { return culprit_; }
  const std::map<std::string, ParticipantRecord>& records() const { return records_; }
  const OrchestratorParams& params() const { return params_; }
  // Wall seconds from the first grant to the end.
  double wall_s() const;

  // Abort from outside (a node that cannot go on, the launcher on a dead child).
  void Abort(const std::string& culprit, const std::string& reason);

 private:
  void HandleJoin(const std::string& name, const std::string& kind, const std::string& run_id);
  void HandleDone(const struct DoneView& d);
  void GrantNext(WallClock::time_point now);
  void SendGrant();
  void End(bool aborted, const std::string& reason);
  std::int64_t NextT1() const;

  runtime::Bus& bus_;
  OrchestratorParams params_;
  std::map<std::string, ParticipantRecord> records_;
  RunStatus status_{RunStatus::kWaitingForJoins};
  std::int64_t window_{-1};
  std::int64_t t0_{0}, t1_{0};
  std::size_t pending_{0};
  shoal::grant_t grant_{};
  bool grant_pending_{false};  // all DONE(k) in; next grant waits for pacing
  WallClock::time_point started_{}, first_grant_{}, ended_{}, next_resend_{}, window_sent_{};
  std::string abort_reason_, culprit_;
};

}  // namespace shoal::orchestrator
