// The time protocol in one process (the embedded bus; no network): ordering, next-event
// scheduling, a late DONE holding the run, duplicates and reordering.
#include <gtest/gtest.h>

#include <map>

#include <shoal/done_t.hpp>
#include <shoal/grant_t.hpp>
#include <shoal/resend_t.hpp>
#include <shoal/test_value_t.hpp>

#include "shoal/orchestrator/orchestrator.hpp"
#include "shoal/runtime/node_main.hpp"
#include "shoal/testnode/test_node.hpp"

namespace shoal {
namespace {

using runtime::WallClock;

runtime::BusConfig Memq() {
  runtime::BusConfig c;
  c.embedded = true;
  return c;
}

orchestrator::OrchestratorParams Params(std::vector<std::string> names, std::int64_t duration_utime) {
  orchestrator::OrchestratorParams p;
  p.run_id = "test-run";
  p.keep_state_hashes = true;
  p.participants = std::move(names);
  p.duration_utime = duration_utime;
  p.max_window_utime = 200'000;
  return p;
}

// Runs the loop until the orchestrator finishes (or 10 s of wall time).
void Drive(runtime::Bus& bus, orchestrator::Orchestrator& o, const std::function<void(WallClock::time_point)>& extra) {
  const auto deadline = WallClock::now() + std::chrono::seconds(10);
  runtime::RunLoop(
      bus,
      [&](WallClock::time_point now) {
        extra(now);
        o.Poll(now);
        if (now > deadline) o.Abort("test", "test deadline");
      },
      [&] { return o.finished(); }, std::chrono::seconds(10), 1);
}

TEST(Protocol, WindowsAdvanceInOrderAndCoverTheRun) {
  runtime::Bus bus(Memq());
  orchestrator::Orchestrator o(bus, Params({"p"}, 2'000'000));
  runtime::Participant p(bus, "p", "test", "test-run");
  std::vector<runtime::Window> seen;
  p.OnWindow([&](const runtime::Window& w) {
    seen.push_back(w);
    p.Finish(-1, 0);
  });
  Drive(bus, o, [&](auto now) { p.Poll(now); });
  ASSERT_EQ(o.status(), orchestrator::RunStatus::kComplete);
  ASSERT_EQ(seen.size(), 10u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(seen[i].t0_utime, static_cast<std::int64_t>(i) * 200'000);
    EXPECT_EQ(seen[i].t1_utime, seen[i].t0_utime + 200'000);  // windows tile the run: no gap, no overlap
  }
  EXPECT_TRUE(seen.back().final);
}

TEST(Protocol, PacingHoldsGrantsToTheWallClock) {
  // --rtf 10: 2 s of sim time may not take less than 0.2 s of wall time (the
  // last window is granted at t0 = 1.8 s, so at least 0.18 s must pass).
  runtime::Bus bus(Memq());
  auto params = Params({"p"}, 2'000'000);
  params.rtf = 10.0;
  orchestrator::Orchestrator o(bus, params);
  runtime::Participant p(bus, "p", "test", "test-run");
  p.OnWindow([&](const runtime::Window&) { p.Finish(-1, 0); });
  const auto t0 = WallClock::now();
  Drive(bus, o, [&](auto now) { p.Poll(now); });
  const double wall_s = std::chrono::duration<double>(WallClock::now() - t0).count();
  EXPECT_EQ(o.status(), orchestrator::RunStatus::kComplete);
  EXPECT_GE(wall_s, 0.18);
  EXPECT_LT(wall_s, 2.0);  // and it does not stall
}

TEST(Protocol, NextEventSchedulingHonoursTheEarliestNeed) {
  // One participant needs a sync point 50 ms into each window; the window
  // must end there even though the maximum window is 200 ms.
  runtime::Bus bus(Memq());
  orchestrator::Orchestrator o(bus, Params({"a", "b"}, 1'000'000));
  runtime::Participant a(bus, "a", "test", "test-run"), b(bus, "b", "test", "test-run");
  std::vector<std::int64_t> t1s;
  a.OnWindow([&](const runtime::Window& w) {
    t1s.push_back(w.t1_utime);
    a.Finish(w.t1_utime + 50'000, 0);
  });
  b.OnWindow([&](const runtime::Window&) { b.Finish(-1, 0); });
  Drive(bus, o, [&](auto now) {
    a.Poll(now);
    b.Poll(now);
  });
  ASSERT_EQ(o.status(), orchestrator::RunStatus::kComplete);
  ASSERT_GE(t1s.size(), 3u);
  EXPECT_EQ(t1s[0], 200'000);  // nobody has asked for anything before the first DONE
  EXPECT_EQ(t1s[1], 250'000);
  EXPECT_EQ(t1s[2], 300'000);
}

TEST(Protocol, ALateDoneHoldsTheRun) {
  runtime::Bus bus(Memq());
  orchestrator::Orchestrator o(bus, Params({"fast", "slow"}, 1'000'000));
  runtime::Participant fast(bus, "fast", "test", "test-run"), slow(bus, "slow", "test", "test-run");
  std::int64_t fast_windows = 0;
  bool slow_pending = false;
  fast.OnWindow([&](const runtime::Window&) {
    ++fast_windows;
    fast.Finish(-1, 0);
  });
  slow.OnWindow([&](const runtime::Window&) { slow_pending = true; });
  const auto release_at = WallClock::now() + std::chrono::milliseconds(200);
  std::int64_t fast_windows_while_held = -1;
  Drive(bus, o, [&](auto now) {
    fast.Poll(now);
    slow.Poll(now);
    if (slow_pending && now < release_at) {
      fast_windows_while_held = fast_windows;  // must stay at 1 while slow holds window 0
    } else if (slow_pending) {
      slow_pending = false;
      slow.Finish(-1, 0);
    }
  });
  EXPECT_EQ(fast_windows_while_held, 1);
  EXPECT_EQ(o.status(), orchestrator::RunStatus::kComplete);
  EXPECT_EQ(fast_windows, 5);
  // The held window was re-granted while waiting, naming only the slow one:
  // the fast participant, already done, stays quiet (before, every
  // retransmission made every finished participant re-send its DONE: N
  // answers per lost datagram, the storm that collapsed runs of 64).
  EXPECT_GT(o.records().at("slow").grant_resends, 0);
  EXPECT_EQ(o.records().at("fast").grant_resends, 0);
  EXPECT_EQ(o.records().at("fast").duplicate_dones, 0);
  EXPECT_EQ(fast.stats().done_repeats, 0);
}

TEST(Protocol, DuplicatesAndReorderedMessagesAreHarmless) {
  // Reference run, then the same run with every grant and DONE duplicated,
  // stale DONEs replayed, and a peer's value arriving before the grant.
  auto run = [](bool noisy) {
    runtime::Bus bus(Memq());
    orchestrator::Orchestrator o(bus, Params({"a", "b"}, 2'000'000));
    testnode::TestNode a(bus, "a", "test-run", {"b"}, 5), b(bus, "b", "test-run", {"a"}, 5);
    std::vector<shoal::done_t> dones;
    if (noisy) {
      bus.Subscribe<shoal::grant_t>("SHOAL_GRANT", [&](const shoal::grant_t& g, const std::string&) {
        static thread_local int depth = 0;
        if (depth++ == 0) bus.Publish("SHOAL_GRANT", g);  // duplicate every grant once
        --depth;
      });
      bus.Subscribe<shoal::done_t>("SHOAL_DONE", [&](const shoal::done_t& d, const std::string&) {
        dones.push_back(d);
      });
    }
    Drive(bus, o, [&](auto now) {
      a.Poll(now);
      b.Poll(now);
      if (noisy && dones.size() > 3) {
        // Replay a stale DONE out of order, twice.
        bus.Publish("SHOAL_DONE", dones[dones.size() - 3]);
        bus.Publish("SHOAL_DONE", dones[0]);
        dones.clear();
      }
    });
    EXPECT_EQ(o.status(), orchestrator::RunStatus::kComplete);
    return std::make_pair(o.records().at("a").state_hashes, o.records().at("b").state_hashes);
  };
  const auto clean = run(false);
  const auto noisy = run(true);
  EXPECT_EQ(clean.first.size(), 10u);
  EXPECT_EQ(clean, noisy);
}

TEST(Protocol, AnEarlyInputIsHeldUntilItsWindow) {
  runtime::Bus bus(Memq());
  runtime::ParticipantStats stats;
  int arrivals = 0;
  runtime::Inbox<shoal::test_value_t> in(bus, "TEST.x", "r", &stats, [&] { ++arrivals; });
  shoal::test_value_t v{};
  v.utime = 400'000;
  v.run_id = "r";
  v.value = 42;
  bus.Publish("TEST.x", v);
  bus.Publish("TEST.x", v);  // duplicate
  v.run_id = "another-run";
  bus.Publish("TEST.x", v);  // another run's traffic: ignored
  for (int i = 0; i < 3; ++i) bus.HandleOnce(10);
  EXPECT_EQ(arrivals, 1);
  EXPECT_EQ(stats.duplicates_dropped, 1);
  ASSERT_TRUE(in.Has(400'000));
  EXPECT_EQ(in.Get(400'000)->value, 42);
}

TEST(Protocol, ALostInputIsReRequestedAndResent) {
  runtime::Bus bus(Memq());
  runtime::ParticipantStats stats;
  runtime::StreamCache<shoal::test_value_t> out(bus, "TEST.y", "r");
  runtime::ProtocolTiming timing;
  timing.resend_after = std::chrono::milliseconds(5);
  shoal::test_value_t v{};
  v.utime = 200'000;
  v.run_id = "r";
  v.value = 7;
  // "Lose" the original: it is published before the receiver exists.
  out.Publish(v);
  bus.HandleOnce(10);
  runtime::Inbox<shoal::test_value_t> in(bus, "TEST.y", "r", &stats, {}, timing);
  in.Want(200'000, WallClock::now());
  const auto deadline = WallClock::now() + std::chrono::seconds(2);
  while (!in.Has(200'000) && WallClock::now() < deadline) {
    bus.HandleOnce(2);
    in.Poll(WallClock::now(), "tester");
  }
  EXPECT_TRUE(in.Has(200'000));
  EXPECT_GE(stats.resends_requested, 1);
  EXPECT_GE(out.resent(), 1);
}

TEST(Protocol, AnItemAskedForBeforeItExistsIsPublishedTwice) {
  // Rule (runtime/stamped.hpp): the asker is past its timeout and backing
  // off, so the first copy's loss would cost its next, longer timeout.
  runtime::Bus bus(Memq());
  runtime::StreamCache<shoal::test_value_t> out(bus, "TEST.z", "r");
  int copies = 0;
  bus.Subscribe<shoal::test_value_t>("TEST.z", [&](const shoal::test_value_t&, const std::string&) { ++copies; });
  shoal::resend_t ask{};
  ask.utime = 400'000;
  ask.run_id = "r";
  ask.sender = "tester";
  ask.channel = "TEST.z";
  bus.Publish(runtime::ResendChannel("TEST.z"), ask);
  ask.utime = 600'000;
  ask.run_id = "another-run";  // another run's request: ignored
  bus.Publish(runtime::ResendChannel("TEST.z"), ask);
  for (int i = 0; i < 3; ++i) bus.HandleOnce(10);
  shoal::test_value_t v{};
  v.run_id = "r";
  v.utime = 200'000;  // not asked for: once
  out.Publish(v);
  v.utime = 400'000;  // asked for: twice
  out.Publish(v);
  v.utime = 600'000;
  out.Publish(v);
  for (int i = 0; i < 6; ++i) bus.HandleOnce(10);
  EXPECT_EQ(copies, 1 + 2 + 1);
  EXPECT_EQ(out.resent(), 1);
}

TEST(Protocol, ADoneAfterARepeatedGrantIsSentTwice) {
  // Rule (runtime/participant.cpp): a grant repeated while the node works
  // means the orchestrator is backing off on it; its DONE goes out twice.
  runtime::Bus bus(Memq());
  runtime::Participant part(bus, "a", "test", "r");
  int windows = 0;
  part.OnWindow([&](const runtime::Window&) { ++windows; });
  std::vector<std::int64_t> dones;
  bus.Subscribe<shoal::done_t>("SHOAL_DONE", [&](const shoal::done_t& d, const std::string&) { dones.push_back(d.window); });
  shoal::grant_t g{};
  g.run_id = "r";
  g.window = 0;
  g.t0_utime = 0;
  g.t1_utime = 200'000;
  bus.Publish("SHOAL_GRANT", g);
  for (int i = 0; i < 3; ++i) bus.HandleOnce(10);
  part.Finish(200'000, 1);  // window 0: granted once -> one DONE
  g.window = 1;
  g.t0_utime = 200'000;
  g.t1_utime = 400'000;
  bus.Publish("SHOAL_GRANT", g);
  bus.Publish("SHOAL_GRANT", g);  // repeated while working
  for (int i = 0; i < 3; ++i) bus.HandleOnce(10);
  part.Finish(400'000, 2);
  for (int i = 0; i < 3; ++i) bus.HandleOnce(10);
  EXPECT_EQ(windows, 2);
  EXPECT_EQ(dones, (std::vector<std::int64_t>{0, 1, 1}));
}

TEST(Protocol, AfterADoubledGrantDonesAndStreamsGoOutTwiceForEightWindows) {
  // Rule (runtime/participant.cpp, stamped.hpp): the orchestrator sends
  // each grant twice under sustained loss, both copies naming nobody; a
  // participant that got a grant twice in one of the last 8 windows sends
  // its DONEs and stamped streams twice and does not answer the grant's
  // second copy a third time. A re-sent grant names whom it lacks, and is
  // answered.
  runtime::Bus bus(Memq());
  runtime::Participant part(bus, "a", "test", "r");
  runtime::StreamCache<shoal::test_value_t> out(bus, "TEST.a", "r", &part);
  part.OnWindow([&](const runtime::Window& w) {
    shoal::test_value_t v{};
    v.run_id = "r";
    v.utime = w.t0_utime;
    out.Publish(v);
    part.Finish(w.t1_utime, 1);
  });
  std::map<std::int64_t, int> dones, values;
  bus.Subscribe<shoal::done_t>("SHOAL_DONE", [&](const shoal::done_t& d, const std::string&) { ++dones[d.window]; });
  bus.Subscribe<shoal::test_value_t>("TEST.a", [&](const shoal::test_value_t& v, const std::string&) {
    ++values[v.utime / 200'000];
  });
  auto grant = [&](std::int64_t k, int copies, std::vector<std::string> missing = {}) {
    shoal::grant_t g{};
    g.run_id = "r";
    g.window = k;
    g.t0_utime = k * 200'000;
    g.t1_utime = (k + 1) * 200'000;
    g.missing = std::move(missing);
    g.n_missing = static_cast<std::int32_t>(g.missing.size());
    for (int c = 0; c < copies; ++c) bus.Publish("SHOAL_GRANT", g);
    for (int i = 0; i < 8; ++i) bus.HandleOnce(1);
  };
  grant(0, 1);           // once: one DONE, one value
  grant(1, 2);           // twice, not yet redundant: the second copy is answered
  grant(2, 2);           // redundant: two DONEs, two values, the second copy not answered
  grant(2, 1, {"a"});    // a re-sent grant naming it: answered
  grant(2, 1, {"b"});    // naming another: not
  for (std::int64_t k = 3; k <= 11; ++k) grant(k, 1);  // once: still redundant for windows 3..10
  std::map<std::int64_t, int> want_dones{{0, 1}, {1, 2}, {2, 3}}, want_values{{0, 1}, {1, 1}, {2, 2}};
  for (std::int64_t k = 3; k <= 10; ++k) want_dones[k] = want_values[k] = 2;
  want_dones[11] = want_values[11] = 1;
  EXPECT_EQ(dones, want_dones);
  EXPECT_EQ(values, want_values);
  EXPECT_EQ(out.doubled(), 9);
  EXPECT_FALSE(part.redundant());
}

TEST(Protocol, ASilentParticipantAbortsTheRunNamingIt) {
  runtime::Bus bus(Memq());
  auto params = Params({"ok", "mute"}, 10'000'000);
  params.hard_timeout = std::chrono::milliseconds(300);
  orchestrator::Orchestrator o(bus, params);
  runtime::Participant ok(bus, "ok", "test", "test-run"), mute(bus, "mute", "test", "test-run");
  ok.OnWindow([&](const runtime::Window&) { ok.Finish(-1, 0); });
  mute.OnWindow([&](const runtime::Window& w) {
    if (w.index < 3) mute.Finish(-1, 0);  // then never again, and no heartbeats
  });
  const auto t0 = WallClock::now();
  Drive(bus, o, [&](auto now) {
    ok.Poll(now);
    if (mute.window().index < 3) mute.Poll(now);
  });
  const double waited_s = std::chrono::duration<double>(WallClock::now() - t0).count();
  EXPECT_EQ(o.status(), orchestrator::RunStatus::kAborted);
  EXPECT_EQ(o.culprit(), "mute");
  EXPECT_NE(o.abort_reason().find("'mute'"), std::string::npos) << o.abort_reason();
  EXPECT_NE(o.abort_reason().find("last window it finished: 2"), std::string::npos) << o.abort_reason();
  EXPECT_LT(waited_s, 0.3 + 1.0);  // within the hard timeout plus a generous scheduling margin
}

TEST(Protocol, AParticipantWaitingOnAnotherIsNotBlamed) {
  // "waiter" heartbeats while it waits for "mute"'s value; "mute" is silent.
  runtime::Bus bus(Memq());
  auto params = Params({"waiter", "mute"}, 10'000'000);
  params.hard_timeout = std::chrono::milliseconds(300);
  orchestrator::Orchestrator o(bus, params);
  runtime::ProtocolTiming timing;
  timing.heartbeat_every = std::chrono::milliseconds(50);
  testnode::TestNode waiter(bus, "waiter", "test-run", {"mute"}, 1, 0, timing);
  runtime::Participant mute(bus, "mute", "test", "test-run");
  Drive(bus, o, [&](auto now) {
    waiter.Poll(now);
    if (mute.window().index < 0) mute.Poll(now);  // joins, then falls silent in window 0
  });
  EXPECT_EQ(o.status(), orchestrator::RunStatus::kAborted);
  EXPECT_EQ(o.culprit(), "mute");
}

}  // namespace
}  // namespace shoal
