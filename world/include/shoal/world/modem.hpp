#pragma once
// The modem values the vehicle, its controller, the acoustic channel and the
// run readers exchange, as plain structs (no LCM, no Eigen) shared by every
// side: each mirrors one LCM message field for field (units, frames as on
// the wire), and codec/ (shoal/codec/acoustic.hpp) is the one place that
// converts between them and the messages. Body FRD, sim time in integer
// microseconds. (No Eigen here: headers that include this one are included
// after <httplib.h>, whose <resolv.h> defines the macro `_res` Eigen uses.)
#include <cstdint>
#include <vector>

namespace shoal::world {

// One modem frame (lcmtypes/acoustic_message_t.lcm): as a controller asks to
// send it (utime, src_address and range_m are then filled by the vehicle and
// the channel) and as a receiver gets it.
struct ModemMessage {
  std::int64_t utime{0};          // send: the request's tick; receive: full arrival, us
  std::int32_t src_address{-1};   // sender's modem address
  std::int32_t dst_address{-1};   // receiver's modem address; -1 = broadcast
  std::int64_t message_id{0};     // sender-unique id (with src_address it names the frame)
  std::vector<std::uint8_t> payload;  // opaque bytes (Shoal's own missions use ASCII)
  double range_m{0.0};            // receive only: transmitter-receiver path length, m (0 on send)
};

// One DAT ping result (lcmtypes/dat_fix_t.lcm), in the requester's body frame
// FRD at the reply's arrival.
struct DatFix {
  std::int64_t utime{0};            // reply fully arrived (valid) or timed out, us
  std::int64_t ping_utime{0};       // the ping's request tick, us
  std::int32_t target_address{-1};  // the pinged transponder
  bool valid{false};                // false: timeout / no reply (the rest undefined)
  double range_m{0.0};              // two-way-travel range, m
  double azimuth_rad{0.0};          // + starboard
  double elevation_rad{0.0};        // + down
};

}  // namespace shoal::world
