// codec/vehicle_state.hpp: every sensor field of vehicle_state_t survives the
// trip through world::SensorReadings bit for bit, and nothing else is touched.
#include "shoal/codec/vehicle_state.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace shoal::codec {
namespace {

template <class Msg>
std::vector<char> Encoded(const Msg& m) {
  std::vector<char> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

// A STATE whose every sensor field differs from its default and from every
// other field (a codec that swapped or forgot one reads back wrong).
shoal::vehicle_state_t DistinctSensors() {
  shoal::vehicle_state_t m{};
  double v = 0.5;
  auto next = [&v] { return v += 1.0 / 7.0; };
  m.utime = 123'456'789;
  m.depth_m = next();
  for (int i = 0; i < 3; ++i) {
    m.rpy_rad[i] = next();
    m.w_body_radps[i] = next();
    m.a_body_mps2[i] = next();
    m.dvl_v_body_mps[i] = next();
    m.current_ned_mps[i] = next();
  }
  m.dvl_bottom_lock = true;
  m.altitude_m = next();
  m.gps_valid = true;
  m.gps_lat_deg = next();
  m.gps_lon_deg = next();
  m.prop_omega_radps = next();
  m.rudder_rad = next();
  m.elevator_rad = next();
  m.mass_position_m = next();
  m.vbs_volume_m3 = next();
  m.drop_weight_released = true;
  m.battery_charge_ah = next();
  m.battery_voltage_v = next();
  m.temperature_degc = next();
  m.salinity_psu = next();
  m.chlorophyll_ugpl = next();
  m.seabed_depth_m = next();
  return m;
}

TEST(VehicleStateCodec, SensorsRoundTripBitForBit) {
  const shoal::vehicle_state_t m = DistinctSensors();
  world::SensorReadings r;
  SensorsFromWire(m, &r);
  EXPECT_EQ(r.utime, m.utime);
  EXPECT_EQ(r.rpy_rad[2], m.rpy_rad[2]);
  EXPECT_EQ(r.seabed_depth_m, m.seabed_depth_m);
  shoal::vehicle_state_t back{};
  SensorsToWire(r, &back);
  EXPECT_EQ(Encoded(back), Encoded(m));
}

TEST(VehicleStateCodec, OnlyTheSensorPartIsWritten) {
  shoal::vehicle_state_t m{};
  m.run_id = "r";
  m.vehicle = "tethys";
  m.seq = 4;
  m.window_us = 200'000;
  m.vbs_neutral_m3 = 5e-4;
  m.modem_address = 3;
  m.truth.depth_m = 12.0;
  world::SensorReadings r;
  r.depth_m = 11.5;
  SensorsToWire(r, &m);
  EXPECT_EQ(m.depth_m, 11.5);
  EXPECT_EQ(m.run_id, "r");
  EXPECT_EQ(m.vehicle, "tethys");
  EXPECT_EQ(m.seq, 4);
  EXPECT_EQ(m.window_us, 200'000);
  EXPECT_EQ(m.vbs_neutral_m3, 5e-4);
  EXPECT_EQ(m.modem_address, 3);
  EXPECT_EQ(m.truth.depth_m, 12.0);
}

}  // namespace
}  // namespace shoal::codec
