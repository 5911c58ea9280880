#include "shoal/launcher/recorder.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <shoal/grant_t.hpp>

namespace shoal::launcher {
namespace {
// Whole blocks to the kernel: a write() per event, or stdio's 4 KiB buffer
// (one every ~20 messages), cost ~10 % of an embedded fleet's window (perf).
constexpr std::size_t kLogBufferBytes = 1 << 20;
constexpr std::uint32_t kLcmLogSync = 0xEDA1DA01u;

void Put32(std::uint8_t* b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
}
void Put64(std::uint8_t* b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[i] = static_cast<std::uint8_t>(v >> (56 - 8 * i));
}
}  // namespace

LogWriter::LogWriter(const std::string& path, std::size_t flush_bytes)
    // "e": close-on-exec, so that the nodes and controllers started after it
    // do not hold the run's log open for writing.
    : path_(path), file_(std::fopen(path.c_str(), "wbe")), flush_bytes_(flush_bytes) {
  if (!file_) throw std::runtime_error("cannot write the run log " + path);
  buffer_.reserve(flush_bytes_ + 65536);
}

LogWriter::~LogWriter() {
  try {
    Flush();
  } catch (const std::exception&) {
    // Already reported by the Flush the run made at its end (Drive*).
  }
  std::fclose(file_);
}

// LCM's log event (lcm_eventlog_write_event, big-endian): sync word, event
// number, timestamp (us since the epoch), channel length, data length, the
// channel, the data.
void LogWriter::Write(const std::string& channel, const void* data, std::uint32_t size) {
  const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                               std::chrono::system_clock::now().time_since_epoch()).count();
  std::uint8_t header[28];
  Put32(header, kLcmLogSync);
  Put64(header + 4, static_cast<std::uint64_t>(events_));
  Put64(header + 12, static_cast<std::uint64_t>(now));
  Put32(header + 20, static_cast<std::uint32_t>(channel.size()));
  Put32(header + 24, size);
  const std::size_t at = buffer_.size();
  buffer_.resize(at + sizeof header + channel.size() + size);
  std::uint8_t* out = buffer_.data() + at;
  std::memcpy(out, header, sizeof header);
  std::memcpy(out + sizeof header, channel.data(), channel.size());
  if (size > 0) std::memcpy(out + sizeof header + channel.size(), data, size);
  ++events_;
  if (buffer_.size() >= flush_bytes_) Flush();
}

void LogWriter::Flush() {
  if (!buffer_.empty()) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
      throw std::runtime_error("cannot write the run log " + path_ + " (disk full?)");
    }
    buffer_.clear();
  }
  std::fflush(file_);
}

Recorder::Recorder(runtime::Bus& bus, const std::string& path) : log_(path, kLogBufferBytes) {
  auto write = [this](const lcm::ReceiveBuffer& rb, const std::string& channel) {
    log_.Write(channel, rb.data, rb.data_size);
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

void Recorder::Flush() { log_.Flush(); }

}  // namespace shoal::launcher
