#pragma once
// What the acoustics node takes from a scenario, validated: the channel
// (`acoustics:`), each vehicle's modem (`vehicles[i].modem`), and the faults
// the channel carries out (modem_off/on, dat_off/on, drop_next_frame). The
// launcher validates a scenario with ValidateAcousticsSection before a run;
// the node builds its channel from LoadAcousticsSetup.
//
// Sound speed (SoundSpeedFromVehicles): with `sound_speed: {model: constant}`
// the vehicles' water properties are not used (LRAUV's 1500 m/s by default).
// With `model: mackenzie` the channel uses the temperature and salinity each
// vehicle reports at its own depth (vehicle_nav_t), falling back to the
// scenario's profile at that depth for a value reported as NaN (unknown).
// Every ray between two vehicles runs between their depths, so the measured
// samples are exactly the part of the profile those rays cross; the profile
// between the samples is linear in depth (params.hpp, ProfileFromPoints).
#include <string>
#include <vector>

#include "shoal/acoustics/params.hpp"
#include "shoal/runtime/scenario.hpp"

namespace shoal::acoustics {

struct VehicleAcoustics {
  std::string name;
  bool has_modem{false};
  ModemParams modem;                // valid when has_modem
};

struct AcousticsSetup {
  ChannelParams channel;            // defaults when the scenario has no `acoustics:` section
  std::vector<VehicleAcoustics> vehicles;   // in the scenario's order
  std::vector<runtime::FaultSpec> faults;   // the channel's faults, in time order
};

// Fault kinds the acoustics node carries out.
inline constexpr const char* kAcousticsFaultKinds[] = {"modem_off", "modem_on", "dat_off", "dat_on",
                                                       "drop_next_frame"};

// Throws runtime::ConfigError "file:line: path.key: reason" on an unknown key,
// a bad value, a vehicle without a name, a modem address used twice, or a
// channel fault naming a vehicle that has no modem.
AcousticsSetup LoadAcousticsSetup(const runtime::Scenario& scenario);

// The launcher's check before a run (throws as LoadAcousticsSetup). Returns
// the names of the vehicles that have a modem, in scenario order.
std::vector<std::string> ValidateAcousticsSection(const runtime::Scenario& scenario);

// The sound-speed field for the next frames, from the scenario's setting and
// the (depth, temperature, salinity) each vehicle with a modem reports, in a
// fixed order. Constant model: `scenario` unchanged. Mackenzie: the profile of
// the reported samples, NaN values replaced by the scenario profile at that
// depth; the scenario's profile when no sample has a finite depth.
SoundSpeedParams SoundSpeedFromVehicles(const SoundSpeedParams& scenario, const std::vector<TsSample>& reported);

}  // namespace shoal::acoustics
