#pragma once
// The message bus every node talks through: LCM channels mapped onto LCM
// instances. Embedded mode: every node in one process, either over Shoal's
// direct in-process queue (the default) or over one LCM memq:// instance
// (`memq`); both carry the same LCM-encoded bytes (the direct queue in an
// order of its own, below), and the results are bit-identical, as they are
// distributed (docs/ARCHITECTURE.md says why the default is
// not memq: its notify pipe costs two system calls per message). Distributed
// mode: one udpm multicast group, several ports, so that fan-out stays O(1)
// per message (docs/ARCHITECTURE.md, Buses and ports): each process joins only the ports of the
// channels it subscribes to, and udpm wakes only processes joined to a port.
//
//   port base+0  control:  SHOAL_GRANT, SHOAL_RUN_END, SHOAL_ABORT   (orchestrator -> all)
//   port base+1  report:   SHOAL_JOIN, SHOAL_DONE, SHOAL_HEARTBEAT    (all -> orchestrator)
//   port base+2+h          every other channel, h = FNV-1a-64 of the whole
//                          channel name modulo kHashedPorts: a process wakes
//                          only for the channels it subscribes to (and the rare
//                          channel that shares their port), never for its own sends.
// (shoal/runtime/ports.h is the one definition, shared with C clients.)
// Single-URL mode (BusConfig::url): every channel on one udpm URL, LCM's own
// convention, so lcm-spy, lcm-logger and stock LCM clients see a live run;
// every process then wakes for all traffic (docs/BENCHMARKS.md has the cost).
//
// A node never sees ports: it publishes and subscribes by channel name.
//
// What every node gets from the bus, whatever its mode (docs/PROTOCOL.md):
// - Run isolation: with BusConfig::run_id set, a decoded subscription never
//   sees a message of another run (its `run_id` field differs); such
//   messages are counted (foreign_dropped) and dropped before the handler.
// - A failed send (EPERM from a firewall, ENOBUFS, ENETUNREACH while a link
//   flaps) is a lost datagram: counted per cause, logged once per cause, and
//   left to the retransmission timers. It never throws.
// - Receive queues that hold a window's traffic of a large fleet: LCM's
//   default of 30 queued messages per subscription drops the burst of
//   DONEs the orchestrator gets at the end of every window once a run has
//   more than ~30 participants; a Shoal subscription holds kQueueMessages,
//   and every socket asks the kernel for kReceiveBufferBytes.
// - Timers at microsecond resolution: a component that arms a timer calls
//   WakeBy(deadline) from its Poll; RunLoop sleeps until the earliest
//   deadline or traffic (HandleUntil), never a fixed tick.
#include <lcm/lcm-cpp.hpp>
#include <poll.h>

#include <array>
#include <chrono>
#include "shoal/runtime/channel_limits.hpp"
#include "shoal/runtime/ports.h"

#include <cstdint>
#include <deque>
#include <functional>
#include <unordered_map>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace shoal::runtime {

using WallClock = std::chrono::steady_clock;  // retransmission timers only, never sim logic

struct BusConfig {
  bool embedded{false};                 // true: all nodes in this process
  bool memq{false};                     // embedded over LCM's memq:// (false: the direct queue)
  std::string group{"239.255.76.67"};   // udpm multicast group (IPv4)
  int base_port{7667};                  // first port; uses base_port .. base_port+1+kHashedPorts
  int ttl{0};                           // 0 = this host only; 1 = the LAN (multi-host); more: routed (up to kMaxTtl)
  std::string run_id;                   // non-empty: drop decoded messages of other runs
  // Single-URL mode: "udpm://GROUP:PORT?ttl=N" carries every channel (group,
  // base_port and ttl then hold its parts); "" = the port block above.
  // Distributed runs only (embedded runs have no wire).
  std::string url{};

  bool single_url() const { return !embedded && !url.empty(); }
  // How many udpm ports the run uses, from base_port on (1 embedded or single-URL).
  int PortCount() const;
};


inline constexpr int kHashedPorts = SHOAL_HASHED_PORTS;
inline constexpr int kQueueMessages = 1 << 16;          // per subscription (LCM's default: 30)
inline constexpr int kReceiveBufferBytes = 4 << 20;     // SO_RCVBUF asked per socket (capped by rmem_max)

// Failed sends of one cause (errno) on this bus.
struct SendFailure {
  int error{0};           // errno of the failed send
  long count{0};
  std::string url;        // where the first one failed
};

// Port offset from base_port for a channel (pure; exposed for tests and the logger).
int PortOffsetFor(std::string_view channel);

class Bus {
 public:
  using RawHandler = std::function<void(const lcm::ReceiveBuffer&, const std::string& channel)>;

