#pragma once
// `shoal sweep`: runs a campaign's missions (docs/SWEEP.md). Each mission
// runs in a forked child of this process (`shoal run`'s own Run(), embedded
// by default, distributed on request), N at a time; its directory is
// OUT/runs/<run>/ (summary.json, scenario.yaml, shoal-run.log, log.lcm with
// keep_logs) and it is complete once result.json is there (written
// atomically after the mission's summary). A restart skips complete runs
// and redoes a directory without result.json (a run interrupted mid-way).
#include <string>
#include <vector>

#include "shoal/sweep/campaign.hpp"

namespace shoal::sweep {

struct ExecOptions {
  int jobs{1};
  bool distributed{false};
  bool keep_logs{false};
  bool progress{true};   // the progress line (on a terminal: one line redrawn)
  std::string bin_dir;   // the node executables (distributed runs)
};

struct ExecResult {
  int done{0};            // runs completed now
  int skipped{0};         // already complete
  int errors{0};          // runs that could not run (exit 2/3, a crash): left to redo
  int signal{0};          // SIGINT/SIGTERM/SIGHUP that stopped the sweep, or 0
  double wall_s{0};
};

// Runs the runs `indices` of the campaign into out_dir/runs/.
ExecResult Execute(const Campaign& c, const std::vector<int>& indices, const std::string& out_dir, const ExecOptions& o);

int SweepMain(int argc, char** argv, const std::string& bin_dir);
// `shoal bench sweep`: missions per second on 1 and on N cores, and the
// per-mission overhead against the mission's own run time.
int SweepBenchMain(int argc, char** argv, const std::string& bin_dir, const std::string& scenario_dir);

}  // namespace shoal::sweep
