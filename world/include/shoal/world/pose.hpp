#pragma once
// A vehicle's pose as the vehicle reports it and the acoustic channel uses it
// (lcmtypes/vehicle_pose_t.lcm), shared by both sides; codec/
// (shoal/codec/acoustic.hpp) converts it to and from the message. World NED,
// roll-pitch-yaw ZYX.
#include <Eigen/Core>

namespace shoal::world {

// A vehicle's pose at one instant (lcmtypes/vehicle_pose_t.lcm without its
// utime, which travels beside it).
struct Pose {
  Eigen::Vector3d p_ned_m{Eigen::Vector3d::Zero()};    // position, local NED, m
  Eigen::Vector3d rpy_rad{Eigen::Vector3d::Zero()};    // roll, pitch, yaw (ZYX), rad
  Eigen::Vector3d v_ned_mps{Eigen::Vector3d::Zero()};  // velocity over ground, NED, m/s
};

}  // namespace shoal::world
