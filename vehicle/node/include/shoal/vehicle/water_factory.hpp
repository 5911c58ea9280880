#pragma once
// Picks the water a vehicle moves through: the environment server's data
// when the scenario names ocean data, else the scenario's uniform current.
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
