// shoal sweep --distributed (mode: distributed): each mission as `shoal
// run` without --embedded, one process per node over udpm (inside the
// namespace scripts/test creates), N missions at once on their own port
// blocks; results.csv equals the embedded sweep's but for the wall clock.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "../common/process.hpp"
#include "sweep_test_util.hpp"

namespace {
using shoal::testing::ReadFile;
using shoal::testing::RunCmd;
using shoal::testing::ShoalBin;
using shoal::testing::TempDir;
using shoal::testing::WithoutWallClock;
using shoal::testing::WriteFile;


TEST(SweepDistributed, SameResultsAsEmbedded) {
  TempDir d;
  const std::string c = d.path() + "/c.yaml";
  WriteFile(c, "name: dist\nscenario: " + std::string(SHOAL_SOURCE_DIR) + "/scenarios/hotbunk.yaml\nseeds: 2\n"
               "set: {duration_s: 40}\nparameters:\n  - {path: acoustics.excess_loss_db, values: [50.4, 70]}\n");
  const auto emb = RunCmd(ShoalBin() + " sweep " + c + " --out " + d.path() + "/e --jobs 2 --quiet");
  ASSERT_EQ(emb.exit_code, 0) << emb.output;
  const auto dist = RunCmd(ShoalBin() + " sweep " + c + " --out " + d.path() + "/d --jobs 2 --quiet --distributed");
  ASSERT_EQ(dist.exit_code, 0) << dist.output;
  EXPECT_NE(ReadFile(d.path() + "/d/runs/c0-s0/summary.json").find("\"mode\":\"distributed\""), std::string::npos);
  const std::string csv = ReadFile(d.path() + "/e/results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_EQ(WithoutWallClock(ReadFile(d.path() + "/d/results.csv")), WithoutWallClock(csv));
  EXPECT_EQ(ReadFile(d.path() + "/d/summary.json"), ReadFile(d.path() + "/e/summary.json"));
}

}  // namespace
