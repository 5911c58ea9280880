#pragma once
// A vehicle's pose history as the channel sees it, and the exact wavefront
// intercept with a moving receiver.
//
// Between two fed poses the position is linear in time and the attitude is
// the slerp of the two orientations; before the first pose the first is held,
// after the last the last is held (the node feeds a pose every tick, so the
// hold only covers the instant of the newest tick).
//
// Intercept: a wavefront leaves p_tx at t_send; it reaches a receiver on the
// trajectory P(t) at the earliest t with
//     g(t) = (t - t_send) - |P(t) - p_tx| * s(p_tx.z, P(t).z) = 0,
// s = path slowness (1/c, SoundSpeed::PathSlownessSpm). g(t_send) <= 0 and g
// grows at 1 - v_radial/c > 0, so the root is unique. It is found segment by
// segment of the piecewise-linear trajectory, then on the bracketing segment
// by the Illinois variant of regula falsi to 1e-12 s: not quantized to ticks.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <optional>

#include "shoal/acoustics/params.hpp"
#include "shoal/world/pose.hpp"

namespace shoal::acoustics {

// What the node feeds every tick for every vehicle (vehicle_pose_t; the
// velocity is informative: timing uses the interpolated positions).
using Pose = world::Pose;

// Body (FRD) -> NED rotation for roll-pitch-yaw ZYX: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond BodyToNed(const Eigen::Vector3d& rpy_rad);

class Trajectory {
 public:
  // Times must not decrease; an equal time replaces the last sample.
  void Add(double t_s, const Pose& pose);
  bool Empty() const { return samples_.empty(); }
  double FirstTimeS() const { return samples_.front().t_s; }
  double LastTimeS() const { return samples_.back().t_s; }
  std::size_t Size() const { return samples_.size(); }

  Eigen::Vector3d PositionAt(double t_s) const;
  Eigen::Quaterniond AttitudeAt(double t_s) const;  // body -> NED

  // Drop samples no longer needed to interpolate at times >= t_s.
  void PruneBefore(double t_s);

  // Intercept of a wavefront from (p_tx, t_send) with this trajectory, searched
  // on [t_from, horizon] (t_from >= t_send, with g(t_from) < 0 already known, or
  // t_from = t_send). nullopt when the wave has not reached the receiver by the horizon.
  std::optional<double> Intercept(const Eigen::Vector3d& p_tx, double t_send, double t_from, double horizon_s,
                                  const SoundSpeed& sound) const;

 private:
  struct Sample {
    double t_s;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };
  std::size_t SegmentIndex(double t_s) const;  // i with samples_[i].t_s <= t < samples_[i+1].t_s (clamped)
  std::deque<Sample> samples_;
};

}  // namespace shoal::acoustics
