#include "shoal/runtime/bus.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <regex>
#include <stdexcept>

#include "shoal/runtime/udpm_wire.hpp"

namespace shoal::runtime {
namespace {

void Trampoline(const lcm::ReceiveBuffer* rb, const std::string& channel, Bus::RawHandler* h) {
  (*h)(*rb, channel);
}

}  // namespace

int PortOffsetFor(std::string_view channel) { return shoal_port_offset(channel.data(), channel.size()); }

int BusConfig::PortCount() const { return embedded || single_url() ? 1 : SHOAL_PORT_BLOCK; }

// One port of the block. Sending goes through LCM's own udpm publisher
// (`lcm`, created on the first publish: a send-only LCM instance starts no
// thread). Receiving (distributed mode) is Shoal's: a socket joined to the
// group on that port, read in the caller's thread and parsed by the
// hardened wire reader (udpm_wire.hpp). memq: `lcm` does both.
struct Bus::Instance {
  std::unique_ptr<lcm::LCM> lcm;
  int fd{-1};                   // the receive socket (udpm), or LCM's notify fd (memq)
  bool own_socket{false};
  UdpmReassembler wire;
  std::vector<DirectSub> subs;  // udpm: the subscriptions on this port
  std::unordered_map<std::string, std::vector<RawHandler*>> routes;
  ~Instance() {
    if (own_socket && fd >= 0) ::close(fd);
  }
};

namespace {
// A multicast receive socket on group:port, non-blocking, as LCM's own
// (SO_REUSEADDR, bound to the group, joined on any interface).
int OpenReceiveSocket(const std::string& group, int port, const std::string& url) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("cannot open " + url + ": socket: " + std::strerror(errno));
  auto fail = [&](const char* what) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("cannot open " + url + ": " + what + ": " + why);
  };
  const int one = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) fail("SO_REUSEADDR");
  const int rcvbuf = kReceiveBufferBytes;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);  // capped by rmem_max; best effort
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  if (::inet_aton(group.c_str(), &addr.sin_addr) == 0) {
    ::close(fd);
    throw std::runtime_error("cannot open " + url + ": bad multicast group '" + group + "'");
  }
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) fail("bind");
  ip_mreq mreq{};
  mreq.imr_multiaddr = addr.sin_addr;
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) fail("join the multicast group");
  return fd;
}

bool IsRegex(const std::string& pattern) { return pattern.find_first_of(".*+?[](){}|^$\\") != std::string::npos; }
}  // namespace

Bus::Bus(BusConfig config) : config_(std::move(config)) {
  instances_.resize(static_cast<std::size_t>(config_.PortCount()));
}

Bus::~Bus() = default;

std::string Bus::UrlForOffset(int offset) const {
  if (config_.embedded) return config_.memq ? "memq://" : "shoal-direct://";
  if (config_.single_url()) return config_.url;
  return "udpm://" + config_.group + ":" + std::to_string(config_.base_port + offset) +
         "?ttl=" + std::to_string(config_.ttl);
}

namespace {
// The URL an instance is opened with: the public URL plus the receive
// buffer size (LCM's recv_buf_size option; the kernel caps it at rmem_max).
std::string OpenUrl(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0 || url.find("recv_buf_size=") != std::string::npos) return url;
  return url + (url.find('?') == std::string::npos ? "?" : "&") + "recv_buf_size=" + std::to_string(kReceiveBufferBytes);
}
}  // namespace

Bus::Instance& Bus::InstanceFor(int offset) {
  if (direct()) throw std::logic_error("Bus: the direct embedded queue has no LCM instance");
  const std::size_t i = config_.PortCount() == 1 ? 0 : static_cast<std::size_t>(offset);
  auto& slot = instances_.at(i);
  if (!slot) slot = std::make_unique<Instance>();
  if (!slot->lcm) {
    slot->lcm = std::make_unique<lcm::LCM>(OpenUrl(UrlForOffset(offset)));
    if (!slot->lcm->good()) {
      throw std::runtime_error("cannot open LCM at " + UrlForOffset(offset));
    }
  }
  return *slot;
}

lcm::LCM& Bus::For(std::string_view channel) { return *InstanceFor(PortOffsetFor(channel)).lcm; }

bool Bus::PublishRaw(const std::string& channel, const void* data, unsigned size) {
  if (direct()) {
    const auto* b = static_cast<const std::uint8_t*>(data);
    EnqueueDirect(channel, std::vector<std::uint8_t>(b, b + size));
    return true;
  }
  const int offset = PortOffsetFor(channel);
  errno = 0;
  if (InstanceFor(offset).lcm->publish(channel, data, size) == 0) {
    NotePublish(channel);
    return true;
  }
  const int error = errno != 0 ? errno : EIO;
  NoteSendFailure(error, UrlForOffset(offset));
  return false;
}