  explicit Bus(BusConfig config);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  const BusConfig& config() const { return config_; }
  // The LCM instance carrying `channel` (created on first use).
  lcm::LCM& For(std::string_view channel);
  // The LCM instance for a port offset (the logger joins ports explicitly).
  lcm::LCM& ForOffset(int offset);
  std::string UrlForOffset(int offset) const;

  // Returns false when the send failed (the datagram is lost; counted).
  template <class Msg>
  bool Publish(const std::string& channel, const Msg& msg) {
    return PublishOrdered(channel, msg, false);
  }
  // The same, but on the direct queue behind everything queued, even from a
  // handler (the orchestrator's GRANT, ABORT and RUN_END: a new window, or
  // the run's end, comes after every message of the last one). Elsewhere
  // the same as Publish.
  template <class Msg>
  bool PublishAfterQueued(const std::string& channel, const Msg& msg) {
    return PublishOrdered(channel, msg, true);
  }
  bool PublishRaw(const std::string& channel, const void* data, unsigned size);

  // Subscribe a decoded handler; messages that fail to decode are counted and
  // dropped, and so are messages of another run when the bus is pinned to one.
  template <class Msg>
  void Subscribe(const std::string& channel, std::function<void(const Msg&, const std::string&)> h) {
    SubscribeRaw(channel, [h = std::move(h), this](const lcm::ReceiveBuffer& rb, const std::string& ch) {
      Msg m;
      if (m.decode(rb.data, 0, rb.data_size) < 0) {
        ++decode_errors_;
        return;
      }
      if constexpr (HasRunId<Msg>::value) {
        if (!config_.run_id.empty() && m.run_id != config_.run_id) {
          ++foreign_dropped_;
          return;
        }
      }
      h(m, ch);
    });
  }
  // `channel` may be an LCM regex (e.g. ".*") when `offset` names the port explicitly.
  void SubscribeRaw(const std::string& channel, RawHandler h);
  void SubscribeRawOnOffset(int offset, const std::string& channel_regex, RawHandler h);

  // LCM's per-subscription queue for subscriptions made after this call.
  void SetQueueCapacity(int messages) { queue_capacity_ = messages; }

  // Waits up to timeout_ms for traffic on any instance and dispatches what is
  // ready. Returns the number of instances that had traffic (0 on timeout).
  int HandleOnce(int timeout_ms);
  // The same, waiting at most until `deadline` (microsecond resolution).
  int HandleUntil(WallClock::time_point deadline);

  // Timers: ask to be woken by `t` (the earliest request since the last
  // TakeWake wins). RunLoop clears it before each poll pass, so a
  // component re-asks from every Poll while its timer is armed.
  void WakeBy(WallClock::time_point t) {
    if (t < wake_) wake_ = t;
  }
  WallClock::time_point TakeWake() {
    const auto t = wake_;
    wake_ = WallClock::time_point::max();
    return t;
  }

  // The direct queue dispatches depth first this many generations of
  // handlers down (GRANT -> STATE -> COMMAND -> DONE -> ... is 4), then FIFO
  // (see DirectMsg below).
  static constexpr int kMaxDepthFirst = 8;

  // Embedded buses: nothing is queued for dispatch (a pass is over).
  bool QueueEmpty() const { return direct() ? direct_queue_.empty() : queued_ <= 0; }

  long decode_errors() const { return decode_errors_; }
  long foreign_dropped() const { return foreign_dropped_; }
  long wire_rejected() const;  // datagrams the udpm reader dropped as malformed or oversized
  long send_failures() const;
  const std::vector<SendFailure>& send_failure_causes() const { return send_failures_; }

 private:
  template <class Msg>
  bool PublishOrdered(const std::string& channel, const Msg& msg, bool after_queued) {
    if (direct()) {
      const int n = msg.getEncodedSize();
      std::vector<std::uint8_t> bytes = TakeBytes(static_cast<std::size_t>(n));
      if (msg.encode(bytes.data(), 0, n) == n) EnqueueDirect(channel, std::move(bytes), after_queued);
      return true;
    }
    const int n = msg.getEncodedSize();
    if (scratch_.size() < static_cast<std::size_t>(n)) scratch_.resize(static_cast<std::size_t>(n));
    if (msg.encode(scratch_.data(), 0, n) != n) return false;
    return PublishRaw(channel, scratch_.data(), static_cast<unsigned>(n));
  }
  struct Instance;
  Instance& InstanceFor(int offset);
  bool direct() const { return config_.embedded && !config_.memq; }

