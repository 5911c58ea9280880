// launcher/summary.hpp: the helpers other tools read summary.json with.
#include "shoal/launcher/summary.hpp"

#include <gtest/gtest.h>

#include "../common/error_of.hpp"
#include "shoal/runtime/json_value.hpp"

namespace shoal::launcher {
namespace {

using shoal::testing::ErrorOf;

const char* kSummary =
    R"({"run_id":"r-1","mode":"distributed","status":"complete","seed":7,"wall_s":1.5,"rtf":13.3,)"
    R"("sync":{"windows":100,"wall_s":1.4,"participants":{"alpha":{"state_digest":"00ab","grant_resends":3,)"
    R"("windows":100},"beta":{"state_digest":"11cd","done_repeats":1,"windows":100}}},)"
    R"("processes":[{"name":"alpha","exit_code":0}],"lcm":"udpm://239.255.76.67:7667-7796?ttl=0"})";

TEST(Summary, TheDeterministicSummaryDropsExactlyTheRunSpecificFields) {
  const std::string d = DeterministicSummary(kSummary);
  for (const char* gone : {"run_id", "mode", "\"wall_s\"", "rtf", "processes", "lcm", "grant_resends", "done_repeats"})
    EXPECT_EQ(d.find(gone), std::string::npos) << gone << " in " << d;
  for (const char* kept : {"\"status\":\"complete\"", "\"seed\":7", "\"state_digest\":\"00ab\"", "\"windows\":100"})
    EXPECT_NE(d.find(kept), std::string::npos) << kept << " not in " << d;
  // Two runs that differ only in how they were carried out compare equal.
  std::string other = kSummary;
  other.replace(other.find("r-1"), 3, "r-2");
  other.replace(other.find("\"grant_resends\":3"), 17, "\"grant_resends\":9");
  EXPECT_EQ(DeterministicSummary(other), d);
  // ... and not when a result differs.
  std::string changed = kSummary;
  changed.replace(changed.find("11cd"), 4, "11ce");
  EXPECT_NE(DeterministicSummary(changed), d);
  EXPECT_NE(ErrorOf<runtime::JsonParseError>([] { DeterministicSummary("{\"a\":"); }), shoal::testing::kNoError);
}

// A string field comes back unescaped: an abort reason with a line break or
// quotes printed as "\n" and "\"" before.
TEST(Summary, StringFieldsAreUnescaped) {
  const std::string report = R"({"status":"aborted","abort_reason":"rv: \"COMMAND\" late\nsee the log","n":1})";
  EXPECT_EQ(JsonStringField(report, "abort_reason"), "rv: \"COMMAND\" late\nsee the log");
  EXPECT_EQ(JsonStringField(report, "status"), "aborted");
  EXPECT_EQ(JsonStringField(report, "missing"), "");
}

TEST(Summary, FieldsAndDigestsAreReadInTheReportsOrder) {
  EXPECT_EQ(JsonStringField(kSummary, "status"), "complete");
  EXPECT_EQ(JsonStringField(kSummary, "absent"), "");
  EXPECT_DOUBLE_EQ(JsonNumberField(kSummary, "rtf", -1.0), 13.3);
  EXPECT_DOUBLE_EQ(JsonNumberField(kSummary, "absent", -1.0), -1.0);
  EXPECT_EQ(StateDigests(kSummary), (std::vector<std::string>{"\"00ab\"", "\"11cd\""}));  // the raw JSON values
  EXPECT_TRUE(StateDigests("{}").empty());
}

// The RTF leaves window 0 out: it also waits for every process to start (a
// controller started by hand waited 4 s here; the run itself took 0.25 s
// for its last 99.8 sim s). The start's wall time is not a result.
TEST(Summary, TheRtfLeavesOutTheWaitForProcessesToStart) {
  runtime::Scenario scenario;
  auto summary = [&](const std::string& sync) {
    SummaryInput in{scenario, "distributed", 7, "r-1", sync, "", 4.5, {}, "", "", 0, 0};
    return BuildSummary(in);
  };
  const Summary waited = summary(R"({"status":"incomplete","sim_s":100,"wall_s":4.25,)"
                                 R"("start_wall_s":4.0,"start_sim_s":0.2,"windows":500})");
  EXPECT_NEAR(waited.rtf, 99.8 / 0.25, 1e-9);
  EXPECT_NE(waited.json.find("\"run_wall_s\":4.25"), std::string::npos) << waited.json;
  // An orchestrator that never granted window 1 (or an older report): the whole run.
  EXPECT_NEAR(summary(R"({"status":"incomplete","sim_s":0.2,"wall_s":4.0,"windows":1})").rtf, 0.05, 1e-12);
  const Summary other = summary(R"({"status":"incomplete","sim_s":100,"wall_s":5.25,)"
                                R"("start_wall_s":5.0,"start_sim_s":0.2,"windows":500})");
  EXPECT_EQ(DeterministicSummary(other.json), DeterministicSummary(waited.json));
}

}  // namespace
}  // namespace shoal::launcher
