#include "shoal/runtime/participant.hpp"

#include <shoal/abort_t.hpp>
#include <shoal/heartbeat_t.hpp>
#include <shoal/join_t.hpp>
#include <shoal/run_end_t.hpp>

namespace shoal::runtime {

Participant::Participant(Bus& bus, std::string name, std::string kind, std::string run_id,
                         ProtocolTiming timing)
    : bus_(bus), name_(std::move(name)), kind_(std::move(kind)), run_id_(std::move(run_id)),
      timing_(timing) {
  bus_.Subscribe<shoal::grant_t>("SHOAL_GRANT", [this](const shoal::grant_t& g, const std::string&) {
    if (g.run_id == run_id_) HandleGrant(g);
  });
  bus_.Subscribe<shoal::run_end_t>("SHOAL_RUN_END", [this](const shoal::run_end_t& e, const std::string&) {
    if (e.run_id != run_id_ || ended_) return;
    ended_ = true;
    if (on_end_) on_end_(e.aborted, e.reason);
  });
  bus_.Subscribe<shoal::abort_t>("SHOAL_ABORT", [this](const shoal::abort_t& a, const std::string&) {
    if (a.run_id != run_id_ || ended_) return;
    ended_ = true;
    if (on_end_) on_end_(true, a.reason);
  });
}

void Participant::HandleGrant(const shoal::grant_t& g) {
  granted_once_ = true;
  if (g.window == window_.index) {
    // Under sustained loss the orchestrator sends each grant twice (naming
    // nobody; a re-sent grant names whom it lacks); a redundant participant
    // has then already sent its DONE twice and does not answer the copy.
    // (A third copy naming nobody, from an orchestrator that named nobody
    // when everyone was late, is answered.)
    if (g.missing.empty() && ++grant_copies_ == 2 && redundant_ && !in_window_ && have_done_) return;
    // Repeated grant: the orchestrator lost our DONE (or it is still coming).
    // It names whose DONE it lacks; nobody named = everyone.
    bool named = g.missing.empty();
    for (const auto& m : g.missing) named = named || m == name_;
    if (!named) return;
    if (!in_window_ && have_done_) {
      ++stats_.done_repeats;
      last_done_.done_repeats = stats_.done_repeats;
      bus_.Publish("SHOAL_DONE", last_done_);
    } else {
      // Still working: the orchestrator is backing off on us, so a lost
      // DONE would cost its next, longer timeout. Finish sends it twice.
      regranted_ = true;
      ++stats_.duplicates_dropped;
    }
    return;
  }
  if (g.window < window_.index || in_window_) {
    ++stats_.duplicates_dropped;  // stale, or a grant racing ahead of our DONE
    return;
  }
  // Redundant while one of the last 8 windows' grants came twice: a window
  // with a copy lost does not switch it off (both copies came in none of 8
  // with probability (1 - (1 - p)^2)^8: 3 % at 40 % loss, 3 windows gave 26 %).
  twice_ = static_cast<std::uint8_t>((twice_ << 1) | (g.window == window_.index + 1 && grant_copies_ >= 2 ? 1 : 0));
  redundant_ = twice_ != 0;
  grant_copies_ = 1;
  window_ = Window{g.window, g.t0_utime, g.t1_utime, g.final != 0};
  in_window_ = true;
  regranted_ = false;
  waiting_on_.clear();
  next_heartbeat_ = WallClock::now() + timing_.heartbeat_every;
  if (on_window_) on_window_(window_);
}

void Participant::Finish(std::int64_t next_needed_utime, std::uint64_t state_hash) {
  if (!in_window_) return;
  in_window_ = false;
  ++stats_.windows;
  last_done_ = shoal::done_t{};
  last_done_.utime = window_.t1_utime;
  last_done_.run_id = run_id_;
  last_done_.sender = name_;
  last_done_.seq = window_.index;
  last_done_.window = window_.index;
  last_done_.next_needed_utime = next_needed_utime;
  last_done_.state_hash = static_cast<std::int64_t>(state_hash);
  have_done_ = true;
  SendDone();
  if (regranted_) {
    ++stats_.done_repeats;
    last_done_.done_repeats = stats_.done_repeats;
    bus_.Publish("SHOAL_DONE", last_done_);
  } else if (redundant_) {
    bus_.Publish("SHOAL_DONE", last_done_);  // lost only if both copies are
  }
}

void Participant::SendDone() {
  last_done_.resends_requested = stats_.resends_requested;
  last_done_.duplicates_dropped = stats_.duplicates_dropped;
  last_done_.done_repeats = stats_.done_repeats;
  last_done_.send_failures = static_cast<std::int32_t>(bus_.send_failures());
  bus_.Publish("SHOAL_DONE", last_done_);
}

void Participant::Poll(WallClock::time_point now) {
  if (ended_) return;
  if (!granted_once_ && now >= next_join_) {
    shoal::join_t j{};
    j.utime = 0;
    j.run_id = run_id_;
    j.sender = name_;
    j.seq = join_seq_++;
    j.kind = kind_;
    j.protocol_version = 2;
    j.outputs = outputs_;
    j.n_outputs = static_cast<std::int32_t>(j.outputs.size());
    bus_.Publish("SHOAL_JOIN", j);
    next_join_ = now + timing_.join_every;
  }
  if (!granted_once_) bus_.WakeBy(next_join_);
  if (in_window_ && now >= next_heartbeat_) {
    shoal::heartbeat_t h{};
    h.utime = window_.t0_utime;
    h.run_id = run_id_;
    h.sender = name_;
    h.seq = hb_seq_++;
    h.window = window_.index;
    h.waiting_on = waiting_on_;
    bus_.Publish("SHOAL_HEARTBEAT", h);
    next_heartbeat_ = now + timing_.heartbeat_every;
  }
  if (in_window_) bus_.WakeBy(next_heartbeat_);
}

}  // namespace shoal::runtime
