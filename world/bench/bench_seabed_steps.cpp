// Worst physics-step time during tile changes in a vehicle run: a Tethys
// VehicleSim at full thrust (~2 m/s) over a row of 1000 m / 1 m tiles (the
// Portuguese Ledge layout, 4 MB each), 20 ms substeps, Ensure() before every
// substep as the vehicle node does, for ~5.5 km (7 tile changes). Figures:
// median and worst substep (Ensure + Step), worst on a substep where the
// resident tile set changed (or in the window right after a Prefetch that
// changed it), and their ratio (target: <= 2); the once-per-
// window Prefetch (outside the substeps, as in the node) is timed apart.
//   Arg 0: no prefetch, tiles read inside Ensure (what a late tile costs).
//   Arg 1: Prefetch every 200 ms window on the loader thread (runs beside the physics).
//   Arg 2: Prefetch every 200 ms window, loading in the caller between windows
//          (the node's setting: no load ever overlaps or interrupts a substep).
// (Links the vehicle library: a figure of the whole step, not a world/ dependency.)
#include <benchmark/benchmark.h>

#include "tile_row.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "shoal/vehicle/model_loader.hpp"
#include "shoal/vehicle/vehicle_sim.hpp"
#include "shoal/world/tiled_seabed.hpp"

namespace shoal::world {
namespace {

const Geodetic kOrigin{36.80, -121.90, 0.0};

// The Portuguese Ledge layout: 1000 m tiles at 1 m, 250 m overlap, a gentle slope east.
std::string WriteTileRow(int count) {
  return bench::WriteTileRow("seabed_steps", kOrigin, 1000.0, 1.0, 250.0, count,
                             [](int, std::int64_t east_node) { return 60.0 + 0.002 * static_cast<double>(east_node); });
}

void BM_VehicleStepsDuringTileChanges(benchmark::State& state) {
  const bool prefetch = state.range(0) >= 1;
  const bool loader_thread = state.range(0) == 1;
  const std::string dir = WriteTileRow(8);
  const vehicle::VehicleParams params = vehicle::LoadVehicleModel(SHOAL_SOURCE_DIR "/vehicle/models/tethys.yaml");
  double median_us = 0, worst_us = 0, worst_change_us = 0, worst_prefetch_us = 0;
  int prefetch_changes = 0;
  std::size_t changes = 0, steps = 0;
  for (auto _ : state) {
    auto src = std::make_shared<FileTileSource>(dir);
    TileCacheParams cp;
    cp.background_loading = loader_thread;
    cp.max_resident_bytes = 4 * (96 + 1001u * 1001u * 4u);
    TiledSeabed seabed(src->ReadIndex(), src, kOrigin, cp);
    vehicle::InitialState init;
    init.p_ned_m = {500.0, 150.0, 20.0};
    init.rpy_rad = {0.0, 0.0, M_PI / 2};
    vehicle::VehicleSim sim(params, init);
    sim.SetSeabed(&seabed);
    vehicle::ActuatorCommand cmd;
    cmd.prop_omega_radps = params.propeller.max_omega_radps;
    std::vector<double> us;
    std::vector<bool> changed;
    int near_change_until = -1;
    const double dt = 0.02;
    const int n_steps = static_cast<int>(2800.0 / dt);  // ~5.5 km
    us.reserve(static_cast<std::size_t>(n_steps));
    // The tiles under the start are loaded before the run (the node does it in its constructor).
    seabed.Ensure(init.p_ned_m.x(), init.p_ned_m.y(), 50.0);
    for (int k = 0; k < n_steps; ++k) {
      const auto t = sim.truth();
      // The node prefetches once per window, at the window start, outside
      // any physics substep: timed on its own.
      if (prefetch && k % 10 == 0) {
        const Eigen::Vector3d v = t.r_ned_from_body * t.v_body_mps;
        const auto p0 = std::chrono::steady_clock::now();
        const auto pb = seabed.cache().stats();
        seabed.Prefetch(t.p_ned_m.x(), t.p_ned_m.y(), v.x(), v.y(), 120.0, 300.0);
        const auto pa = seabed.cache().stats();
        // The window that follows a tile change (its 10 substeps) counts as "during" it.
        if (pa.sync_loads + pa.background_loads + pa.evictions != pb.sync_loads + pb.background_loads + pb.evictions) {
          near_change_until = k + 10;
          ++prefetch_changes;
        }
        worst_prefetch_us = std::max(
            worst_prefetch_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - p0).count());
      }
      const auto before = seabed.cache().stats();
      const auto t0 = std::chrono::steady_clock::now();
      seabed.Ensure(t.p_ned_m.x(), t.p_ned_m.y(), 50.0);
      sim.Step(cmd, vehicle::WaterSample{}, dt);
      const auto t1 = std::chrono::steady_clock::now();
      const auto after = seabed.cache().stats();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      changed.push_back(after.sync_loads + after.background_loads + after.evictions !=
                        before.sync_loads + before.background_loads + before.evictions ||
                        k < near_change_until);
    }
    std::vector<double> sorted = us;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    median_us = sorted[sorted.size() / 2];
    worst_us = *std::max_element(us.begin(), us.end());
    worst_change_us = 0;
    changes = 0;
    for (std::size_t k = 0; k < us.size(); ++k) {
      if (changed[k]) {
        ++changes;
        worst_change_us = std::max(worst_change_us, us[k]);
      }
    }
    steps = us.size();
    state.counters["east_km"] = sim.truth().p_ned_m.y() / 1e3;
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["tile_change_steps"] = static_cast<double>(changes);
  state.counters["median_step_us"] = median_us;
  state.counters["worst_step_us"] = worst_us;
  state.counters["worst_change_step_us"] = worst_change_us;
  state.counters["worst_change_over_median"] = worst_change_us / median_us;
  state.counters["worst_prefetch_us"] = worst_prefetch_us;
  state.counters["prefetch_tile_changes"] = prefetch_changes;
}
BENCHMARK(BM_VehicleStepsDuringTileChanges)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace shoal::world

BENCHMARK_MAIN();
