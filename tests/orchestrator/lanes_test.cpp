// Embedded runs on several threads (launcher/lanes.hpp): the lane of each
// node, and results bit-identical to one thread. The time protocol makes a
// run's results independent of placement (docs/PROTOCOL.md), so the state
// digests, the orchestrator's hash over every participant's state after
// every window, must be equal at 1, 2 and 4 threads; any difference (a
// message lost between lanes, a node reading another thread's half-written
// state) shows in them.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <fstream>
#include <string>
#include <vector>

#include "shoal/launcher/bench.hpp"
#include "shoal/launcher/lanes.hpp"
#include "shoal/launcher/run.hpp"
#include "shoal/runtime/scenario.hpp"

namespace shoal::launcher {
namespace {

NodeSpec Spec(const std::string& name, const std::string& group) {
  NodeSpec n;
  n.name = name;
  n.lane_group = group;
  return n;
}

TEST(Lanes, AGroupStaysOnOneLaneAndServersStayOnLaneZero) {
  const std::vector<NodeSpec> specs = {Spec("environment", ""), Spec("acoustics", ""), Spec("a", "a"),
                                       Spec("b", "b"),          Spec("c", "c"),         Spec("a-controller", "a"),
                                       Spec("b-controller", "b"), Spec("c-controller", "c")};
  EXPECT_EQ(LaneCount(1, specs), 1);
  EXPECT_EQ(LaneCount(2, specs), 2);
  EXPECT_EQ(LaneCount(64, specs), 4);  // three groups and lane 0: more threads would idle
  EXPECT_EQ(AssignLanes(1, specs), (std::vector<int>{0, 0, 0, 0, 0, 0, 0, 0}));
  // Two lanes, three groups: the servers count as half a group, so the odd
  // group goes to lane 1 (loads 1.5 and 2).
  EXPECT_EQ(AssignLanes(2, specs), (std::vector<int>{0, 0, 1, 0, 1, 1, 0, 1}));
  // More lanes than groups: every group alone, lane 0 only the servers.
  EXPECT_EQ(AssignLanes(4, specs), (std::vector<int>{0, 0, 3, 2, 1, 3, 2, 1}));
  // Eight groups on two lanes: 4 each.
  std::vector<NodeSpec> fleet = {Spec("acoustics", "")};
  for (int i = 0; i < 8; ++i) fleet.push_back(Spec("v" + std::to_string(i), "v" + std::to_string(i)));
  const auto lanes = AssignLanes(2, fleet);
  EXPECT_EQ(std::count(lanes.begin(), lanes.end(), 0), 1 + 4);
}

struct Outcome {
  std::string status;
  std::vector<std::string> digests;
  std::vector<bool> verdicts;
};

Outcome RunOn(const runtime::Scenario& s, int threads) {
  RunOptions o;
  o.embedded = true;
  o.threads = threads;
  o.quiet = true;
  o.out_dir = "/tmp/shoal-lanes-test-" + std::to_string(::getpid()) + "-" + s.name + "-" + std::to_string(threads);
  const RunResult r = Run(s, o, "");
  std::filesystem::remove_all(o.out_dir);
  Outcome out{r.status, StateDigests(r.summary_json), {}};
  for (const auto& a : r.assertions) out.verdicts.push_back(a.passed);
  return out;
}

void ExpectSameOnEveryThreadCount(const runtime::Scenario& s, std::size_t participants) {
  const Outcome one = RunOn(s, 1);
  ASSERT_EQ(one.status, "complete");
  ASSERT_EQ(one.digests.size(), participants);
  for (const int threads : {2, 4}) {
    const Outcome many = RunOn(s, threads);
    EXPECT_EQ(many.status, "complete") << threads << " threads";
    EXPECT_EQ(many.digests, one.digests) << s.name << " on " << threads << " threads";
    EXPECT_EQ(many.verdicts, one.verdicts) << s.name << " on " << threads << " threads";
  }
}

// A node that publishes `count` numbered messages on its channel, some from
// its Poll and some from a handler (as nodes do), and counts what it hears
// on every other node's channel.
class Chatter final : public EmbeddedNode {
 public:
  Chatter(runtime::Bus& bus, std::string name, int count) : bus_(bus), name_(std::move(name)), count_(count) {
    bus_.SubscribeRaw("CHAT_.*", [this](const lcm::ReceiveBuffer& rb, const std::string& ch) {
      if (ch == "CHAT_" + name_) return;
      ++heard_[ch];
      ++total_;
      // Answer from the handler too: a message published while the queue is dispatched.
      if (rb.data_size > 0 && static_cast<const std::uint8_t*>(rb.data)[0] == 0 && sent_ < count_) Send();
    });
  }
  void Poll(runtime::WallClock::time_point) override {
    if (sent_ < count_) Send();
  }
  bool ended() const override { return sent_ >= count_; }
  const std::map<std::string, int>& heard() const { return heard_; }  // after Run
  int total() const { return total_.load(); }                          // any time, any thread

