#include "shoal/controller/navigation.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace shoal::controller {

Eigen::Matrix3d NedFromBody(const Eigen::Vector3d& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad[2], Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad[1], Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

DeadReckoning::DeadReckoning(const world::Geodetic& origin, Eigen::Vector2d start_ne_m) : frame_(origin) {
  est_.p_ne_m = start_ne_m;
}

Eigen::Vector2d DeadReckoning::ToNe(double lat_deg, double lon_deg) const {
  // The exact inverse of the vehicle's GPS (LocalFrame::LatLonOf): the
  // flat-frame horizontal position, not the tangent-plane projection of the
  // surface point (ToTangentNed), which drifts from it with range.
  return frame_.HorizontalOf(lat_deg, lon_deg);
}

void DeadReckoning::Update(const Input& in) {
  if (started_ && in.utime <= last_utime_) return;
  const Eigen::Vector3d v_body(in.dvl_v_body_mps[0], in.dvl_v_body_mps[1], in.dvl_v_body_mps[2]);
  if (v_body.allFinite()) last_v_body_mps_ = v_body;
  const Eigen::Vector3d v_ned = NedFromBody(in.rpy_rad) * last_v_body_mps_;
  if (started_) {
    const double dt_s = static_cast<double>(in.utime - last_utime_) * 1e-6;
    const Eigen::Vector2d step = 0.5 * (est_.v_ned_mps.head<2>() + v_ned.head<2>()) * dt_s;
    est_.p_ne_m += step;
    est_.dr_distance_m += step.norm();
  }
  est_.v_ned_mps = v_ned;
  est_.speed_mps = last_v_body_mps_.x();
  est_.depth_m = in.depth_m;
  est_.yaw_rad = in.rpy_rad[2];
  est_.pitch_rad = in.rpy_rad[1];
  if (in.gps_valid && std::isfinite(in.gps_lat_deg) && std::isfinite(in.gps_lon_deg)) {
    const Eigen::Vector2d fix = ToNe(in.gps_lat_deg, in.gps_lon_deg);
    est_.gps_correction_m = (fix - est_.p_ne_m).norm();
    est_.p_ne_m = fix;
    est_.has_gps_fix = true;
    est_.last_gps_utime = in.utime;
    est_.dr_distance_m = 0.0;
  }
  last_utime_ = in.utime;
  started_ = true;
}

Eigen::Vector3d DatTargetNed(const NavEstimate& nav, const Eigen::Vector3d& rpy_rad, const DatFix& fix) {
  const double ce = std::cos(fix.elevation_rad);
  const Eigen::Vector3d u_body(ce * std::cos(fix.azimuth_rad), ce * std::sin(fix.azimuth_rad),
                               std::sin(fix.elevation_rad));
  const Eigen::Vector3d self(nav.p_ne_m.x(), nav.p_ne_m.y(), nav.depth_m);
  return self + NedFromBody(rpy_rad) * (fix.range_m * u_body);
}

}  // namespace shoal::controller
