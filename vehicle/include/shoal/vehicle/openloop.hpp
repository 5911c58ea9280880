#pragma once
// Open-loop tool: drive one vehicle with a command schedule from CSV and
// write its trajectory. `shoal openloop ...` and `shoal-openloop` both call
// OpenLoopMain.
//
// CMDS.csv: a header row naming any subset of the columns time_s,
// prop_omega_radps, rudder_rad, elevator_rad, mass_position_m, vbs_volume_m3,
// drop_weight_released (0/1/true/false); time_s is required and must not
// decrease. A row's values hold until the next row; a missing column stays
// neutral (0, VBS neutral volume, weight kept); an empty cell holds the
// previous row's value. Blank lines and lines starting with '#' are skipped.
// TRAJ.csv: time_s, north_m, east_m, depth_m, roll_rad, pitch_rad, yaw_rad,
// u_mps, v_mps, w_mps, p_radps, q_radps, r_radps, speed_mps (body velocities
// over ground), one row at t = 0 and one per substep (or per --every).
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "shoal/vehicle/actuators.hpp"
#include "shoal/vehicle/params.hpp"

namespace shoal::vehicle {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CommandRow {
  double time_s{0.0};
  ActuatorCommand command;
};

// Throws CsvError "<name>:<line>: <reason>".
std::vector<CommandRow> ParseCommandsCsv(std::istream& in, const std::string& name, const VehicleParams& params);

// The command in force at time_s (the last row at or before it; neutral before the first).
ActuatorCommand CommandAt(const std::vector<CommandRow>& rows, double time_s, const VehicleParams& params);

// Exit codes: 0 ok, 2 bad arguments, model or CSV (message on stderr), 1 I/O failure.
int OpenLoopMain(int argc, char** argv);

}  // namespace shoal::vehicle
