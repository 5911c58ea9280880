#pragma once
// A campaign's results from its runs' summaries (docs/SWEEP.md):
// results.csv (one row per run), summary.json (per cell the success rate
// with its Wilson 95 % interval and each metric's quantiles), and the
// figures. Only the wall-clock columns of results.csv (wall_s, rtf, the
// last two) depend on the machine; everything else is a function of the
// campaign, the seeds and the binary, so shards collected together give
// the same bytes as one process.
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "shoal/sweep/campaign.hpp"

namespace shoal::sweep {

// A run is complete when its DIR/runs/NAME/result.json exists (written
// atomically after summary.json) and names this campaign.
struct RunStatus {
  int exit_code{0};        // of the mission: 0 passed, 1 an assertion failed, 4 aborted
  std::string status;      // summary.json's status (complete / aborted)
  double wall_s{0};        // the run's wall time, start to result (s)
};
std::string ResultJson(const Plan& p, int index, const RunStatus& r);
// The result.json of a run directory: false when missing or unreadable
// (the run is to be redone); sets *other_id when it names another campaign.
bool ReadResult(const std::string& run_dir, const Plan& p, RunStatus* r, std::string* other_id);

struct RunRecord {
  int index{0};
  std::string name;
  int cell{0};
  std::uint64_t seed{0};
  RunStatus result;
  bool success{false};
  std::vector<std::string> assertions;  // "pass" / "fail" / "" (not in the summary), per Plan::assertions
  std::vector<std::string> metrics;     // as written in summary.json; "" = none
  std::string rtf;
};
// Reads run_dir/summary.json; throws runtime::ConfigError naming the file.
RunRecord ReadRunRecord(const Plan& p, int index, const std::string& run_dir, const RunStatus& r);

std::string ResultsCsv(const Plan& p, const std::vector<RunRecord>& runs);
std::string CampaignSummaryJson(const Plan& p, const std::vector<RunRecord>& runs);

// Merges the runs under each DIR/runs/ (every DIR's campaign.json naming
// the same campaign) into OUT/results.csv, OUT/summary.json and
// OUT/figures/. Returns the exit code: 0, 2 bad input (messages to `err`
// name the file), 4 runs missing (written anyway, "complete": false).
int Collect(const std::vector<std::string>& dirs, const std::string& out, std::ostream& err, bool quiet = false);

// Writes text to path through a temporary and a rename: a reader (or a
// resumed sweep) sees the old file or the new one, never half of one.
void WriteFileAtomic(const std::string& path, const std::string& text);

}  // namespace shoal::sweep
