#include "shoal/vehicle/water_factory.hpp"

namespace shoal::vehicle {

std::unique_ptr<WaterField> MakeWaterField(runtime::Bus&, const runtime::Scenario& s, const VehicleSpec&,
                                           const std::string&, const runtime::ProtocolTiming&) {
  const auto& c = s.world.current_ned_mps;
  return std::make_unique<UniformWater>(Eigen::Vector3d(c[0], c[1], c[2]));
}

}  // namespace shoal::vehicle
