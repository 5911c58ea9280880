// drop_next_frame (Channel::DropNextFrame): the next frame a modem sends is
// corrupted: nobody decodes it, but it still occupies the channel.
#include <gtest/gtest.h>

#include "harness.hpp"
#include "shoal/acoustics/channel.hpp"

namespace shoal::acoustics {
namespace {

using test::At;
using test::MakeFrame;
using test::Modem;
using test::QuietChannel;

// 1 at the origin, 2 at 300 m north, 3 at 300 m east: 1 and 3 are equidistant from 2.
Pose Place(std::int32_t a, double) { return a == 1 ? At(0, 0, 0) : a == 2 ? At(300, 0, 0) : At(300, 300, 0); }

TEST(DropNextFrame, OnlyTheNextFrameIsLostAtEveryReceiver) {
  Channel ch(QuietChannel(), {Modem(1), Modem(2), Modem(3)}, 5);
  std::vector<std::int64_t> ids;
  test::Run(ch, {1, 2, 3}, Place, 0, 4'000'000, 200'000, [&](std::int64_t t, const Deliveries& d, Channel& c) {
    if (t == 0) {
      c.DropNextFrame(t, 1);
      c.Send(t, MakeFrame(1, kBroadcastAddress, 1, 4));  // corrupted
    }
    if (t == 1'000'000) c.Send(t, MakeFrame(1, kBroadcastAddress, 2, 4));  // delivered
    for (const auto& [rx, r] : d)
      for (const auto& m : r.messages) ids.push_back(m.message_id);
  });
  EXPECT_EQ(ids, (std::vector<std::int64_t>{2, 2}));
  const Stats st = ch.stats();
  EXPECT_EQ(st.total.lost_fault, 2u);  // once per addressed receiver
  EXPECT_EQ(st.total.frames_sent, 2u);
  EXPECT_EQ(st.total.delivered, 2u);
}

TEST(DropNextFrame, TheCorruptedFrameStillInterferes) {
  // 1's corrupted frame and 3's frame reach 2 at the same level and time:
  // 3's frame is lost to the collision although 1's is never decoded.
  Channel ch(QuietChannel(), {Modem(1), Modem(2), Modem(3)}, 5);
  int delivered = 0;
  test::Run(ch, {1, 2, 3}, Place, 0, 2'000'000, 200'000, [&](std::int64_t t, const Deliveries& d, Channel& c) {
    if (t == 0) {
      c.DropNextFrame(t, 1);
      c.Send(t, MakeFrame(1, 2, 1, 4));
      c.Send(t, MakeFrame(3, 2, 2, 4));
    }
    for (const auto& [rx, r] : d) delivered += static_cast<int>(r.messages.size());
  });
  EXPECT_EQ(delivered, 0);
  const Stats st = ch.stats();
  EXPECT_EQ(st.per_modem.at(2).lost_fault, 1u);
  EXPECT_EQ(st.per_modem.at(2).lost_collision, 1u);
}

TEST(DropNextFrame, ARequestRejectedWhileTheModemIsOffDoesNotUseItUp) {
  Channel ch(QuietChannel(), {Modem(1), Modem(2)}, 5);
  std::vector<std::int64_t> ids;
  test::Run(ch, {1, 2}, Place, 0, 4'000'000, 200'000, [&](std::int64_t t, const Deliveries& d, Channel& c) {
    if (t == 0) {
      c.SetModemEnabled(t, 1, false);
      c.DropNextFrame(t, 1);
      c.Send(t, MakeFrame(1, 2, 1, 4));  // not sent: the modem is off
    }
    if (t == 400'000) c.SetModemEnabled(t, 1, true);
    if (t == 600'000) c.Send(t, MakeFrame(1, 2, 2, 4));    // corrupted
    if (t == 2'000'000) c.Send(t, MakeFrame(1, 2, 3, 4));  // delivered
    for (const auto& [rx, r] : d)
      for (const auto& m : r.messages) ids.push_back(m.message_id);
  });
  EXPECT_EQ(ids, (std::vector<std::int64_t>{3}));
  EXPECT_EQ(ch.stats().total.rejected_modem_off, 1u);
  EXPECT_EQ(ch.stats().total.lost_fault, 1u);
}

TEST(DropNextFrame, RejectsTimeGoingBackwards) {
  Channel ch(QuietChannel(), {Modem(1), Modem(2)}, 5);
  ch.DropNextFrame(1'000'000, 1);
  EXPECT_THROW(ch.DropNextFrame(500'000, 1), std::logic_error);
  EXPECT_THROW(ch.DropNextFrame(2'000'000, 9), std::invalid_argument);
}

}  // namespace
}  // namespace shoal::acoustics
