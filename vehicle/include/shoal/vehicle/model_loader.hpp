#pragma once
// Loads and validates a vehicle model YAML (vehicle/models/*.yaml) into
// VehicleParams. Every key is required; unknown keys, wrong types, values out
// of range and physically inconsistent models (not neutrally buoyant within
// rigid_body.neutral_buoyancy_tolerance, CB not above CG, neutral VBS volume
// outside its range, non-physical hull inertia once the moving masses are
// taken out) throw ModelError whose message names file, line, key and reason:
//   "tethys.yaml:12: rigid_body.mass_kg: must be in (0, 100000], got -1"
#include <stdexcept>
#include <string>

#include "shoal/vehicle/params.hpp"

namespace shoal::vehicle {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

VehicleParams LoadVehicleModel(const std::string& path);
// Same, from YAML text; `source_name` stands in for the file in messages.
VehicleParams ParseVehicleModel(const std::string& yaml_text, const std::string& source_name);
// The physical-consistency checks alone (also run by the two loaders), for
// params built in code. Throws ModelError naming `source_name`.
void ValidateVehicleParams(const VehicleParams& p, const std::string& source_name);

}  // namespace shoal::vehicle
