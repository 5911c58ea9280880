#include "shoal/orchestrator/orchestrator.hpp"

#include <algorithm>
#include <limits>

#include <shoal/abort_t.hpp>
#include <shoal/done_t.hpp>
#include <shoal/heartbeat_t.hpp>
#include <shoal/join_t.hpp>
#include <shoal/run_end_t.hpp>

namespace shoal::orchestrator {

struct DoneView {
  const shoal::done_t& m;
};

Orchestrator::Orchestrator(runtime::Bus& bus, OrchestratorParams params)
    : bus_(bus), params_(std::move(params)) {
  for (const auto& n : params_.participants) records_[n].name = n;
  bus_.Subscribe<shoal::join_t>("SHOAL_JOIN", [this](const shoal::join_t& j, const std::string&) {
    HandleJoin(j.sender, j.kind, j.run_id);
  });
  bus_.Subscribe<shoal::done_t>("SHOAL_DONE", [this](const shoal::done_t& d, const std::string&) {
    if (d.run_id == params_.run_id) HandleDone(DoneView{d});
  });
  bus_.Subscribe<shoal::heartbeat_t>("SHOAL_HEARTBEAT", [this](const shoal::heartbeat_t& h, const std::string&) {
    if (h.run_id != params_.run_id) return;
    auto it = records_.find(h.sender);
    if (it == records_.end()) return;
    it->second.last_heard = WallClock::now();
    it->second.waiting_on = h.waiting_on;
  });
  bus_.Subscribe<shoal::abort_t>("SHOAL_ABORT", [this](const shoal::abort_t& a, const std::string&) {
    if (a.run_id != params_.run_id || finished() || a.sender == "orchestrator") return;
    culprit_ = a.culprit.empty() ? a.sender : a.culprit;
    End(true, a.sender + " aborted the run: " + a.reason);
  });
  started_ = WallClock::now();
}

void Orchestrator::HandleJoin(const std::string& name, const std::string& kind, const std::string& run_id) {
  if (run_id != params_.run_id) return;
  auto it = records_.find(name);
  if (it == records_.end()) return;  // not in this run: ignored
  it->second.joined = true;
  it->second.kind = kind;
  it->second.last_heard = WallClock::now();
  if (status_ != RunStatus::kWaitingForJoins) return;
  const bool all = std::all_of(records_.begin(), records_.end(), [](const auto& kv) { return kv.second.joined; });
  if (all) {
    status_ = RunStatus::kRunning;
    first_grant_ = WallClock::now();
    GrantNext(first_grant_);
  }
}

void Orchestrator::HandleDone(const DoneView& v) {
  const auto& d = v.m;
  auto it = records_.find(d.sender);
  if (it == records_.end()) return;
  auto& r = it->second;
  r.last_heard = WallClock::now();
  r.resends_requested = d.resends_requested;
  r.duplicates_dropped = d.duplicates_dropped;
  r.done_repeats = d.done_repeats;
  if (status_ != RunStatus::kRunning || d.window != window_ || r.last_done_window == window_) {
    ++r.duplicate_dones;
    return;
  }
  r.last_done_window = window_;
  r.next_needed_utime = d.next_needed_utime;
  r.state_hashes.push_back(static_cast<std::uint64_t>(d.state_hash));
  ++r.windows;
  r.waiting_on.clear();
  if (--pending_ == 0) GrantNext(WallClock::now());
}

std::int64_t Orchestrator::NextT1() const {
  std::int64_t t1 = std::min(t0_ + params_.max_window_utime, params_.duration_utime);
  for (const auto& [name, r] : records_) {
    if (r.next_needed_utime > t0_) t1 = std::min(t1, r.next_needed_utime);
  }
  return std::max(t1, t0_ + 1);
}

void Orchestrator::GrantNext(WallClock::time_point now) {
  if (window_ >= 0) t0_ = t1_;
  if (t0_ >= params_.duration_utime) {
    End(false, "complete");
    return;
  }
  if (params_.rtf > 0.0) {
    const auto due = first_grant_ + std::chrono::microseconds(
                                        static_cast<std::int64_t>(static_cast<double>(t0_) / params_.rtf));
    if (now < due) {
      grant_pending_ = true;  // Poll grants it when the wall clock catches up
      return;
    }
  }
  grant_pending_ = false;
  ++window_;
  t1_ = NextT1();
  pending_ = records_.size();
  grant_ = shoal::grant_t{};
  grant_.utime = t0_;
  grant_.run_id = params_.run_id;
  grant_.sender = "orchestrator";
  grant_.seq = window_;
  grant_.window = window_;
  grant_.t0_utime = t0_;
  grant_.t1_utime = t1_;
  grant_.final = t1_ >= params_.duration_utime;
  window_sent_ = now;
  next_resend_ = now + params_.resend_after;
  SendGrant();
}

void Orchestrator::SendGrant() { bus_.Publish("SHOAL_GRANT", grant_); }

void Orchestrator::Poll(WallClock::time_point now) {
  if (finished()) return;
  if (status_ == RunStatus::kWaitingForJoins) {
    if (now - started_ > params_.join_timeout) {
      std::string missing;
      for (const auto& [name, r] : records_) {
        if (!r.joined) missing += (missing.empty() ? "" : ", ") + name;
      }
      culprit_ = missing;
      End(true, "participants never joined within " +
                    std::to_string(params_.join_timeout.count() / 1000) + " ms: " + missing);
    }
    return;
  }
  if (grant_pending_) {
    GrantNext(now);
    return;
  }
  if (now >= next_resend_) {
    for (auto& [name, r] : records_) {
      if (r.last_done_window != window_) ++r.grant_resends;
    }
    SendGrant();
    next_resend_ = now + params_.resend_after;
  }
  // Hard timeout: blame a participant silent for that long. Among the late
  // ones, one that heartbeats while waiting on another is not the culprit;
  // when every late participant is alive but waiting (on a controller, say)
  // and nothing progresses for that long, blame what they wait for.
  bool any_working = false;
  std::string waited_by, waited_for;
  for (const auto& [name, r] : records_) {
    if (r.last_done_window == window_) continue;
    const auto silent_since = std::max(r.last_heard, window_sent_);
    if (now - silent_since > params_.hard_timeout) {
      culprit_ = name;
      End(true, "participant '" + name + "' silent for " +
                    std::to_string(params_.hard_timeout.count() / 1000) + " ms in window " +
                    std::to_string(window_) + " (t0=" + std::to_string(t0_) +
                    " us); last window it finished: " + std::to_string(r.last_done_window));
      return;
    }
    if (r.waiting_on.empty()) {
      any_working = true;
    } else if (waited_by.empty()) {
      waited_by = name;
      waited_for = r.waiting_on;
    }
  }
  if (!any_working && !waited_by.empty() && now - window_sent_ > params_.hard_timeout) {
    culprit_ = waited_for;
    End(true, "'" + waited_by + "' waited " + std::to_string(params_.hard_timeout.count() / 1000) +
                  " ms in window " + std::to_string(window_) + " (t0=" + std::to_string(t0_) +
                  " us) for '" + waited_for + "', which never came");
  }
}

void Orchestrator::Abort(const std::string& culprit, const std::string& reason) {
  if (finished()) return;
  culprit_ = culprit;
  End(true, reason);
}

void Orchestrator::End(bool aborted, const std::string& reason) {
  status_ = aborted ? RunStatus::kAborted : RunStatus::kComplete;
  ended_ = WallClock::now();
  if (first_grant_ == WallClock::time_point{}) first_grant_ = ended_;
  if (aborted) {
    abort_reason_ = reason;
    shoal::abort_t a{};
    a.utime = t0_;
    a.run_id = params_.run_id;
    a.sender = "orchestrator";
    a.culprit = culprit_;
    auto it = records_.find(culprit_);
    a.last_window = it == records_.end() ? -1 : it->second.last_done_window;
    a.reason = reason;
    bus_.Publish("SHOAL_ABORT", a);
  }
  shoal::run_end_t e{};
  e.utime = aborted ? t0_ : params_.duration_utime;
  e.run_id = params_.run_id;
  e.sender = "orchestrator";
  e.windows = window_ + 1;
  e.aborted = aborted;
  e.reason = reason;
  // Sent a few times: participants that miss it exit on their own timeout anyway.
  for (int i = 0; i < 3; ++i) bus_.Publish("SHOAL_RUN_END", e);
}

double Orchestrator::wall_s() const {
  const auto end = finished() ? ended_ : WallClock::now();
  return std::chrono::duration<double>(end - first_grant_).count();
}

}  // namespace shoal::orchestrator
