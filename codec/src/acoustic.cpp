#include "shoal/codec/acoustic.hpp"

namespace shoal::codec {

shoal::acoustic_message_t ToWire(const world::ModemMessage& m) {
  shoal::acoustic_message_t a{};
  a.utime = m.utime;
  a.src_address = m.src_address;
  a.dst_address = m.dst_address;
  a.message_id = m.message_id;
  a.payload = m.payload;
  a.size = static_cast<std::int32_t>(a.payload.size());
  a.range_m = m.range_m;
  return a;
}

world::ModemMessage FromWire(const shoal::acoustic_message_t& a) {
  world::ModemMessage m;
  m.utime = a.utime;
  m.src_address = a.src_address;
  m.dst_address = a.dst_address;
  m.message_id = a.message_id;
  m.payload = a.payload;
  m.range_m = a.range_m;
  return m;
}

shoal::dat_fix_t ToWire(const world::DatFix& f) {
  shoal::dat_fix_t d{};
  d.utime = f.utime;
  d.ping_utime = f.ping_utime;
  d.target_address = f.target_address;
  d.valid = f.valid;
  d.range_m = f.range_m;
  d.azimuth_rad = f.azimuth_rad;
  d.elevation_rad = f.elevation_rad;
  return d;
}

world::DatFix FromWire(const shoal::dat_fix_t& d) {
  world::DatFix f;
  f.utime = d.utime;
  f.ping_utime = d.ping_utime;
  f.target_address = d.target_address;
  f.valid = d.valid;
  f.range_m = d.range_m;
  f.azimuth_rad = d.azimuth_rad;
  f.elevation_rad = d.elevation_rad;
  return f;
}

shoal::vehicle_pose_t ToWire(std::int64_t utime, const world::Pose& p) {
  shoal::vehicle_pose_t m{};
  m.utime = utime;
  for (int i = 0; i < 3; ++i) {
    m.p_ned_m[i] = p.p_ned_m[i];
    m.rpy_rad[i] = p.rpy_rad[i];
    m.v_ned_mps[i] = p.v_ned_mps[i];
  }
  return m;
}

world::Pose FromWire(const shoal::vehicle_pose_t& m) {
  world::Pose p;
  p.p_ned_m = {m.p_ned_m[0], m.p_ned_m[1], m.p_ned_m[2]};
  p.rpy_rad = {m.rpy_rad[0], m.rpy_rad[1], m.rpy_rad[2]};
  p.v_ned_mps = {m.v_ned_mps[0], m.v_ned_mps[1], m.v_ned_mps[2]};
  return p;
}

}  // namespace shoal::codec
