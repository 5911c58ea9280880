#pragma once
// Records a distributed run: joins the multicast group on every port of the
// run's block with plain UDP sockets and reads LCM's udpm wire format (the
// "LC02" short and "LC03" fragmented datagrams) in ONE thread, writing each
// message to an LCM log (LogWriter, recorder.hpp: the format lcm-logplayer reads).
//
// Every datagram is untrusted (runtime/udpm_wire.hpp checks each header
// against LCM's limits and bounds reassembly memory and time); what fails is
// dropped and counted, never written, so log.lcm stays readable whatever
// reaches the ports. Messages of another run (their run_id) are dropped too.
//
// Why not lcm::LCM instances: one udpm instance per port means one LCM
// receive thread per port (129 threads) and two context switches per message
// in the recorder, which on two cores measurably slowed the nodes' critical
// path (hot-bunking RTF 330 recorded vs 500 unrecorded).
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "shoal/launcher/recorder.hpp"
#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/udpm_wire.hpp"

namespace shoal::launcher {

class WireRecorder final : public RunRecorder {
 public:
  WireRecorder(const runtime::BusConfig& bus, const std::string& log_path);
  // No sockets: datagrams come only through Feed (tests, replaying captures).
  WireRecorder(const std::string& log_path, std::string run_id);
  ~WireRecorder();
  WireRecorder(const WireRecorder&) = delete;
  WireRecorder& operator=(const WireRecorder&) = delete;

  // One datagram as received from `sender` (address and port).
  void Feed(const std::uint8_t* p, std::size_t n, std::uint64_t sender) { Datagram(p, n, sender); }
  // Reads everything that arrives within timeout_ms (0 = what is queued now).
  // Returns the number of messages written.
  int Drain(int timeout_ms);
  void Flush() override;
  void SetTap(RecorderTap tap) override { tap_ = std::move(tap); }  // called with every event written

  long events() const override { return events_; }
  long rejected() const override { return wire_.stats().rejected(); }
  long foreign() const { return foreign_; }
  const runtime::UdpmWireStats& wire_stats() const { return wire_.stats(); }
  std::size_t pending_bytes() const { return wire_.pending_bytes(); }
  std::int64_t last_grant_t0_utime() const { return last_grant_t0_; }
  std::int64_t last_grant_t1_utime() const { return last_grant_t1_; }
  // Remember the stamps recorded on `channel` (a stamped stream), for Recorded.
  void Watch(const std::string& channel) { watched_[channel]; }
  bool Recorded(const std::string& channel, std::int64_t utime) const;
  bool run_ended() const { return run_ended_; }  // the run's SHOAL_RUN_END was recorded

 private:
  void Datagram(const std::uint8_t* p, std::size_t n, std::uint64_t sender);
  void Write(const std::string& channel, const std::uint8_t* data, std::size_t size);

  std::vector<int> fds_;
  LogWriter log_;
  runtime::UdpmReassembler wire_;
  std::vector<std::uint8_t> buf_;
  std::string run_id_;
  long events_{0}, foreign_{0};
  std::int64_t last_grant_t0_{0}, last_grant_t1_{0};
  std::map<std::string, std::set<std::int64_t>> watched_;  // channel -> stamps recorded
  bool run_ended_{false};
  RecorderTap tap_;
};

}  // namespace shoal::launcher
