#pragma once
// Navigation from the vehicle's own sensors only (never the truth).
//
// Dead reckoning: the DVL velocity (body FRD; over ground with bottom lock,
// through the water otherwise, so water-track DR drifts with the current) is
// rotated to NED by the AHRS attitude, R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX),
// and its horizontal part integrated over the interval between STATEs with
// the trapezoidal rule (mean of the NED velocities at both ends). Depth is
// the pressure depth. A GPS fix (gps_valid, only at the surface) resets the
// horizontal position to the fix, through world::LocalFrame at the scenario
// origin. A non-finite DVL reading keeps the last good velocity.
//
// DAT fixes give the target's position relative to the vehicle: the unit
// vector (cos el cos az, cos el sin az, sin el) in body FRD times the range,
// rotated to NED (DatTargetNed).
#include <Eigen/Core>
#include <cstdint>

#include "shoal/controller/types.hpp"
#include "shoal/world/geodesy.hpp"

namespace shoal::controller {

Eigen::Matrix3d NedFromBody(const Eigen::Vector3d& rpy_rad);

struct NavEstimate {
  Eigen::Vector2d p_ne_m{Eigen::Vector2d::Zero()};   // north, east at the origin's tangent plane, m
  double depth_m{0.0};                               // pressure depth, m
  Eigen::Vector3d v_ned_mps{Eigen::Vector3d::Zero()};  // DVL velocity in NED, m/s
  double yaw_rad{0.0};
  double pitch_rad{0.0};
  double speed_mps{0.0};                             // DVL forward speed (body x), m/s
  bool has_gps_fix{false};                           // a GPS fix was ever seen
  std::int64_t last_gps_utime{-1};                   // -1 = never
  double dr_distance_m{0.0};                         // distance run since the last GPS fix, m
  double gps_correction_m{0.0};                      // jump of the estimate at the last GPS fix, m
};

class DeadReckoning {
 public:
  // start_ne_m: the position assumed until the first GPS fix.
  DeadReckoning(const world::Geodetic& origin, Eigen::Vector2d start_ne_m);

  // Advances to in.utime (in.utime must increase; an equal stamp is a no-op).
  void Update(const Input& in);
  const NavEstimate& estimate() const { return est_; }
  const world::LocalFrame& frame() const { return frame_; }
  Eigen::Vector2d ToNe(double lat_deg, double lon_deg) const;

 private:
  world::LocalFrame frame_;
  NavEstimate est_;
  Eigen::Vector3d last_v_body_mps_{Eigen::Vector3d::Zero()};
  std::int64_t last_utime_{0};
  bool started_{false};
};

// Target position (NED, m) from a valid DAT fix taken at the estimate `nav`.
Eigen::Vector3d DatTargetNed(const NavEstimate& nav, const Eigen::Vector3d& rpy_rad, const DatFix& fix);

}  // namespace shoal::controller
