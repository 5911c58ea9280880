// Worst physics-step time during tile changes in a vehicle run: a Tethys
// VehicleSim at full thrust (~2 m/s) over a row of 1000 m / 1 m tiles (the
// Portuguese Ledge layout, 4 MB each), 20 ms substeps, Ensure() before every
// substep as the vehicle node does, for a 20 km transit (27 tile loads and
// releases, 27 owner switches at seams).
//
// "During tile changes": every substep of the window (10 substeps, 200 ms)
// that follows a Prefetch that changed the resident set, every substep whose
// Ensure() loaded, adopted or released a tile, and the 10 substeps after the
// vehicle's owner tile switched at a seam (its queries move to a tile whose
// bytes no substep has touched yet).
//
// Method. The transit is deterministic, so substep k does the same work in
// every repeat. It runs kRepeats times; a substep's INTRINSIC time is its
// minimum over the repeats, which keeps every systematic cost of a tile
// change (a load in the step, a cache refill after it, cold tile bytes) and
// drops what the host does at random (a timer tick, the hypervisor
// descheduling the vCPU: 20-600 us here, on any step). Figures:
//   median_step_us            median intrinsic substep (Ensure + Step)
//   worst_change_step_us      worst intrinsic substep during tile changes
//   worst_change_over_median  their ratio (target: <= 2)
//   raw_worst_change_step_us  worst single measurement during tile changes
//   raw_worst_far_step_us     worst single measurement far from any change
//                             (the host's jitter, for comparison)
//   worst_prefetch_us         the once-per-window Prefetch (between windows)
//   peak_resident_MB          tile memory (bound: 4 tiles = 16 MB)
//   sync_loads, waits         substeps that read a tile or waited for one (stalls)
// Modes:
//   Arg 0: no prefetch, tiles read inside Ensure (what a late tile costs).
//   Arg 1: Prefetch every 200 ms window, tiles read on the loader thread with
//          O_DIRECT (the vehicle node's setting).
//   Arg 2: Prefetch every 200 ms window, read in the caller between windows.
// (Links the vehicle library: a figure of the whole step, not a world/ dependency.)
#include <benchmark/benchmark.h>

#include "tile_row.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "shoal/vehicle/model_loader.hpp"
#include "shoal/vehicle/vehicle_sim.hpp"
#include "shoal/world/tiled_seabed.hpp"

