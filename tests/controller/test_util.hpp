#pragma once
// Synthetic STATEs for the pure-core tests (no vehicle needed).
#include <cstdint>
#include <string>

#include "shoal/controller/types.hpp"

namespace shoal::controller::test {

inline constexpr std::int64_t kWindowUs = 200000;

inline Input StateAt(double t_s, double depth_m = 10.0, double yaw_rad = 0.0, double speed_mps = 1.0) {
  Input in;
  in.utime = static_cast<std::int64_t>(t_s * 1e6 + 0.5);
  in.window_us = kWindowUs;
  in.depth_m = depth_m;
  in.rpy_rad = {0.0, 0.0, yaw_rad};
  in.dvl_v_body_mps = {speed_mps, 0.0, 0.0};
  in.dvl_bottom_lock = true;
  in.vbs_volume_m3 = 500e-6;
  return in;
}

inline ModemMessage Rx(std::int32_t src, std::int32_t dst, const std::string& payload, double t_s) {
  ModemMessage m;
  m.utime = static_cast<std::int64_t>(t_s * 1e6);
  m.src_address = src;
  m.dst_address = dst;
  m.message_id = 1;
  m.payload = PayloadBytes(payload);
  m.range_m = 20.0;
  return m;
}

inline DatFix Fix(std::int32_t target, double range_m, double azimuth_rad, double t_s) {
  DatFix f;
  f.utime = static_cast<std::int64_t>(t_s * 1e6);
  f.ping_utime = f.utime - 400000;
  f.target_address = target;
  f.valid = true;
  f.range_m = range_m;
  f.azimuth_rad = azimuth_rad;
  return f;
}

}  // namespace shoal::controller::test