void Bus::NoteSendFailure(int error, const std::string& url) {
  for (auto& f : send_failures_) {
    if (f.error == error) {
      ++f.count;
      return;
    }
  }
  send_failures_.push_back({error, 1, url});
  // Once per cause: a firewall or a flapping link may fail thousands of sends.
  std::cerr << "shoal: sending to " << url << " failed: " << std::strerror(error)
            << "; treated as a lost datagram (retransmission recovers it; logged once per cause)\n";
}

long Bus::send_failures() const {
  long n = 0;
  for (const auto& f : send_failures_) n += f.count;
  return n;
}
lcm::LCM& Bus::ForOffset(int offset) { return *InstanceFor(offset).lcm; }

void Bus::SubscribeRaw(const std::string& channel, RawHandler h) {
  SubscribeRawOnOffset(PortOffsetFor(channel), channel, std::move(h));
}

void Bus::SubscribeRawOnOffset(int offset, const std::string& channel_regex, RawHandler h) {
  if (direct()) {
    handlers_.push_back(std::make_unique<RawHandler>(std::move(h)));
    direct_subs_.push_back({channel_regex, IsRegex(channel_regex), handlers_.back().get()});
    // Queued messages point at their routes: extend them, never rebuild.
    const DirectSub& sub = direct_subs_.back();
    for (auto& [ch, route] : direct_routes_) {
      if (sub.is_regex ? std::regex_match(ch, std::regex(sub.pattern)) : sub.pattern == ch) {
        route->handlers.push_back(sub.handler);
      }
    }
    return;
  }
  if (!config_.embedded) {  // udpm: Shoal's receive socket on that port
    const std::size_t i = config_.PortCount() == 1 ? 0 : static_cast<std::size_t>(offset);
    auto& slot = instances_.at(i);
    if (!slot) slot = std::make_unique<Instance>();
    if (slot->fd < 0) {
      const int port = config_.single_url() ? SingleUrlPort() : config_.base_port + offset;
      slot->fd = OpenReceiveSocket(config_.group, port, UrlForOffset(offset));
      slot->own_socket = true;
      poll_dirty_ = true;
    }
    handlers_.push_back(std::make_unique<RawHandler>(std::move(h)));
    slot->subs.push_back({channel_regex, IsRegex(channel_regex), handlers_.back().get()});
    slot->routes.clear();
    return;
  }
  auto& inst = InstanceFor(offset);
  if (channel_regex.find_first_of(".*+?[](){}|^$\\") == std::string::npos) {
    exact_subs_.push_back(channel_regex);
  } else {
    regex_subs_.push_back(channel_regex);
  }
  handler_cache_.clear();
  handlers_.push_back(std::make_unique<RawHandler>(std::move(h)));
  lcm::Subscription* sub = inst.lcm->subscribeFunction(channel_regex, &Trampoline, handlers_.back().get());
  if (sub) sub->setQueueCapacity(queue_capacity_);
  inst.fd = inst.lcm->getFileno();  // valid once something is subscribed
  poll_dirty_ = true;
}

bool Bus::HasHandler(const std::string& channel) {
  for (const auto& [ch, has] : handler_cache_) {
    if (ch == channel) return has;
  }
  bool has = std::find(exact_subs_.begin(), exact_subs_.end(), channel) != exact_subs_.end();
  for (const auto& re : regex_subs_) {
    // LCM anchors subscription regexes at both ends.
    has = has || std::regex_match(channel, std::regex(re));
  }
  handler_cache_.emplace_back(channel, has);
  return has;
}

void Bus::NotePublish(const std::string& channel) {
  if (config_.embedded && HasHandler(channel)) ++queued_;
}

// The handlers of `channel` among `subs`, as LCM matches them (exact names,
// or regexes anchored at both ends), cached in `routes`.
const std::vector<Bus::RawHandler*>& Bus::Route(const std::vector<DirectSub>& subs,
                                                std::unordered_map<std::string, std::vector<RawHandler*>>& routes,
                                                const std::string& channel) {
  auto it = routes.find(channel);
  if (it != routes.end()) return it->second;
  std::vector<RawHandler*> hs;
  for (const auto& sub : subs) {
    if (sub.is_regex ? std::regex_match(channel, std::regex(sub.pattern)) : sub.pattern == channel) {
      hs.push_back(sub.handler);
    }
  }
  if (routes.size() > 4096) routes.clear();  // channels named by strangers must not grow it without bound
  return routes.emplace(channel, std::move(hs)).first->second;
}