namespace shoal::world {
namespace {

const Geodetic kOrigin{36.80, -121.90, 0.0};
constexpr int kRepeats = 5;
constexpr int kWindowSubsteps = 10;
constexpr double kDt_s = 0.02;

// The Portuguese Ledge layout: 1000 m tiles at 1 m, 250 m overlap, a gentle slope east.
std::string WriteTileRow(int count) {
  return bench::WriteTileRow("seabed_steps", kOrigin, 1000.0, 1.0, 250.0, count,
                             [](int, std::int64_t east_node) { return 60.0 + 0.002 * static_cast<double>(east_node); });
}

std::uint64_t Changes(const TileCacheStats& s) { return s.sync_loads + s.background_loads + s.evictions; }

struct Transit {
  std::vector<double> us;     // per substep
  std::vector<char> change;   // per substep: during a tile change
  double worst_prefetch_us{0.0};
  std::size_t peak_resident_bytes{0};
  double east_km{0.0};
  TileCacheStats stats;  // after the run (the start's load excluded)
};

Transit RunTransit(int mode, const std::string& dir, const vehicle::VehicleParams& params) {
  auto src = std::make_shared<FileTileSource>(dir);
  TileCacheParams cp;
  cp.background_loading = mode == 1;
  cp.max_resident_bytes = 4 * (96 + 1001u * 1001u * 4u);
  TiledSeabed seabed(src->ReadIndex(), src, kOrigin, cp);
  vehicle::InitialState init;
  init.p_ned_m = {500.0, 150.0, 20.0};
  init.rpy_rad = {0.0, 0.0, M_PI / 2};
  vehicle::VehicleSim sim(params, init);
  sim.SetSeabed(&seabed);
  vehicle::ActuatorCommand cmd;
  cmd.prop_omega_radps = params.propeller.max_omega_radps;
  const int n_steps = static_cast<int>(9800.0 / kDt_s);  // ~20 km
  Transit out;
  out.us.reserve(static_cast<std::size_t>(n_steps));
  out.change.reserve(static_cast<std::size_t>(n_steps));
  int change_until = -1;
  const TileCache::Level& finest = seabed.cache().levels().front();
  // The tiles under the start are loaded before the run (the node does it in its constructor).
  seabed.Ensure(init.p_ned_m.x(), init.p_ned_m.y(), 50.0);
  const TileCacheStats at_start = seabed.cache().stats();
  const TileCache::Level::Slot* owner = finest.Owner(init.p_ned_m.x(), init.p_ned_m.y());
  for (int k = 0; k < n_steps; ++k) {
    const auto t = sim.truth();
    // The node prefetches once per window, at the window start, outside any
    // physics substep: timed on its own.
    if (mode != 0 && k % kWindowSubsteps == 0) {
      const Eigen::Vector3d v = t.r_ned_from_body * t.v_body_mps;
      const auto before = Changes(seabed.cache().stats());
      const auto p0 = std::chrono::steady_clock::now();
      seabed.Prefetch(t.p_ned_m.x(), t.p_ned_m.y(), v.x(), v.y(), 120.0, 300.0);
      out.worst_prefetch_us = std::max(
          out.worst_prefetch_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - p0).count());
      if (Changes(seabed.cache().stats()) != before) change_until = k + kWindowSubsteps;
    }
    const TileCache::Level::Slot* now_owner = finest.Owner(t.p_ned_m.x(), t.p_ned_m.y());
    if (now_owner != owner) {
      owner = now_owner;
      change_until = k + kWindowSubsteps;
    }
    const auto before = Changes(seabed.cache().stats());
    const auto t0 = std::chrono::steady_clock::now();
    seabed.Ensure(t.p_ned_m.x(), t.p_ned_m.y(), 50.0);
    sim.Step(cmd, vehicle::WaterSample{}, kDt_s);
    const auto t1 = std::chrono::steady_clock::now();
    if (Changes(seabed.cache().stats()) != before) change_until = std::max(change_until, k + kWindowSubsteps);
    out.us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    out.change.push_back(k < change_until ? 1 : 0);
  }
  out.stats = seabed.cache().stats();
  out.stats.sync_loads -= at_start.sync_loads;
  out.peak_resident_bytes = out.stats.peak_resident_bytes;
  out.east_km = sim.truth().p_ned_m.y() / 1e3;
  return out;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void BM_VehicleStepsDuringTileChanges(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  const std::string dir = WriteTileRow(29);  // 22 km of tiles
  const vehicle::VehicleParams params = vehicle::LoadVehicleModel(SHOAL_SOURCE_DIR "/vehicle/models/tethys.yaml");
  std::vector<Transit> runs;
  for (auto _ : state) {
    runs.clear();
    for (int r = 0; r < kRepeats; ++r) runs.push_back(RunTransit(mode, dir, params));
  }
  const std::size_t n = runs.front().us.size();
  std::vector<double> intrinsic(n, 1e300);
  std::vector<char> change(n, 0);
  double raw_change = 0.0, raw_far = 0.0, worst_prefetch = 0.0;
  std::size_t peak = 0;
  std::uint64_t sync_loads = 0, waits = 0, ahead = 0;
  for (const Transit& t : runs) {
    for (std::size_t k = 0; k < n; ++k) {
      intrinsic[k] = std::min(intrinsic[k], t.us[k]);
      change[k] = static_cast<char>(change[k] | t.change[k]);
    }
    worst_prefetch = std::max(worst_prefetch, t.worst_prefetch_us);
    peak = std::max(peak, t.peak_resident_bytes);
    sync_loads += t.stats.sync_loads;
    waits += t.stats.waits_on_inflight;
    ahead += t.stats.background_loads;
  }
  for (const Transit& t : runs) {
    for (std::size_t k = 0; k < n; ++k) (change[k] ? raw_change : raw_far) = std::max(change[k] ? raw_change : raw_far, t.us[k]);
  }
  double worst_change = 0.0;
  std::size_t change_steps = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!change[k]) continue;
    ++change_steps;
    worst_change = std::max(worst_change, intrinsic[k]);
  }
  const double median = Median(intrinsic);
  state.counters["steps"] = static_cast<double>(n);
  state.counters["repeats"] = kRepeats;
  state.counters["tile_change_steps"] = static_cast<double>(change_steps);
  state.counters["median_step_us"] = median;
  state.counters["worst_change_step_us"] = worst_change;
  state.counters["worst_change_over_median"] = worst_change / median;
  state.counters["raw_worst_change_step_us"] = raw_change;
  state.counters["raw_worst_far_step_us"] = raw_far;
  state.counters["worst_prefetch_us"] = worst_prefetch;
  state.counters["peak_resident_MB"] = static_cast<double>(peak) / 1e6;
  // Stalls: a substep that read a tile itself (sync_loads) or waited for a
  // read under way (waits); loads_ahead came through Prefetch. Sums over the repeats.
  state.counters["sync_loads"] = static_cast<double>(sync_loads);
  state.counters["waits"] = static_cast<double>(waits);
  state.counters["loads_ahead"] = static_cast<double>(ahead);
  state.counters["east_km"] = runs.front().east_km;
}
BENCHMARK(BM_VehicleStepsDuringTileChanges)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace shoal::world

BENCHMARK_MAIN();