  // The direct in-process queue (embedded, not memq): encoded messages,
  // dispatched to every matching subscription as LCM would (exact names, or
  // regexes anchored at both ends); a message with no subscriber is dropped
  // at publish, as memq does. Order: what a handler publishes is
  // dispatched next, in publish order, ahead of the message's other
  // handlers and of what was queued before it (depth first); what is
  // published outside a handler
  // (timers, the WorkPool's finishes) and with PublishAfterQueued (a new
  // window, the run's end) queues at the back, so nothing waits for longer
  // than the rest of its window; and so does a message kMaxDepthFirst
  // generations down a chain of handlers (a handler that answers every
  // message with another cannot starve the queue). The order is fixed
  // by the code, never by timing, so a run is the same at any thread count;
  // it lets a vehicle's window start (its COMMAND handled, its substeps
  // handed to the WorkPool) before the next vehicle has even seen the GRANT
  // (docs/ARCHITECTURE.md, "Embedded runs on every core").
  struct DirectSub {
    std::string pattern;
    bool is_regex{false};
    RawHandler* handler{nullptr};
  };
  // A channel's handlers. Never freed while the bus lives (queued messages
  // point at it); a new subscription only appends to the lists it matches.
  struct DirectRoute {
    std::string channel;
    std::vector<RawHandler*> handlers;
  };
  struct DirectMsg {
    DirectRoute* route{nullptr};
    std::vector<std::uint8_t> bytes;
    int depth{0};  // handlers between it and a message published outside one
    std::size_t next_handler{0};  // the route's handlers before it have it
    std::size_t handlers{0};      // how many it goes to (the route's, when first dispatched)
  };

  void EnqueueDirect(const std::string& channel, std::vector<std::uint8_t> bytes, bool after_queued = false);
  DirectRoute& DirectRouteFor(const std::string& channel);
  // An encoding buffer of `n` bytes, reused from a dispatched message when one is spare.
  std::vector<std::uint8_t> TakeBytes(std::size_t n) {
    if (spare_bytes_.empty()) return std::vector<std::uint8_t>(n);
    std::vector<std::uint8_t> b = std::move(spare_bytes_.back());
    spare_bytes_.pop_back();
    b.resize(n);
    return b;
  }
  static const std::vector<RawHandler*>& Route(const std::vector<DirectSub>& subs,
                                               std::unordered_map<std::string, std::vector<RawHandler*>>& routes,
                                               const std::string& channel);
  int DrainSocket(Instance& inst);
  int SingleUrlPort() const;
  std::vector<std::uint8_t> recv_buf_;
  std::vector<pollfd> poll_fds_;
  std::vector<Instance*> poll_owners_;
  bool poll_dirty_{true};
  std::vector<DirectSub> direct_subs_;
  std::deque<DirectMsg> direct_queue_;
  std::vector<DirectMsg> direct_staged_;  // published by the handlers of the message being dispatched
  bool direct_dispatching_{false};
  int direct_depth_{0};  // of the message being dispatched
  std::unordered_map<std::string, std::unique_ptr<DirectRoute>> direct_routes_;
  // The route last found for a publisher's channel string, by its address
  // (nodes publish from strings they keep), checked by content before use.
  struct RouteHint {
    const std::string* channel{nullptr};
    DirectRoute* route{nullptr};
  };
  std::array<RouteHint, 64> route_hints_{};
  std::vector<std::vector<std::uint8_t>> spare_bytes_;
  // Embedded mode keeps count of the messages memq has queued (memq queues a
  // message only when some handler matches its channel), so HandleOnce can
  // dispatch without a poll() system call while the count is positive.
  void NotePublish(const std::string& channel);
  bool HasHandler(const std::string& channel);

  std::vector<std::string> exact_subs_;
  std::vector<std::string> regex_subs_;
  std::vector<std::pair<std::string, bool>> handler_cache_;
  long queued_{0};
  int queue_capacity_{kQueueMessages};

  BusConfig config_;
  std::vector<std::unique_ptr<Instance>> instances_;  // indexed by offset (embedded: one)
  std::vector<std::unique_ptr<RawHandler>> handlers_;
  long decode_errors_{0};
  long foreign_dropped_{0};
  std::vector<SendFailure> send_failures_;
  std::vector<std::uint8_t> scratch_;
  WallClock::time_point wake_{WallClock::time_point::max()};

  template <class T, class = void>
  struct HasRunId : std::false_type {};
  template <class T>
  struct HasRunId<T, std::void_t<decltype(std::declval<T&>().run_id)>> : std::true_type {};
  void NoteSendFailure(int error, const std::string& url);
};

// Sends pings to itself over udpm for up to timeout_ms and waits for one:
// false when none comes back (no multicast route: the usual cause of a
// silent hang). A failed send is a lost ping, not a verdict: a lossy
// network or a firewall dropping some datagrams still passes.
bool UdpmSelfTest(const BusConfig& config, int timeout_ms, std::string* why);

}  // namespace shoal::runtime
