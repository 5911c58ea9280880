#pragma once
// A scenario's `vehicles:` list, validated. The vehicle node owns the
// vehicle keys; `modem:` is validated by acoustics and `controller:` by the
// controller (each component validates its own section).
//
//   vehicles:
//     - name: tethys                # unique; [A-Za-z0-9_-]
//       model: ../vehicle/models/tethys.yaml   # relative to the scenario file
//       host: ""                   # "" = this machine
//       initial: {lat_deg: 36.8, lon_deg: -121.9, depth_m: 5, yaw_deg: 0}
//                                  # or {north_m: 0, east_m: 0, depth_m: 5, ...}
//       modem: {...}               # acoustics section of this vehicle (optional)
//       controller: {...}          # the reference controller's mission (optional)
#include <string>
#include <vector>

#include <Eigen/Core>

#include "shoal/runtime/scenario.hpp"

namespace shoal::vehicle {

struct VehicleSpec {
  std::string name;
  std::string model_file;          // resolved path
  std::string host;
  Eigen::Vector3d p_ned_m{Eigen::Vector3d::Zero()};   // initial position in the scenario frame
  Eigen::Vector3d rpy_rad{Eigen::Vector3d::Zero()};   // initial attitude
  double speed_mps{0.0};                              // initial forward speed through the water
  bool has_modem{false};
  int modem_address{-1};
  bool has_controller{false};      // a built-in controller runs for it (mission != external)
  int index{0};                    // position in the list
};

// Throws runtime::ConfigError naming file, line, key and reason.
std::vector<VehicleSpec> ParseVehicles(const runtime::Scenario& s);

}  // namespace shoal::vehicle
