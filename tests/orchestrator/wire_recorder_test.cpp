// launcher/wire_recorder.hpp: what the distributed run's recorder writes, fed
// datagrams directly (the hostile-input fuzz is udpm_wire_test's): every
// message of the run in arrival order, byte for byte, other runs' messages
// dropped, and the bookkeeping the launcher reads (last grant, run end,
// stamps of watched streams, the tap).
#include "shoal/launcher/wire_recorder.hpp"

#include <gtest/gtest.h>
#include <memory>
#include <filesystem>
#include <fcntl.h>

#include <lcm/lcm-cpp.hpp>

#include <shoal/grant_t.hpp>
#include <shoal/run_end_t.hpp>
#include <shoal/test_value_t.hpp>

#include <string>
#include <vector>

namespace shoal::launcher {
namespace {

using Bytes = std::vector<std::uint8_t>;

template <class M>
Bytes Encode(const M& m) {
  Bytes b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// LCM's short udpm datagram ("LC02", sequence number, channel NUL, payload).
Bytes Datagram(std::uint32_t seq, const std::string& channel, const Bytes& payload) {
  Bytes d;
  for (std::uint32_t v : {0x4c433032u, seq})
    for (int s = 24; s >= 0; s -= 8) d.push_back(static_cast<std::uint8_t>(v >> s));
  d.insert(d.end(), channel.begin(), channel.end());
  d.push_back(0);
  d.insert(d.end(), payload.begin(), payload.end());
  return d;
}

shoal::test_value_t Value(std::int64_t utime, const std::string& run_id) {
  shoal::test_value_t v{};
  v.utime = utime;
  v.run_id = run_id;
  v.sender = "a";
  v.seq = utime / 1000;
  v.value = 42 + utime;
  return v;
}

struct Logged {
  std::string channel;
  Bytes data;
};
std::vector<Logged> ReadLog(const std::string& path) {
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  std::vector<Logged> out;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const auto* p = static_cast<const std::uint8_t*>(e->data);
    out.push_back({e->channel, Bytes(p, p + e->datalen)});
  }
  return out;
}

// Its sockets are close-on-exec: the launcher starts every node and
// controller after opening them, and each of those held all 129 before.
TEST(WireRecorder, ProcessesStartedAfterItDoNotInheritItsSocketsOrItsLog) {
  runtime::BusConfig bus;
  bus.base_port = 7667 + 64 * 130;  // a block of its own
  std::unique_ptr<WireRecorder> rec;
  try {
    rec = std::make_unique<WireRecorder>(bus, ::testing::TempDir() + "/wire_recorder_cloexec.lcm");
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no multicast here: " << e.what();
  }
  int sockets = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const auto target = std::filesystem::read_symlink(entry.path(), ec).string();
    if (ec || target.rfind("socket:", 0) != 0) continue;
    const int fd = std::stoi(entry.path().filename().string());
    ++sockets;
    EXPECT_NE(::fcntl(fd, F_GETFD) & FD_CLOEXEC, 0) << "fd " << fd << " (" << target << ") is inherited by children";
  }
  EXPECT_GE(sockets, bus.PortCount());
  // ... nor the log it writes.
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const auto target = std::filesystem::read_symlink(entry.path(), ec).string();
    if (ec || target.find("wire_recorder_cloexec.lcm") == std::string::npos) continue;
    EXPECT_NE(::fcntl(std::stoi(entry.path().filename().string()), F_GETFD) & FD_CLOEXEC, 0) << target;
  }
}