Bus::DirectRoute& Bus::DirectRouteFor(const std::string& channel) {
  RouteHint& hint = route_hints_[(reinterpret_cast<std::uintptr_t>(&channel) >> 4) % route_hints_.size()];
  if (hint.channel == &channel && hint.route->channel == channel) return *hint.route;
  auto it = direct_routes_.find(channel);
  if (it != direct_routes_.end()) {
    hint = {&channel, it->second.get()};
    return *it->second;
  }
  if (direct_routes_.size() > 4096) {
    // Channels named by strangers (through a bridge) must not grow it without
    // bound; a route without handlers has no queued message pointing at it.
    for (auto r = direct_routes_.begin(); r != direct_routes_.end();) {
      r = r->second->handlers.empty() ? direct_routes_.erase(r) : std::next(r);
    }
    route_hints_.fill({});  // some pointed at the routes erased
  }
  auto route = std::make_unique<DirectRoute>();
  route->channel = channel;
  for (const auto& sub : direct_subs_) {
    if (sub.is_regex ? std::regex_match(channel, std::regex(sub.pattern)) : sub.pattern == channel) {
      route->handlers.push_back(sub.handler);
    }
  }
  DirectRoute* made = direct_routes_.emplace(channel, std::move(route)).first->second.get();
  hint = {&channel, made};
  return *made;
}

int Bus::SingleUrlPort() const { return config_.base_port; }  // BusConfig holds the URL's parts

// Reads what the socket holds (at most kDrainPerCall datagrams, so timers
// still run under a flood) and dispatches every complete message.
int Bus::DrainSocket(Instance& inst) {
  static constexpr int kDrainPerCall = 256;
  if (recv_buf_.size() < 65536) recv_buf_.resize(65536);
  int messages = 0;
  for (int k = 0; k < kDrainPerCall; ++k) {
    sockaddr_in from{};
    socklen_t fl = sizeof from;
    const ssize_t n = ::recvfrom(inst.fd, recv_buf_.data(), recv_buf_.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &fl);
    if (n < 0) break;  // EAGAIN: drained
    std::string channel;
    const std::uint8_t* data = nullptr;
    std::size_t size = 0;
    const std::uint64_t sender = (std::uint64_t{from.sin_addr.s_addr} << 16) | from.sin_port;
    if (!inst.wire.Feed(recv_buf_.data(), static_cast<std::size_t>(n), sender, WallClock::now(), &channel, &data,
                        &size)) {
      continue;
    }
    lcm::ReceiveBuffer rb{};
    rb.data = const_cast<std::uint8_t*>(data);
    rb.data_size = static_cast<std::uint32_t>(size);
    rb.recv_utime = 0;
    // Copy: a handler may subscribe (and so rebuild the routes) while we iterate.
    const std::vector<RawHandler*> hs = Route(inst.subs, inst.routes, channel);
    for (RawHandler* h : hs) (*h)(rb, channel);
    ++messages;
  }
  return messages;
}

void Bus::EnqueueDirect(const std::string& channel, std::vector<std::uint8_t> bytes, bool after_queued) {
  DirectRoute& route = DirectRouteFor(channel);
  if (route.handlers.empty()) return;
  const int depth = direct_dispatching_ && !after_queued ? direct_depth_ + 1 : 0;
  const bool first = direct_dispatching_ && !after_queued && depth <= kMaxDepthFirst;
  DirectMsg& m = first ? direct_staged_.emplace_back() : direct_queue_.emplace_back();
  m.route = &route;
  m.bytes = std::move(bytes);
  m.depth = depth;
}

int Bus::HandleOnce(int timeout_ms) {
  return HandleUntil(WallClock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0)));
}

namespace {
// ppoll's timeout until `deadline`: microsecond timers, not poll's milliseconds.
timespec Until(WallClock::time_point deadline) {
  const auto left = std::max(deadline - WallClock::now(), WallClock::duration::zero());
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}
}  // namespace