 private:
  void Send() {
    const std::uint8_t b[2] = {static_cast<std::uint8_t>(sent_ % 2), static_cast<std::uint8_t>(sent_)};
    bus_.PublishRaw("CHAT_" + name_, b, sizeof b);
    ++sent_;
  }
  runtime::Bus& bus_;
  std::string name_;
  int count_;
  int sent_{0};
  std::map<std::string, int> heard_;
  std::atomic<int> total_{0};
};

// One exchange of kCount messages per node between 6 nodes on 3 lanes.
void ExpectEveryMessageOnceOnEveryOtherLane() {
  constexpr int kCount = 3000;
  runtime::BusConfig config;
  config.embedded = true;
  Lanes lanes(3, config);
  std::vector<Chatter*> nodes;
  for (int i = 0; i < 6; ++i) {
    auto n = std::make_unique<Chatter>(lanes.bus(i % 3), "n" + std::to_string(i), kCount);
    nodes.push_back(n.get());
    lanes.Add(i % 3, std::move(n));
  }
  const auto all_heard = [&] {
    for (const Chatter* n : nodes) {
      if (n->total() < 5 * kCount) return false;
    }
    return true;
  };
  const auto give_up = runtime::WallClock::now() + std::chrono::seconds(5);
  lanes.Run([](runtime::WallClock::time_point) {},
            [&] { return all_heard() || runtime::WallClock::now() > give_up; });
  for (const Chatter* n : nodes) {
    ASSERT_EQ(n->heard().size(), 5u);
    for (const auto& [ch, k] : n->heard()) EXPECT_EQ(k, kCount) << ch;  // none lost, none twice
  }
}

// The switchboard's rule is exact, not a timing: a message published from a
// Poll while mail waits must still be forwarded (and the mail not). Several
// rounds, as a slip shows only when mail arrives at that moment.
TEST(Lanes, EveryMessageReachesEveryOtherLaneExactlyOnce) {
  for (int round = 0; round < 5 && !HasFailure(); ++round) ExpectEveryMessageOnceOnEveryOtherLane();
}

TEST(Lanes, HotbunkIsBitIdenticalOn1_2And4Threads) {
  const auto s = runtime::LoadScenario(SHOAL_SOURCE_DIR "/scenarios/hotbunk.yaml");
  ExpectSameOnEveryThreadCount(s, 3);  // sv, rv, acoustics
}

TEST(Lanes, FleetOf8IsBitIdenticalOn1_2And4Threads) {
  const std::string file = "/tmp/shoal-lanes-fleet-" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(file) << FleetScenario(8, 120.0, SHOAL_SOURCE_DIR);
  const auto s = runtime::LoadScenario(file);
  std::filesystem::remove(file);
  ExpectSameOnEveryThreadCount(s, 9);  // 8 vehicles, acoustics
}

}  // namespace
}  // namespace shoal::launcher
