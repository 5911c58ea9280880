#include "shoal/codec/vehicle_state.hpp"

namespace shoal::codec {

void SensorsToWire(const world::SensorReadings& r, shoal::vehicle_state_t* out) {
  shoal::vehicle_state_t& m = *out;
  m.utime = r.utime;
  m.depth_m = r.depth_m;
  for (int i = 0; i < 3; ++i) {
    m.rpy_rad[i] = r.rpy_rad[i];
    m.w_body_radps[i] = r.w_body_radps[i];
    m.a_body_mps2[i] = r.a_body_mps2[i];
    m.dvl_v_body_mps[i] = r.dvl_v_body_mps[i];
    m.current_ned_mps[i] = r.current_ned_mps[i];
  }
  m.dvl_bottom_lock = r.dvl_bottom_lock;
  m.altitude_m = r.altitude_m;
  m.gps_valid = r.gps_valid;
  m.gps_lat_deg = r.gps_lat_deg;
  m.gps_lon_deg = r.gps_lon_deg;
  m.prop_omega_radps = r.prop_omega_radps;
  m.rudder_rad = r.rudder_rad;
  m.elevator_rad = r.elevator_rad;
  m.mass_position_m = r.mass_position_m;
  m.vbs_volume_m3 = r.vbs_volume_m3;
  m.drop_weight_released = r.drop_weight_released;
  m.battery_charge_ah = r.battery_charge_ah;
  m.battery_voltage_v = r.battery_voltage_v;
  m.temperature_degc = r.temperature_degc;
  m.salinity_psu = r.salinity_psu;
  m.chlorophyll_ugpl = r.chlorophyll_ugpl;
  m.seabed_depth_m = r.seabed_depth_m;
}

void SensorsFromWire(const shoal::vehicle_state_t& m, world::SensorReadings* out) {
  world::SensorReadings& r = *out;
  r.utime = m.utime;
  r.depth_m = m.depth_m;
  for (int i = 0; i < 3; ++i) {
    r.rpy_rad[i] = m.rpy_rad[i];
    r.w_body_radps[i] = m.w_body_radps[i];
    r.a_body_mps2[i] = m.a_body_mps2[i];
    r.dvl_v_body_mps[i] = m.dvl_v_body_mps[i];
    r.current_ned_mps[i] = m.current_ned_mps[i];
  }
  r.dvl_bottom_lock = m.dvl_bottom_lock;
  r.altitude_m = m.altitude_m;
  r.gps_valid = m.gps_valid;
  r.gps_lat_deg = m.gps_lat_deg;
  r.gps_lon_deg = m.gps_lon_deg;
  r.prop_omega_radps = m.prop_omega_radps;
  r.rudder_rad = m.rudder_rad;
  r.elevator_rad = m.elevator_rad;
  r.mass_position_m = m.mass_position_m;
  r.vbs_volume_m3 = m.vbs_volume_m3;
  r.drop_weight_released = m.drop_weight_released;
  r.battery_charge_ah = m.battery_charge_ah;
  r.battery_voltage_v = m.battery_voltage_v;
  r.temperature_degc = m.temperature_degc;
  r.salinity_psu = m.salinity_psu;
  r.chlorophyll_ugpl = m.chlorophyll_ugpl;
  r.seabed_depth_m = m.seabed_depth_m;
}

}  // namespace shoal::codec
