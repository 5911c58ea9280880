#pragma once
// The codecs of the acoustic messages: the one place where the shared structs
// of world/modem.hpp, world/pose.hpp and the LCM messages that carry them are
// converted, in both directions, for every side (the vehicle node, the
// controller node, the acoustics node, the run readers). Field for field and
// bit-exact: a value read back from a message it was written to is the value.
//
//   acoustic_message_t <-> world::ModemMessage  (size = payload length)
//   dat_fix_t          <-> world::DatFix
//   vehicle_pose_t     <-> (utime, world::Pose)
#include <cstdint>

#include <shoal/acoustic_message_t.hpp>
#include <shoal/dat_fix_t.hpp>
#include <shoal/vehicle_pose_t.hpp>

#include "shoal/world/modem.hpp"
#include "shoal/world/pose.hpp"

namespace shoal::codec {

shoal::acoustic_message_t ToWire(const world::ModemMessage& m);
world::ModemMessage FromWire(const shoal::acoustic_message_t& m);

shoal::dat_fix_t ToWire(const world::DatFix& f);
world::DatFix FromWire(const shoal::dat_fix_t& f);

shoal::vehicle_pose_t ToWire(std::int64_t utime, const world::Pose& p);
world::Pose FromWire(const shoal::vehicle_pose_t& p);  // its utime is p.utime

}  // namespace shoal::codec
