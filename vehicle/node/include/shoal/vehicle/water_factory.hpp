#pragma once
// Picks the water a vehicle moves through: the environment server's data
// when the scenario names ocean data (world.ocean_data non-empty: an
// environment::EnvClient asking the "environment" participant over
// ENV.REQUEST / <vehicle>.ENV, so the run must include an EnvironmentNode),
// else the scenario's uniform current (world.current_ned_mps).
#include <memory>

#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/participant.hpp"
#include "shoal/runtime/scenario.hpp"
#include "shoal/vehicle/vehicle_spec.hpp"
#include "shoal/vehicle/water.hpp"

namespace shoal::vehicle {

std::unique_ptr<WaterField> MakeWaterField(runtime::Bus& bus, const runtime::Scenario& s, const VehicleSpec& v,
                                           const std::string& run_id, const runtime::ProtocolTiming& timing);

// An acoustics node takes part when the scenario has an `acoustics:` section.
inline bool ScenarioHasAcoustics(const runtime::Scenario& s) { return s.root.Has("acoustics"); }

}  // namespace shoal::vehicle
