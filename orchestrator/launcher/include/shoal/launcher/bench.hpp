#pragma once
#include <string>
#include <vector>

#include "shoal/runtime/bus.hpp"

namespace shoal::launcher {

// `shoal bench sync`: pure synchronization overhead. N participants that do
// no work; the orchestrator grants, collects every DONE, grants the next.
struct SyncBenchRow {
  std::string mode;   // embedded / distributed
  int participants{0};
  long long windows{0};
  double windows_per_s{0};
  double us_per_window{0};
  double launcher_cpu_us_per_window{0};  // CPU time of the benchmarking process (orchestrator; all nodes if embedded)
  double resends_per_window{0};          // grant retransmissions (all participants) per window
};

SyncBenchRow BenchSync(bool embedded, int participants, long long windows, const runtime::BusConfig& bus,
                       const std::string& bin_dir);

// The bench's fleet: N circling yo-yo vehicles 200 m apart with modems
// (scenario YAML; source_dir holds vehicle/models/).
std::string FleetScenario(int n, double duration_s, const std::string& source_dir);

int BenchMain(int argc, char** argv, const std::string& bin_dir);

}  // namespace shoal::launcher
