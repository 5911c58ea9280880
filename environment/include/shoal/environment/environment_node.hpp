#pragma once
// The environment server node: loads the scenario's ocean data and answers
// cell requests and point-cloud requests over LCM (protocol.hpp).
//
// Time protocol: a Participant named "environment" (kind "environment").
// It finishes every window at once with next_needed = -1: it never needs a
// sync point, yet taking part means the orchestrator waits for its JOIN
// before the first grant (so it is up before any vehicle asks) and names it
// when it dies. Answers are pure look-ups of immutable data from the
// request's own (position, time), made in the handler: whatever the order
// or timing of requests, every vehicle gets the same cell for the same point.
//
// Errors: a scenario without world.ocean_data, a missing file or a wrong
// format throw EnvironmentError naming the file (the process exits 2). A
// request of another run is not answered; a one-line warning names that run
// id on stderr once.
#include <cstdint>
#include <set>
#include <string>

#include <shoal/env_pointcloud_request_t.hpp>
#include <shoal/env_request_t.hpp>

#include "shoal/environment/cli.hpp"
#include "shoal/environment/grid.hpp"
#include "shoal/runtime/participant.hpp"
#include "shoal/runtime/scenario.hpp"

namespace shoal::environment {

struct EnvironmentNodeStats {
  std::int64_t requests{0};      // cell requests of this run received (repeats included)
  std::int64_t cells_sent{0};    // answers published
  std::int64_t foreign_run{0};   // requests of another run (not answered)
  std::int64_t point_clouds{0};  // point clouds published
};

// Loads ocean data for serving: LoadOceanData, except that a binary file of
// at least `huge_page_min_bytes` (0 = never) is copied into transparent huge
// pages when the kernel offers them. Off by default: measured here on a
// 1 GB grid (environment/README.md, Performance) the copy cuts a random
// query only from ~408 to ~388 ns CPU (batched ~203 -> ~195 ns), far from
// 50 ns: the cost is DRAM latency (the 8-random-lines floor is ~140 ns),
// not TLB misses, and a served request costs ~1 us against a 10-50 us
// round trip. So the 0.3-0.4 s copy and 1 GB of private memory buy nothing.
inline constexpr std::uint64_t kHugePageMinBytes = 0;
Grid LoadServedData(const std::string& path, std::uint64_t huge_page_min_bytes = kHugePageMinBytes);
// True when /sys/kernel/mm/transparent_hugepage/enabled allows madvise.
bool TransparentHugePagesAvailable();

class EnvironmentNode {
 public:
  // Loads scenario.Resolve(scenario.world.ocean_data) (CSV, NetCDF or the
  // memory-mapped binary). Throws EnvironmentError naming the scenario or the file.
  EnvironmentNode(runtime::Bus& bus, const runtime::Scenario& scenario, std::string run_id,
                  runtime::ProtocolTiming timing = {});
  // Serves an already loaded grid (benchmarks, tools); `dataset` names it in answers.
  EnvironmentNode(runtime::Bus& bus, Grid grid, std::string dataset, std::string run_id,
                  runtime::ProtocolTiming timing = {});

  // Protocol timers (JOIN repetition, heartbeats). Call every loop turn.
  void Poll(runtime::WallClock::time_point now);
  runtime::Participant& participant() { return participant_; }
  bool ended() const { return participant_.ended(); }
  const Grid& grid() const { return grid_; }
  const std::string& dataset() const { return dataset_; }
  const EnvironmentNodeStats& stats() const { return stats_; }

 private:
  void Start();
  bool OurRun(const std::string& run_id, const std::string& sender);
  void HandleRequest(const shoal::env_request_t& r);
  void HandlePointCloudRequest(const shoal::env_pointcloud_request_t& r);

  runtime::Bus& bus_;
  Grid grid_;
  std::string dataset_;
  std::string run_id_;
  runtime::Participant participant_;
  std::uint64_t fingerprint_{0};  // DONE state hash: the dataset's shape (the server has no evolving state)
  std::set<std::string> warned_runs_;
  EnvironmentNodeStats stats_;
};

// `serve --scenario FILE --run-id ID [bus flags]`, for RunSubcommands next to
// CoreSubcommands(). Exit codes: 0 run ended, 2 bad arguments or data,
// 3 other failure, 4 no traffic for 30 s (the orchestrator is gone).
Subcommand ServeSubcommand();

}  // namespace shoal::environment