int Bus::HandleUntil(WallClock::time_point deadline) {
  if (direct()) {
    if (direct_queue_.empty()) {
      if (deadline > WallClock::now()) {
        const timespec ts = Until(deadline);
        ::ppoll(nullptr, 0, &ts, nullptr);
      }
      return 0;
    }
    DirectMsg m = std::move(direct_queue_.front());
    direct_queue_.pop_front();
    lcm::ReceiveBuffer rb{};
    rb.data = m.bytes.data();
    rb.data_size = static_cast<std::uint32_t>(m.bytes.size());
    rb.recv_utime = 0;
    // The handlers subscribed when it was first dispatched (a handler that
    // subscribes appends to the list; by index: the vector may move). What
    // a handler publishes goes first, ahead of the message's other handlers.
    const DirectRoute& route = *m.route;
    if (m.next_handler == 0) m.handlers = route.handlers.size();
    bool more = false;
    {
      struct Staging {  // even when a handler throws
        Bus& bus;
        DirectMsg* rest{nullptr};  // the message, when handlers are left
        explicit Staging(Bus& b) : bus(b) { bus.direct_dispatching_ = true; }
        ~Staging() {
          bus.direct_dispatching_ = false;
          if (rest) bus.direct_queue_.push_front(std::move(*rest));
          if (bus.direct_staged_.empty()) return;
          bus.direct_queue_.insert(bus.direct_queue_.begin(), std::make_move_iterator(bus.direct_staged_.begin()),
                                   std::make_move_iterator(bus.direct_staged_.end()));
          bus.direct_staged_.clear();
        }
      } staging(*this);
      direct_depth_ = m.depth;
      while (m.next_handler < m.handlers) {
        (*route.handlers[m.next_handler++])(rb, route.channel);
        if (!direct_staged_.empty() && m.next_handler < m.handlers) {
          more = true;
          staging.rest = &m;
          break;
        }
      }
    }
    if (!more && spare_bytes_.size() < 256) spare_bytes_.push_back(std::move(m.bytes));
    return 1;
  }
  if (config_.embedded && queued_ > 0 && instances_[0]) {
    --queued_;
    instances_[0]->lcm->handle();
    return 1;
  }
  if (poll_dirty_) {  // the sockets changed (a subscription): rebuild the poll list once
    poll_fds_.clear();
    poll_owners_.clear();
    for (auto& inst : instances_) {
      if (inst && inst->fd >= 0) {
        poll_fds_.push_back({inst->fd, POLLIN, 0});
        poll_owners_.push_back(inst.get());
      }
    }
    poll_dirty_ = false;
  }
  pollfd* fds = poll_fds_.data();
  Instance** owners = poll_owners_.data();
  const nfds_t n = poll_fds_.size();
  for (nfds_t i = 0; i < n; ++i) fds[i].revents = 0;
  const timespec ts = Until(deadline);
  if (n == 0) {
    if (ts.tv_sec > 0 || ts.tv_nsec > 0) ::ppoll(nullptr, 0, &ts, nullptr);
    return 0;
  }
  const int ready = ::ppoll(fds, n, &ts, nullptr);
  if (ready <= 0) return 0;
  int handled = 0;
  for (nfds_t i = 0; i < n; ++i) {
    if (!(fds[i].revents & POLLIN)) continue;
    if (owners[i]->own_socket) {
      handled += DrainSocket(*owners[i]);
    } else {
      owners[i]->lcm->handle();
      ++handled;
    }
  }
  return handled;
}

long Bus::wire_rejected() const {
  long n = 0;
  for (const auto& inst : instances_) {
    if (inst) n += inst->wire.stats().rejected();
  }
  return n;
}

bool UdpmSelfTest(const BusConfig& config, int timeout_ms, std::string* why) {
  BusConfig c = config;
  c.embedded = false;
  c.memq = false;
  try {
    Bus bus(c);
    bool got = false;
    const std::string ch = "SHOAL_PREFLIGHT";
    bus.SubscribeRaw(ch, [&](const lcm::ReceiveBuffer&, const std::string&) { got = true; });
    // Ping every 20 ms until one comes back: lost pings (a lossy network, a
    // firewall dropping some sends) must not look like a missing route.
    const char ping[4] = {'p', 'i', 'n', 'g'};
    const auto end = WallClock::now() + std::chrono::milliseconds(std::max(timeout_ms, 100));
    int sent = 0;
    while (!got && WallClock::now() < end) {
      if (bus.PublishRaw(ch, ping, sizeof ping)) ++sent;
      bus.HandleUntil(std::min(end, WallClock::now() + std::chrono::milliseconds(20)));
      while (!got && bus.HandleOnce(0) > 0) {
      }
    }
    if (!got && why) {
      const std::string url = bus.UrlForOffset(PortOffsetFor(ch));
      if (sent == 0 && !bus.send_failure_causes().empty()) {
        *why = "every send to " + url + " failed: " + std::strerror(bus.send_failure_causes().front().error);
      } else {
        *why = "none of " + std::to_string(sent) + " messages sent to " + url + " came back";
      }
    }
    return got;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

}  // namespace shoal::runtime
