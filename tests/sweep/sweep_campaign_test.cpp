// shoal sweep end to end: a tiny real campaign (six short embedded
// hot-bunking missions) through the `shoal` binary; a restart skips what
// is complete and redoes a run cut off mid-way; four shards through
// `xargs -P 2` collect into the same bytes as one process; SIGINT keeps
// what is complete; bad input exits 2 naming the key.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <sstream>

#include "../common/process.hpp"
#include "sweep_test_util.hpp"

namespace {
namespace fs = std::filesystem;
using shoal::testing::ReadFile;
using shoal::testing::RunCmd;
using shoal::testing::ShoalBin;
using shoal::testing::TempDir;
using shoal::testing::WithoutWallClock;
using shoal::testing::WriteFile;

const std::string kHotbunk = std::string(SHOAL_SOURCE_DIR) + "/scenarios/hotbunk.yaml";

// 3 ping periods x 2 seeds, 60 s missions (the RV is still in midcourse:
// the handshake assertions fail, which the success rate has to show).
std::string TinyCampaign(const std::string& dir, int duration_s = 60) {
  const std::string f = dir + "/tiny.yaml";
  WriteFile(f, "name: tiny\nscenario: " + kHotbunk + "\nseeds: 2\nset: {duration_s: " + std::to_string(duration_s) +
                   "}\nparameters:\n  - {path: 'vehicles[rv].controller.dat_ping_period_s', name: ping_s, values: [2, 5, 10]}\n"
                   "metrics:\n  - {name: rv_depth_m, summary: vehicles.rv.depth_m}\n"
                   "  - {name: first_dat_fix_s, event: {vehicle: rv, match: DAT}}\n");
  return f;
}

std::string Sweep(const std::string& args) { return ShoalBin() + " sweep " + args; }

long Lines(const std::string& s) { return static_cast<long>(std::count(s.begin(), s.end(), '\n')); }

std::int64_t MTimeNs(const std::string& p) {
  struct stat st{};
  if (::stat(p.c_str(), &st) != 0) return -1;
  return static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
}

TEST(Sweep, RunsResumesAndShardsCollectToTheSameBytes) {
  TempDir d;
  const std::string c = TinyCampaign(d.path());
  const std::string out = d.path() + "/one";
  const auto r = RunCmd(Sweep(c + " --out " + out + " --jobs 2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = ReadFile(out + "/results.csv");
  ASSERT_EQ(Lines(csv), 7) << csv;  // header + 6 runs
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "run,cell,seed,ping_s,status,exit_code,success,success radius 20 m reached,handshake completed (ACK at the RV),"
            "SV acknowledged,RV sampling (Done),SV at the surface,sim_s,closest_sv_rv_m,sv_energy_wh,rv_energy_wh,"
            "acoustic_lost_range,acoustic_lost_noise,acoustic_lost_collision,acoustic_lost_half_duplex,"
            "acoustic_lost_modem_off,acoustic_lost_fault,acoustic_dat_timeouts,rv_depth_m,first_dat_fix_s,wall_s,rtf");
  // 60 s of a 800 s mission: no handshake, every run fails, all six complete.
  EXPECT_NE(csv.find("\nc0-s0,0,1,2,complete,1,0,fail,fail,fail,fail,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nc2-s1,2,2,10,complete,1,0,"), std::string::npos) << csv;
  const std::string summary = ReadFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"runs_total\":6,\"runs_done\":6,\"complete\":true"), std::string::npos) << summary;
  // 0 of 6: Wilson 95 % [0, 0.390] (z^2 / (n + z^2) = 3.8415 / 9.8415).
  EXPECT_NE(summary.find("\"overall\":{\"runs\":6,\"successes\":0,\"success_rate\":0,\"wilson95\":[0,0.390"),
            std::string::npos)
      << summary;
  for (const char* f : {"/figures/success_vs_ping_s.png", "/figures/metrics.png"}) {
    const std::string png = ReadFile(out + f);
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG") << f;
  }
  // Each run keeps its summary and its own scenario (the cell's value, the seed); no log by default.
  const std::string scen = ReadFile(out + "/runs/c1-s1/scenario.yaml");
  EXPECT_NE(scen.find("dat_ping_period_s: 5"), std::string::npos) << scen;
  EXPECT_NE(scen.find("seed: 2"), std::string::npos) << scen;
  EXPECT_TRUE(fs::exists(out + "/runs/c1-s1/summary.json"));
  EXPECT_FALSE(fs::exists(out + "/runs/c1-s1/log.lcm"));
  // The same mission by `shoal run`: the same deterministic summary fields (closest approach).
  const std::string one_summary = ReadFile(out + "/runs/c1-s1/summary.json");
  EXPECT_NE(one_summary.find("\"closest_approach\":{\"sv-rv\":{\"range_m\":"), std::string::npos);

