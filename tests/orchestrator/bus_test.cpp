// The direct in-process queue's order (runtime/bus.hpp): what a handler
// publishes is dispatched next, ahead of the message's other handlers and
// of what was queued before; PublishAfterQueued and what is published
// outside a handler queue at the back; a chain of handlers longer than
// kMaxDepthFirst falls back to FIFO, so it cannot starve the queue. The
// order is what the embedded loop's overlap rests on (docs/ARCHITECTURE.md,
// "Embedded runs on every core"); these tests pin it.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <shoal/test_value_t.hpp>

#include "shoal/runtime/bus.hpp"

namespace shoal::runtime {
namespace {

BusConfig Direct() {
  BusConfig c;
  c.embedded = true;
  return c;
}

shoal::test_value_t Value(const std::string& sender, std::int64_t v) {
  shoal::test_value_t m{};
  m.sender = sender;
  m.value = v;
  return m;
}

void DrainAll(Bus& bus) {
  for (int i = 0; i < 10000 && bus.HandleUntil(WallClock::time_point{}) > 0; ++i) {
  }
}

TEST(DirectQueue, AHandlersMessagesComeBeforeTheOtherHandlersAndWhatWasQueued) {
  Bus bus(Direct());
  std::vector<std::string> seen;
  // Two handlers of X: the first answers each X with Y; the second only records.
  bus.Subscribe<shoal::test_value_t>("X", [&](const shoal::test_value_t& m, const std::string&) {
    seen.push_back("first:X" + std::to_string(m.value));
    bus.Publish("Y", Value("first", m.value));
  });
  bus.Subscribe<shoal::test_value_t>("X", [&](const shoal::test_value_t& m, const std::string&) {
    seen.push_back("second:X" + std::to_string(m.value));
  });
  bus.Subscribe<shoal::test_value_t>("Y", [&](const shoal::test_value_t& m, const std::string&) {
    seen.push_back("Y" + std::to_string(m.value));
  });
  bus.Publish("X", Value("outside", 1));
  bus.Publish("X", Value("outside", 2));
  DrainAll(bus);
  EXPECT_EQ(seen, (std::vector<std::string>{"first:X1", "Y1", "second:X1", "first:X2", "Y2", "second:X2"}));
}

TEST(DirectQueue, ANewWindowQueuesBehindEverythingEvenFromAHandler) {
  Bus bus(Direct());
  std::vector<std::string> seen;
  bus.Subscribe<shoal::test_value_t>("DONE", [&](const shoal::test_value_t& m, const std::string&) {
    seen.push_back("DONE" + std::to_string(m.value));
    if (m.value == 1) bus.PublishAfterQueued("GRANT", Value("orchestrator", 1));
  });
  bus.Subscribe<shoal::test_value_t>("GRANT", [&](const shoal::test_value_t&, const std::string&) {
    seen.push_back("GRANT");
  });
  bus.Subscribe<shoal::test_value_t>("NAV", [&](const shoal::test_value_t&, const std::string&) {
    seen.push_back("NAV");
  });
  bus.Publish("DONE", Value("a", 1));
  bus.Publish("NAV", Value("a", 0));  // queued before the GRANT is published: dispatched before it
  DrainAll(bus);
  EXPECT_EQ(seen, (std::vector<std::string>{"DONE1", "NAV", "GRANT"}));
}

TEST(DirectQueue, AHandlerThatAnswersEveryMessageCannotStarveTheQueue) {
  Bus bus(Direct());
  std::vector<std::string> seen;
  bus.Subscribe<shoal::test_value_t>("ECHO", [&](const shoal::test_value_t& m, const std::string&) {
    seen.push_back("ECHO" + std::to_string(m.value));
    if (m.value < 100) bus.Publish("ECHO", Value("echo", m.value + 1));  // forever, as far as the queue knows
  });
  bus.Subscribe<shoal::test_value_t>("OTHER", [&](const shoal::test_value_t&, const std::string&) {
    seen.push_back("OTHER");
  });
  bus.Publish("ECHO", Value("outside", 0));
  bus.Publish("OTHER", Value("outside", 0));
  DrainAll(bus);
  // Depth first for kMaxDepthFirst generations (ECHO0 .. ECHO8), then the
  // next echo queues behind OTHER.
  const auto other = std::find(seen.begin(), seen.end(), "OTHER") - seen.begin();
  EXPECT_EQ(other, Bus::kMaxDepthFirst + 1) << ::testing::PrintToString(seen);
  EXPECT_EQ(seen.back(), "ECHO100");
  EXPECT_EQ(seen.size(), 102u);
}

TEST(DirectQueue, ASubscriptionMadeWhileAMessageIsQueuedGetsItOnlyIfMadeBeforeItsDispatch) {
  Bus bus(Direct());
  int first = 0, late = 0;
  bus.Subscribe<shoal::test_value_t>("Z", [&](const shoal::test_value_t&, const std::string&) {
    ++first;
    if (first == 1) {
      // Subscribed while Z is being dispatched: not this Z, but the next.
      bus.Subscribe<shoal::test_value_t>("Z", [&](const shoal::test_value_t&, const std::string&) { ++late; });
    }
  });
  bus.Publish("Z", Value("outside", 1));
  bus.Publish("Z", Value("outside", 2));
  DrainAll(bus);
  EXPECT_EQ(first, 2);
  EXPECT_EQ(late, 1);
}

TEST(DirectQueue, ChannelStringsThatDieAndComeBackAtTheSameAddressStillRouteByName) {
  Bus bus(Direct());
  std::vector<std::string> seen;
  for (const char* ch : {"A.STATE", "B.STATE"}) {
    bus.Subscribe<shoal::test_value_t>(ch, [&, ch](const shoal::test_value_t&, const std::string&) {
      seen.push_back(ch);
    });
  }
  for (int i = 0; i < 4; ++i) {
    const std::string channel = i % 2 == 0 ? "A.STATE" : "B.STATE";  // often the same stack slot
    bus.Publish(channel, Value("outside", i));
  }
  DrainAll(bus);
  EXPECT_EQ(seen, (std::vector<std::string>{"A.STATE", "B.STATE", "A.STATE", "B.STATE"}));
}

}  // namespace
}  // namespace shoal::runtime
