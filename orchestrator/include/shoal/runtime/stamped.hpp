#pragma once
// Stamped streams: the reliability layer for per-window inputs.
//
// A stream is an LCM channel whose messages are keyed by sim time (utime);
// each window needs a known set of (channel, utime) inputs, so a receiver
// knows exactly what it lacks. The publisher keeps recent messages in a
// StreamCache and answers "<channel>.RESEND" requests from it; the receiver
// keeps them in an Inbox, drops duplicates, and re-requests what it still
// lacks after a timeout (Inbox::Poll).
#include <chrono>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/participant.hpp"
#include "shoal/world/recent.hpp"
#include <shoal/resend_t.hpp>

namespace shoal::runtime {

inline std::string ResendChannel(const std::string& channel) { return channel + ".RESEND"; }

// Publisher side: keeps the last `depth` messages of one channel, re-publishes on request.
// With an `owner`, each message goes out twice while the owner is redundant
// (the orchestrator doubles its grants under sustained loss): a receiver
// then lacks it only if both copies are lost.
template <class Msg>
class StreamCache {
 public:
  StreamCache(Bus& bus, std::string channel, std::string run_id, const Participant* owner = nullptr,
              std::size_t depth = 64)
      : bus_(bus), channel_(std::move(channel)), run_id_(std::move(run_id)), owner_(owner), depth_(depth),
        cache_(depth) {
    bus_.Subscribe<shoal::resend_t>(ResendChannel(channel_),
                                    [this](const shoal::resend_t& r, const std::string&) {
                                      if (r.run_id != run_id_) return;
                                      if (const Msg* m = cache_.Find(r.utime)) {
                                        ++resent_;
                                        bus_.Publish(channel_, *m);
                                      } else if (cache_.empty() || r.utime > cache_.newest_stamp()) {
                                        // Asked for before it exists: the asker is already
                                        // past its timeout and backing off.
                                        if (awaited_.size() < depth_) awaited_.insert(r.utime);
                                      }
                                    });
  }
  void Publish(const Msg& m) {
    cache_.Put(m.utime, m);
    bus_.Publish(channel_, m);
    // Someone asked for this before it existed, so its next request may be
    // several timeouts away: send it twice, and a lost copy costs nothing
    // (p^2 instead of p; the duplicate is dropped by utime).
    const bool awaited = !awaited_.empty() && awaited_.erase(m.utime) != 0;
    if (awaited || (owner_ && owner_->redundant())) {
      ++(awaited ? resent_ : doubled_);
      bus_.Publish(channel_, m);
    }
    awaited_.erase(awaited_.begin(), awaited_.lower_bound(m.utime));
  }
  const Msg* Find(std::int64_t utime) const { return cache_.Find(utime); }
  const std::string& channel() const { return channel_; }
  long resent() const { return resent_; }
  long doubled() const { return doubled_; }  // sent twice because the owner was redundant

 private:
  Bus& bus_;
  std::string channel_, run_id_;
  const Participant* owner_;
  std::size_t depth_;
  world::Recent<Msg> cache_;
  std::set<std::int64_t> awaited_;  // requested before they were published
  long resent_{0}, doubled_{0};
};

// Receiver side: messages of one channel by utime; duplicates dropped.
// Want(utime) arms a retransmission timer that follows the measured wait
// (runtime/retransmit.hpp: the time from Want to arrival, sampled when the
// message came without a re-request): Poll re-requests after that timeout,
// doubling it on every repeat. The re-request is a resend_t on
// "<channel>.RESEND" unless the owner sets its own (a vehicle re-sends its
// STATE to a black-box controller instead).
template <class Msg>
class Inbox {
 public:
  Inbox(Bus& bus, std::string channel, std::string run_id, ParticipantStats* stats,
        std::function<void()> on_arrival = {}, ProtocolTiming timing = {})
      : bus_(bus), channel_(std::move(channel)), run_id_(std::move(run_id)), stats_(stats),
        on_arrival_(std::move(on_arrival)), rto_(timing.Rto()) {
    bus_.Subscribe<Msg>(channel_, [this](const Msg& m, const std::string&) {
      if (m.run_id != run_id_) return;
      if (m.utime < floor_utime_ || !held_.emplace(m.utime, m).second) {
        if (stats_) ++stats_->duplicates_dropped;
        return;
      }
      if (wanting_ && m.utime == wanted_ && retries_ == 0) {
        rto_.Sample(std::chrono::duration_cast<std::chrono::microseconds>(WallClock::now() - want_since_));
      }
      if (on_arrival_) on_arrival_();
    });
  }
  // Declare that the node now needs the message stamped `utime` (starts the resend timer).
  void Want(std::int64_t utime, WallClock::time_point now) {
    wanted_ = utime;
    wanting_ = !Has(utime);
    // Already here (it usually comes before it is wanted, e.g. the ACOMMS of
    // a window's start): its wait was 0. Without such samples a stream that
    // is always early would keep the initial timeout, and each of its rare
    // losses would cost resend_ms instead of a few round trips.
    if (!wanting_) rto_.Sample(std::chrono::microseconds(0));
    want_since_ = now;
    retries_ = 0;
    next_resend_ = now + rto_.Timeout(0);
    if (wanting_) bus_.WakeBy(next_resend_);
  }
  const Msg* Get(std::int64_t utime) const {
    auto it = held_.find(utime);
    return it == held_.end() ? nullptr : &it->second;
  }
  bool Has(std::int64_t utime) const { return held_.count(utime) != 0; }
  // Forget everything stamped before `utime` (and treat later copies as duplicates).
  void DropBefore(std::int64_t utime) {
    floor_utime_ = utime;
    held_.erase(held_.begin(), held_.lower_bound(utime));
  }
  void Satisfied() { wanting_ = false; }
  // Replace the resend_t request by the owner's own re-request.
  void SetReRequest(std::function<void()> f) { re_request_ = std::move(f); }
  // Re-request what is wanted and still missing, once its timeout passed.
  void Poll(WallClock::time_point now, const std::string& requester) {
    if (!wanting_) return;
    if (Has(wanted_)) {
      wanting_ = false;
      return;
    }
    if (now >= next_resend_) {
      if (re_request_) {
        re_request_();
      } else {
        shoal::resend_t r{};
        r.utime = wanted_;
        r.run_id = run_id_;
        r.sender = requester;
        r.channel = channel_;
        bus_.Publish(ResendChannel(channel_), r);
      }
      if (stats_) ++stats_->resends_requested;
      ++retries_;
      next_resend_ = now + rto_.Timeout(retries_);
    }
    bus_.WakeBy(next_resend_);
  }
  const std::string& channel() const { return channel_; }
  const RtoEstimator& rto() const { return rto_; }

 private:
  Bus& bus_;
  std::string channel_, run_id_;
  ParticipantStats* stats_;
  std::function<void()> on_arrival_;
  std::function<void()> re_request_;
  RtoEstimator rto_;
  std::map<std::int64_t, Msg> held_;
  std::int64_t floor_utime_{INT64_MIN};
  std::int64_t wanted_{0};
  bool wanting_{false};
  int retries_{0};
  WallClock::time_point want_since_{}, next_resend_{};
};

}  // namespace shoal::runtime
