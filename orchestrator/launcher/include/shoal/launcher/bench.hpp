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
  int hosts{1};       // netns "hosts" the participants were spread over
  long long windows{0};
  double windows_per_s{0};
  double us_per_window{0};
  double launcher_cpu_us_per_window{0};  // CPU time of the benchmarking process (orchestrator; all nodes if embedded)
  double resends_per_window{0};          // grant retransmissions (all participants) per window
};

// A private LAN for benchmarks (root only): `hosts` network namespaces, each
// with a veth into one bridge, multicast routed onto it. Deleted on destruction.
class VethLan {
 public:
  explicit VethLan(int hosts);
  ~VethLan();
  VethLan(const VethLan&) = delete;
  VethLan& operator=(const VethLan&) = delete;
  std::string Host(int i) const;  // the namespace name of host i
  void Enter(int i) const;        // move the calling thread into host i's namespace

 private:
  std::string prefix_;
  std::vector<std::string> made_;
};

// lan: when set, participant i runs on lan->Host(i % hosts) and the caller
// must already be inside host 0 (VethLan::Enter).
SyncBenchRow BenchSync(bool embedded, int participants, long long windows, const runtime::BusConfig& bus,
                       const std::string& bin_dir, const VethLan* lan = nullptr, int hosts = 1);

// The bench's fleet: N circling yo-yo vehicles 200 m apart with modems
// (scenario YAML; source_dir holds vehicle/models/).
std::string FleetScenario(int n, double duration_s, const std::string& source_dir);

int BenchMain(int argc, char** argv, const std::string& bin_dir);

}  // namespace shoal::launcher
