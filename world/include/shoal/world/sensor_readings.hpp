#pragma once
// What a vehicle's sensors report at one instant: field for field the sensor
// part of lcmtypes/vehicle_state_t.lcm (same names, units and frames; body
// FRD, world NED, roll-pitch-yaw ZYX). The vehicle's sensor suite produces it
// (vehicle/sensors.hpp), the controller core reads it (controller::Input), and
// codec/ (shoal/codec/vehicle_state.hpp) is the one place that copies it to
// and from the message. NaN = no reading (no data at this point).
#include <Eigen/Core>
#include <cstdint>
#include <limits>

namespace shoal::world {

struct SensorReadings {
  static constexpr double kNoReading = std::numeric_limits<double>::quiet_NaN();

  std::int64_t utime{0};                                  // sim time of the readings, us
  double depth_m{0.0};                                    // pressure depth, + down, m
  Eigen::Vector3d rpy_rad{Eigen::Vector3d::Zero()};       // AHRS roll, pitch, yaw (ZYX), rad
  Eigen::Vector3d w_body_radps{Eigen::Vector3d::Zero()};  // AHRS angular rate, body, rad/s
  Eigen::Vector3d a_body_mps2{Eigen::Vector3d::Zero()};   // AHRS specific force, body, m/s^2
  bool dvl_bottom_lock{false};
  Eigen::Vector3d dvl_v_body_mps{Eigen::Vector3d::Zero()};  // over ground (bottom lock) or through water, m/s
  double altitude_m{kNoReading};                          // only with bottom lock, m
  bool gps_valid{false};                                  // only at the surface
  double gps_lat_deg{kNoReading};
  double gps_lon_deg{kNoReading};
  double prop_omega_radps{0.0};                           // actuator feedback
  double rudder_rad{0.0};
  double elevator_rad{0.0};
  double mass_position_m{0.0};
  double vbs_volume_m3{0.0};                              // m^3
  bool drop_weight_released{false};
  double battery_charge_ah{0.0};                          // remaining charge, A h
  double battery_voltage_v{0.0};
  double temperature_degc{kNoReading};                    // science
  double salinity_psu{kNoReading};
  double chlorophyll_ugpl{kNoReading};
  Eigen::Vector3d current_ned_mps{Eigen::Vector3d::Zero()};  // local ocean current, NED, m/s
  double seabed_depth_m{kNoReading};                      // seabed below the surface at the vehicle, m
};

}  // namespace shoal::world