  // Resume: nothing to do, nothing rewritten.
  const auto t_done = MTimeNs(out + "/runs/c0-s0/result.json");
  const auto again = RunCmd(Sweep(c + " --out " + out + " --jobs 2"));
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("6/6 runs (6 from before)"), std::string::npos) << again.output;
  EXPECT_EQ(MTimeNs(out + "/runs/c0-s0/result.json"), t_done);
  EXPECT_EQ(ReadFile(out + "/summary.json"), summary);
  // A run cut off mid-way (its directory without result.json) is redone, and only it.
  fs::remove(out + "/runs/c2-s0/result.json");
  WriteFile(out + "/runs/c2-s0/half-written", "x");
  const auto redo = RunCmd(Sweep(c + " --out " + out + " --jobs 2"));
  ASSERT_EQ(redo.exit_code, 0) << redo.output;
  EXPECT_NE(redo.output.find("6/6 runs (5 from before)"), std::string::npos) << redo.output;
  EXPECT_FALSE(fs::exists(out + "/runs/c2-s0/half-written"));
  EXPECT_TRUE(fs::exists(out + "/runs/c2-s0/result.json"));
  EXPECT_EQ(MTimeNs(out + "/runs/c0-s0/result.json"), t_done);
  EXPECT_EQ(WithoutWallClock(ReadFile(out + "/results.csv")), WithoutWallClock(csv));

  // Four shards through an array-job engine (xargs -P 2), then collect.
  const auto shards = RunCmd("printf '0\\n1\\n2\\n3\\n' | xargs -P 2 -I{} " + Sweep(c + " --shard {}/4 --jobs 1 --quiet --out " +
                                                                                  d.path() + "/shard{}"));
  ASSERT_EQ(shards.exit_code, 0) << shards.output;
  EXPECT_FALSE(fs::exists(d.path() + "/shard0/results.csv"));  // a shard only runs
  const std::string merged = d.path() + "/merged";
  const auto col = RunCmd(Sweep("collect " + d.path() + "/shard0 " + d.path() + "/shard1 " + d.path() + "/shard2 " +
                                d.path() + "/shard3 --out " + merged));
  ASSERT_EQ(col.exit_code, 0) << col.output;
  EXPECT_EQ(WithoutWallClock(ReadFile(merged + "/results.csv")), WithoutWallClock(csv));
  EXPECT_EQ(ReadFile(merged + "/summary.json"), summary);
  // Three of four shards: written, but incomplete (exit 4, "complete": false).
  const auto part = RunCmd(Sweep("collect " + d.path() + "/shard0 " + d.path() + "/shard1 " + d.path() + "/shard2 --out " +
                                 d.path() + "/part"));
  EXPECT_EQ(part.exit_code, 4) << part.output;
  EXPECT_NE(part.output.find("1 of 6 runs have no result yet (the first: c1-s1)"), std::string::npos) << part.output;
  EXPECT_NE(ReadFile(d.path() + "/part/summary.json").find("\"complete\":false"), std::string::npos);

  // Shards of another campaign do not merge.
  fs::create_directories(d.path() + "/other");
  std::string plan = ReadFile(d.path() + "/shard0/campaign.json");
  const auto at = plan.find("\"id\":\"") + 6;
  plan.replace(at, 16, "0123456789abcdef");
  WriteFile(d.path() + "/other/campaign.json", plan);
  const auto mixed = RunCmd(Sweep("collect " + d.path() + "/shard0 " + d.path() + "/other --out " + d.path() + "/mixed"));
  EXPECT_EQ(mixed.exit_code, 2) << mixed.output;
  EXPECT_NE(mixed.output.find(d.path() + "/other/campaign.json is campaign 'tiny' (id 0123456789abcdef)"),
            std::string::npos)
      << mixed.output;
  // An edited campaign into the same --out is refused rather than mixed.
  WriteFile(c, ReadFile(c) + "first_seed: 5\n");
  const auto edited = RunCmd(Sweep(c + " --out " + out));
  EXPECT_EQ(edited.exit_code, 2) << edited.output;
  EXPECT_NE(edited.output.find("the campaign or its scenario changed since"), std::string::npos) << edited.output;
}

