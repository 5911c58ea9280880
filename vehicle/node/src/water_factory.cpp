#include "shoal/vehicle/water_factory.hpp"

#include "shoal/environment/env_client.hpp"

namespace shoal::vehicle {
namespace {

// The environment server's water: an environment::EnvClient (cells held and
// interpolated locally, re-requested on loss) behind the WaterField seam.
// The client lives in the environment library, which cannot see WaterField
// (vehicle_node depends on it, not the other way), hence this thin adapter.
class ServedWater final : public WaterField {
 public:
  ServedWater(runtime::Bus& bus, const runtime::Scenario& s, const VehicleSpec& v, const std::string& run_id,
              const runtime::ProtocolTiming& timing)
      : client_(bus, v.name, run_id, world::LocalFrame({s.world.origin_lat_deg, s.world.origin_lon_deg, 0.0}),
                timing) {
    client_.OnReady([this] { Ready(); });
  }

  bool Sample(const Eigen::Vector3d& p_ned_m, std::int64_t utime, WaterSample* out) override {
    environment::LocalWater w;
    if (!client_.Sample(p_ned_m, utime, &w)) return false;
    out->current_ned_mps = w.current_ned_mps;
    out->density_kgpm3 = w.density_kgpm3;
    out->temperature_degc = w.temperature_degc;
    out->salinity_psu = w.salinity_psu;
    out->chlorophyll_ugpl = w.chlorophyll_ugpl;
    return true;
  }
  void Poll() override { client_.Poll(runtime::WallClock::now()); }

 private:
  environment::EnvClient client_;
};

}  // namespace

std::unique_ptr<WaterField> MakeWaterField(runtime::Bus& bus, const runtime::Scenario& s, const VehicleSpec& v,
                                           const std::string& run_id, const runtime::ProtocolTiming& timing) {
  if (!s.world.ocean_data.empty()) return std::make_unique<ServedWater>(bus, s, v, run_id, timing);
  const auto& c = s.world.current_ned_mps;
  return std::make_unique<UniformWater>(Eigen::Vector3d(c[0], c[1], c[2]));
}

}  // namespace shoal::vehicle