TEST(WireRecorder, WritesTheRunsMessagesInOrderAndDropsOtherRuns) {
  const std::string path = ::testing::TempDir() + "/wire_recorder_order.lcm";
  shoal::grant_t g{};
  g.utime = g.t0_utime = 200000;
  g.t1_utime = 400000;
  g.run_id = "run-1";
  g.sender = "orchestrator";
  g.window = g.seq = 1;
  const Bytes grant = Encode(g);
  const Bytes mine = Encode(Value(200000, "run-1"));
  const Bytes theirs = Encode(Value(200000, "run-2"));
  const Bytes not_shoal = {1, 2, 3, 4, 5};  // too short to carry a run id: kept
  std::vector<std::string> tapped;
  {
    WireRecorder rec(path, "run-1");
    rec.SetTap([&](const std::string& ch, const std::uint8_t*, std::size_t n) {
      tapped.push_back(ch + ":" + std::to_string(n));
    });
    EXPECT_EQ(rec.last_grant_t0_utime(), 0);
    const Bytes d1 = Datagram(1, "SHOAL_GRANT", grant);
    rec.Feed(d1.data(), d1.size(), 7);
    const Bytes d2 = Datagram(2, "TEST.a", mine), d3 = Datagram(3, "TEST.a", theirs),
                d4 = Datagram(4, "RAW", not_shoal), bad = {0x4c, 0x43, 0x30};
    rec.Feed(d2.data(), d2.size(), 7);
    rec.Feed(d3.data(), d3.size(), 9);
    rec.Feed(d4.data(), d4.size(), 7);
    rec.Feed(bad.data(), bad.size(), 7);  // not a datagram: rejected, never written
    EXPECT_EQ(rec.events(), 3);
    EXPECT_EQ(rec.foreign(), 1);
    EXPECT_EQ(rec.rejected(), 1);
    EXPECT_EQ(rec.last_grant_t0_utime(), 200000);
    EXPECT_EQ(rec.last_grant_t1_utime(), 400000);
    EXPECT_FALSE(rec.run_ended());
    rec.Flush();
  }
  EXPECT_EQ(tapped, (std::vector<std::string>{"SHOAL_GRANT:" + std::to_string(grant.size()),
                                              "TEST.a:" + std::to_string(mine.size()), "RAW:5"}));
  const std::vector<Logged> log = ReadLog(path);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].channel, "SHOAL_GRANT");
  EXPECT_EQ(log[0].data, grant);
  EXPECT_EQ(log[1].channel, "TEST.a");
  EXPECT_EQ(log[1].data, mine);
  EXPECT_EQ(log[2].channel, "RAW");
  EXPECT_EQ(log[2].data, not_shoal);
}

TEST(WireRecorder, RemembersTheStampsOfWatchedStreamsAndTheRunEnd) {
  const std::string path = ::testing::TempDir() + "/wire_recorder_watch.lcm";
  WireRecorder rec(path, "run-1");
  rec.Watch("TEST.a");
  std::uint32_t seq = 0;
  for (const std::int64_t t : {0, 200000, 600000}) {
    const Bytes d = Datagram(++seq, "TEST.a", Encode(Value(t, "run-1")));
    rec.Feed(d.data(), d.size(), 1);
  }
  const Bytes other = Datagram(++seq, "TEST.b", Encode(Value(400000, "run-1")));  // not watched
  rec.Feed(other.data(), other.size(), 1);
  EXPECT_TRUE(rec.Recorded("TEST.a", 0));
  EXPECT_TRUE(rec.Recorded("TEST.a", 600000));
  EXPECT_FALSE(rec.Recorded("TEST.a", 400000));
  EXPECT_FALSE(rec.Recorded("TEST.b", 400000));
  // Another run's end is not this run's end.
  shoal::run_end_t e{};
  e.utime = 800000;
  e.run_id = "run-2";
  e.sender = "orchestrator";
  e.reason = "complete";
  Bytes d = Datagram(++seq, "SHOAL_RUN_END", Encode(e));
  rec.Feed(d.data(), d.size(), 1);
  EXPECT_FALSE(rec.run_ended());
  e.run_id = "run-1";
  d = Datagram(++seq, "SHOAL_RUN_END", Encode(e));
  rec.Feed(d.data(), d.size(), 1);
  EXPECT_TRUE(rec.run_ended());
  EXPECT_EQ(rec.events(), 5);
  EXPECT_EQ(rec.foreign(), 1);
}

TEST(WireRecorder, AnUnwritableLogIsAnErrorNamingIt) {
  try {
    WireRecorder rec("/nonexistent-dir/log.lcm", "run-1");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write the run log /nonexistent-dir/log.lcm");
  }
}

}  // namespace
}  // namespace shoal::launcher