TEST(Sweep, InterruptKeepsCompleteRunsAndResumes) {
  TempDir d;
  const std::string c = TinyCampaign(d.path(), 400);
  const std::string out = d.path() + "/out";
  // SIGINT to the sweep alone (as kill or a batch system sends it) once a run is complete.
  const auto r = RunCmd("(" + Sweep(c + " --out " + out + " --jobs 1 --quiet") + " & pid=$!; " +
                        "while [ ! -e " + out + "/runs/c0-s0/result.json ]; do sleep 0.02; done; kill -INT $pid; " +
                        "wait $pid; echo exit=$?)");
  ASSERT_NE(r.output.find("exit=130"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interrupted by SIGINT"), std::string::npos) << r.output;
  const std::string csv = ReadFile(out + "/results.csv");
  EXPECT_NE(csv.find("\nc0-s0,0,1,2,complete,"), std::string::npos) << csv;  // what is complete is kept
  EXPECT_LT(Lines(csv), 7);
  EXPECT_NE(ReadFile(out + "/summary.json").find("\"complete\":false"), std::string::npos);
  const auto resumed = RunCmd(Sweep(c + " --out " + out + " --jobs 2 --quiet"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_EQ(Lines(ReadFile(out + "/results.csv")), 7);
  EXPECT_NE(ReadFile(out + "/summary.json").find("\"complete\":true"), std::string::npos);
}

TEST(Sweep, BadInputExits2NamingTheKey) {
  TempDir d;
  auto run = [&](const std::string& body, const std::string& args = "") {
    const std::string f = d.path() + "/bad.yaml";
    WriteFile(f, "scenario: " + kHotbunk + "\n" + body);
    return RunCmd(Sweep(f + " --out " + d.path() + "/o " + args));
  };
  struct Case {
    std::string body, args, want;
  };
  for (const Case& k : {
           Case{"parameters:\n  - {path: 'vehicles[rv].controller.dat_ping_periodx', values: [1]}\n", "",
                "dat_ping_periodx: unknown key"},
           Case{"parameters:\n  - {path: 'vehicles[rv].controller.dat_ping_period_s', values: [fast]}\n", "",
                "bad.yaml:3: parameters[0].path"},
           Case{"parameters:\n  - {path: acoustics.excess_loss_db, values: []}\n", "", "values: is empty"},
           Case{"seeds: 0\n", "", "bad.yaml:2: seeds"},
           Case{"", "--shard 3/3", "--shard 3/3: the index must be in 0..2"},
           Case{"", "--jobs 0", "--jobs must be in 1..4096"},
       }) {
    const auto r = run(k.body, k.args);
    EXPECT_EQ(r.exit_code, 2) << k.body << k.args << "\n" << r.output;
    EXPECT_NE(r.output.find(k.want), std::string::npos) << k.want << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(d.path() + "/o/runs"));  // nothing ran
  const auto none = RunCmd(Sweep(d.path() + "/no-such.yaml"));
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.output.find("no-such.yaml: cannot open the file"), std::string::npos) << none.output;
  EXPECT_EQ(RunCmd(Sweep("--help")).exit_code, 0);
}

}  // namespace
