// world::Recent, the ring the re-request caches keep (a publisher's
// StreamCache, a controller's commands by window): the last `depth` values
// by stamp, found by stamp, in stamp order whatever order they came in.
#include <gtest/gtest.h>

#include <string>

#include "shoal/world/recent.hpp"

namespace shoal::world {
namespace {

TEST(Recent, KeepsTheLastDepthValuesByStamp) {
  Recent<std::string> r(3);
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.Find(0), nullptr);
  for (int t = 1; t <= 5; ++t) r.Put(t * 100, "v" + std::to_string(t));
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.newest_stamp(), 500);
  EXPECT_EQ(r.Find(200), nullptr);  // evicted: older than the last three
  ASSERT_NE(r.Find(300), nullptr);
  EXPECT_EQ(*r.Find(300), "v3");
  EXPECT_EQ(*r.Find(500), "v5");
  EXPECT_EQ(r.Find(450), nullptr);
}

TEST(Recent, ReplacesAStampAlreadyKept) {
  Recent<std::string> r(4);
  r.Put(10, "a");
  r.Put(20, "b");
  r.Put(10, "a2");
  EXPECT_EQ(r.size(), 2u);
  EXPECT_EQ(*r.Find(10), "a2");
  EXPECT_EQ(r.newest_stamp(), 20);
}

TEST(Recent, KeepsStampOrderWhenOneComesLate) {
  Recent<int> r(4);
  r.Put(10, 1);
  r.Put(30, 3);
  r.Put(20, 2);  // late, but newer than the oldest kept
  r.Put(40, 4);
  r.Put(50, 5);  // the ring is full: the oldest (10) goes, not the late one
  EXPECT_EQ(r.Find(10), nullptr);
  EXPECT_EQ(*r.Find(20), 2);
  EXPECT_EQ(*r.Find(30), 3);
  EXPECT_EQ(r.newest_stamp(), 50);
  r.Put(5, 0);  // older than everything kept in a full ring: dropped, as the oldest would be
  EXPECT_EQ(r.Find(5), nullptr);
  EXPECT_EQ(r.size(), 4u);
}

}  // namespace
}  // namespace shoal::world
