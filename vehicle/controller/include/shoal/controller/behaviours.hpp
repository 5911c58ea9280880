#pragma once
// Behaviours: small stateful pieces a mission strings together. Each one
// turns (time, navigation, config) into a Setpoint for the inner loops and
// says when it has finished or timed out; the mission decides what a
// timeout means.
//
// Hot-bunking modem payloads (ASCII, no terminator):
//   RV -> SV  "RELIEVE <rv_address>"   you are relieved of duty
//   SV -> RV  "ACK <sv_address>"       acknowledged; the SV surfaces
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "shoal/controller/config.hpp"
#include "shoal/controller/loops.hpp"
#include "shoal/controller/navigation.hpp"

namespace shoal::controller {

std::string RelievePayload(std::int32_t rv_address);
std::string AckPayload(std::int32_t sv_address);
// The address in "<word> <address>" when the word matches; nullopt otherwise.
std::optional<std::int32_t> ParsePayload(const std::string& payload, const std::string& word);

// Bearing (NED yaw, rad) and distance (m) from `from` to `to`, horizontal.
double BearingTo(const Eigen::Vector2d& from, const Eigen::Vector2d& to);

enum class Status { kRunning, kDone, kTimedOut };

// Climb to the surface and stay there; done once at the surface with a GPS
// fix (or after gps_wait_s there without one). Timeout: surface_timeout_s
// without reaching the surface; the behaviour then asks for the drop weight
// (if configured) and keeps climbing.
class SurfaceBehaviour {
 public:
  void Start(double t_s);
  Status Step(const ControllerConfig& cfg, double t_s, const NavEstimate& nav, const Input& in, Setpoint* sp);
  bool at_surface() const { return surfaced_at_s_ >= 0.0; }
  bool got_gps() const { return got_gps_; }
  bool timeout_fired() const { return timeout_fired_; }

 private:
  double start_s_{0.0};
  double surfaced_at_s_{-1.0};
  bool got_gps_{false};
  bool timeout_fired_{false};
};

// Depth-envelope yo-yo: dive at -pitch until max depth, climb at +pitch until
// min depth; steering by a held rudder (Circling Yo-Yo) or a heading.
class YoyoBehaviour {
 public:
  Setpoint Step(const ControllerConfig& cfg, const NavEstimate& nav, double speed_mps);
  bool diving() const { return diving_; }
  int reversals() const { return reversals_; }

 private:
  bool diving_{true};
  int reversals_{0};
};

// Go to a point (NED north/east) at a depth and speed; done inside radius_m.
Status GotoStep(const Eigen::Vector2d& target_ne_m, double depth_m, double speed_mps, double radius_m,
                const NavEstimate& nav, Setpoint* sp);

// Drift: propeller off, depth held with the VBS.
Setpoint DriftSetpoint(double depth_m);

}  // namespace shoal::controller
