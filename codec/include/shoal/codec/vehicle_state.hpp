#pragma once
// The codec of vehicle_state_t's sensor part: world::SensorReadings, which the
// vehicle's sensor suite writes and the controller core reads, to and from
// the message, field for field and bit-exact. The rest of the message is each
// side's own: the vehicle adds the bookkeeping (run_id, vehicle, seq,
// window_us), the model's neutral VBS, its modem address and inbox (rx, dat:
// the acoustic codecs, acoustic.hpp) and the ground truth; the controller
// reads the window, the address and the inbox, never the truth.
#include <shoal/vehicle_state_t.hpp>

#include "shoal/world/sensor_readings.hpp"

namespace shoal::codec {

// Writes utime and every sensor field of *m; leaves the others as they are.
void SensorsToWire(const world::SensorReadings& r, shoal::vehicle_state_t* m);
// Reads utime and every sensor field into *r.
void SensorsFromWire(const shoal::vehicle_state_t& m, world::SensorReadings* r);

}  // namespace shoal::codec
