#pragma once
// Shared helpers for the vehicle tests.
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "shoal/vehicle/model_loader.hpp"
#include "shoal/vehicle/vehicle_sim.hpp"

namespace shoal::vehicle::vtest {

inline std::string TethysPath() { return std::string(SHOAL_SOURCE_DIR) + "/vehicle/models/tethys.yaml"; }

inline const VehicleParams& Tethys() {
  static const VehicleParams p = LoadVehicleModel(TethysPath());
  return p;
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline WaterSample Still(const VehicleParams& p) {
  WaterSample w;
  w.density_kgpm3 = p.fluid_density_kgpm3;
  return w;
}

// Runs `duration_s` in steps of dt_s, calling `each` (if set) after each step.
inline void RunFor(VehicleSim* sim, const ActuatorCommand& cmd, const WaterSample& water, double duration_s, double dt_s,
                const std::function<void(const TruthState&)>& each = {}) {
  const auto n = static_cast<long>(std::llround(duration_s / dt_s));
  for (long i = 0; i < n; ++i) {
    sim->Step(cmd, water, dt_s);
    if (each) each(sim->truth());
  }
}

}  // namespace shoal::vehicle::vtest
