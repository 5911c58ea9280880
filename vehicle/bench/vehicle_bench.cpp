// Vehicle benchmarks (targets from the issue): wall time per 20 ms substep
// (actuators + hydro + ODE step + sensors) <= 10 us, and the open-loop RTF of
// one vehicle >= 2000 at 20 ms.
#include <benchmark/benchmark.h>

#include <chrono>

#include "shoal/vehicle/model_loader.hpp"
#include "shoal/vehicle/sensors.hpp"
#include "shoal/vehicle/vehicle_sim.hpp"
#include "shoal/world/seabed.hpp"

namespace {

using namespace shoal::vehicle;

VehicleParams Tethys() { return LoadVehicleModel(std::string(SHOAL_SOURCE_DIR) + "/vehicle/models/tethys.yaml"); }

ActuatorCommand Cruise(const VehicleParams& p) {
  ActuatorCommand c = NeutralCommand(p);
  c.prop_omega_radps = 10.0 * kPi;
  c.rudder_rad = 0.1;
  c.elevator_rad = 0.05;
  return c;
}

// One substep: Step (actuators, hydro, ODE) plus a sensor update (sensors due
// at their own rates; the DVL ray casts each second).
void BM_Substep20ms(benchmark::State& state) {
  const VehicleParams p = Tethys();
  InitialState init;
  init.p_ned_m.z() = 20.0;
  VehicleSim sim(p, init);
  const shoal::world::FlatSeabed seabed(60.0);
  sim.SetSeabed(&seabed);
  SensorSuite sensors(p, 7, "tethys", shoal::world::LocalFrame({36.8, -121.9, 0.0}));
  const ActuatorCommand cmd = Cruise(p);
  WaterSample water;
  water.current_ned_mps = {0.1, 0.05, 0.0};
  for (auto _ : state) {
    sim.Step(cmd, water, 0.02);
    const auto& r = sensors.Update(sim.utime(), sim.truth(), sim.actuators(), sim.battery(), water, &seabed);
    benchmark::DoNotOptimize(r.depth_m);
  }
  state.counters["substep_us"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Substep20ms);

// Open-loop run: 10 minutes of sim time at 20 ms, RTF = sim time / wall time.
void BM_OpenLoopRtf(benchmark::State& state) {
  const VehicleParams p = Tethys();
  const ActuatorCommand cmd = Cruise(p);
  double sim_s = 0.0;
  double wall_s = 0.0;
  for (auto _ : state) {
    InitialState init;
    init.p_ned_m.z() = 20.0;
    VehicleSim sim(p, init);
    WaterSample water;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 30000; ++i) sim.Step(cmd, water, 0.02);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_s += 600.0;
    benchmark::DoNotOptimize(sim.truth().p_ned_m);
  }
  state.counters["rtf"] = sim_s / wall_s;
}
BENCHMARK(BM_OpenLoopRtf)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
