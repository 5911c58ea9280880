#include "shoal/launcher/wire_recorder.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

#include <shoal/grant_t.hpp>

namespace shoal::launcher {
namespace {

// The log reaches the file every 8 KiB (stdio's buffer, as with
// lcm::LogFile before): `shoal view --live` follows a distributed run's
// log as it grows.
constexpr std::size_t kWireLogFlushBytes = 8192;

int OpenPort(const std::string& group, int port) {
  // Close-on-exec: else every process the launcher starts afterwards (each
  // node, each controller) holds the recorder's 129 sockets open.
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error("recorder: socket: " + std::string(std::strerror(errno)));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const int rcvbuf = 4 << 20;  // bursts wait here while the recorder sleeps
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("recorder: bind to port " + std::to_string(port) + ": " + why);
  }
  ip_mreq mreq{};
  if (::inet_aton(group.c_str(), &mreq.imr_multiaddr) == 0) {
    ::close(fd);
    throw std::runtime_error("recorder: bad multicast group " + group);
  }
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (::setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw std::runtime_error("recorder: join " + group + ":" + std::to_string(port) + ": " + why);
  }
  return fd;
}

}  // namespace

WireRecorder::WireRecorder(const runtime::BusConfig& bus, const std::string& log_path)
    : log_(log_path, kWireLogFlushBytes), buf_(1 << 16), run_id_(bus.run_id) {
  // Every port of the block, or the one port of a single-URL run.
  for (int off = 0; off < bus.PortCount(); ++off) fds_.push_back(OpenPort(bus.group, bus.base_port + off));
}

WireRecorder::WireRecorder(const std::string& log_path, std::string run_id)
    : log_(log_path, kWireLogFlushBytes), buf_(1 << 16), run_id_(std::move(run_id)) {
}

WireRecorder::~WireRecorder() {
  for (int fd : fds_) ::close(fd);
}

void WireRecorder::Write(const std::string& channel, const std::uint8_t* data, std::size_t size) {
  log_.Write(channel, data, static_cast<std::uint32_t>(size));
  ++events_;
  if (tap_) tap_(channel, data, size);
  if (channel == "SHOAL_GRANT") {
    shoal::grant_t g;
    if (g.decode(data, 0, static_cast<int>(size)) >= 0) {
      last_grant_t0_ = g.t0_utime;
      last_grant_t1_ = g.t1_utime;
    }
  } else if (channel == "SHOAL_RUN_END") {
    run_ended_ = true;  // the run's own (Datagram dropped other runs' already)
  } else if (size >= 16 && watched_.count(channel) != 0) {
    // Shoal's messages begin with (fingerprint, int64 utime): the stamp, big-endian.
    std::int64_t utime = 0;
    for (int i = 8; i < 16; ++i) utime = static_cast<std::int64_t>((static_cast<std::uint64_t>(utime) << 8) | data[i]);
    watched_[channel].insert(utime);
  }
}

bool WireRecorder::Recorded(const std::string& channel, std::int64_t utime) const {
  auto it = watched_.find(channel);
  return it != watched_.end() && it->second.count(utime) != 0;
}

// Shoal's messages all begin with (fingerprint, int64 utime, string run_id):
// the run id, when the bytes hold one, without decoding the whole message.
static bool ForeignRun(const std::uint8_t* data, std::size_t size, const std::string& run_id) {
  if (run_id.empty() || size < 20) return false;
  const std::uint32_t len = (std::uint32_t{data[16]} << 24) | (std::uint32_t{data[17]} << 16) |
                            (std::uint32_t{data[18]} << 8) | data[19];
  if (len == 0 || len > 256 || 20 + std::size_t{len} > size || data[20 + len - 1] != 0) return false;  // not Shoal's layout
  return len - 1 != run_id.size() || std::memcmp(data + 20, run_id.data(), run_id.size()) != 0;
}

void WireRecorder::Datagram(const std::uint8_t* p, std::size_t n, std::uint64_t sender) {
  std::string channel;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  if (!wire_.Feed(p, n, sender, runtime::UdpmReassembler::Clock::now(), &channel, &data, &size)) return;
  if (ForeignRun(data, size, run_id_)) {
    ++foreign_;
    return;
  }
  Write(channel, data, size);
}

int WireRecorder::Drain(int timeout_ms) {
  std::vector<pollfd> pfds;
  pfds.reserve(fds_.size());
  for (int fd : fds_) pfds.push_back({fd, POLLIN, 0});
  const long before = events_;
  int wait = timeout_ms;
  for (;;) {
    const int ready = ::poll(pfds.data(), pfds.size(), wait);
    if (ready <= 0) break;
    for (auto& pf : pfds) {
      if (!(pf.revents & POLLIN)) continue;
      for (;;) {
        sockaddr_in from{};
        socklen_t fl = sizeof from;
        const ssize_t n = ::recvfrom(pf.fd, buf_.data(), buf_.size(), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &fl);
        if (n <= 0) break;
        const std::uint64_t sender = (std::uint64_t{from.sin_addr.s_addr} << 16) | from.sin_port;
        Datagram(buf_.data(), static_cast<std::size_t>(n), sender);
      }
    }
    wait = 0;  // keep draining what is already queued, then return
  }
  return static_cast<int>(events_ - before);
}

void WireRecorder::Flush() { log_.Flush(); }

}  // namespace shoal::launcher
