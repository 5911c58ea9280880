#include "shoal/launcher/recorder.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include <shoal/grant_t.hpp>

namespace shoal::launcher {
namespace {
constexpr std::size_t kLogBufferBytes = 1 << 20;
}  // namespace

Recorder::Recorder(runtime::Bus& bus, const std::string& path)
    : log_(std::make_unique<lcm::LogFile>(path, "w")) {
  if (!log_->good()) throw std::runtime_error("cannot write the run log " + path);
  // Whole blocks to the kernel: stdio's default 4 KiB buffer costs a write()
  // every ~20 messages, ~10 % of an embedded fleet's window (perf). Flush()
  // and the close still end the file at an event boundary.
  std::setvbuf(log_->getFilePtr(), nullptr, _IOFBF, kLogBufferBytes);
  auto write = [this](const lcm::ReceiveBuffer& rb, const std::string& channel) {
    lcm::LogEvent ev{};
    ev.eventnum = events_;
    ev.timestamp = std::chrono::duration_cast<std::chrono::microseconds>(
                       std::chrono::system_clock::now().time_since_epoch()).count();
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(rb.data_size);
    ev.data = rb.data;
    log_->writeEvent(&ev);
    ++events_;
    if (tap_) tap_(channel, static_cast<const std::uint8_t*>(rb.data), rb.data_size);
    if (channel == "SHOAL_GRANT") {
      shoal::grant_t g;
      if (g.decode(rb.data, 0, rb.data_size) >= 0) last_grant_t0_ = g.t0_utime;
    }
  };
  // A recorder drains in bursts: room for a burst of traffic on each port.
  bus.SetQueueCapacity(4096);
  for (int off = 0; off < bus.config().PortCount(); ++off) bus.SubscribeRawOnOffset(off, ".*", write);
}

void Recorder::Flush() { std::fflush(log_->getFilePtr()); }

}  // namespace shoal::launcher
