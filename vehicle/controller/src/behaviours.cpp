#include "shoal/controller/behaviours.hpp"

#include <cmath>
#include <cstdlib>

namespace shoal::controller {

std::string RelievePayload(std::int32_t rv_address) { return "RELIEVE " + std::to_string(rv_address); }
std::string AckPayload(std::int32_t sv_address) { return "ACK " + std::to_string(sv_address); }

std::optional<std::int32_t> ParsePayload(const std::string& payload, const std::string& word) {
  const std::string prefix = word + " ";
  if (payload.size() <= prefix.size() || payload.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
  const std::string rest = payload.substr(prefix.size());
  char* end = nullptr;
  const long v = std::strtol(rest.c_str(), &end, 10);
  if (end == rest.c_str() || *end != '\0' || v < INT32_MIN || v > INT32_MAX) return std::nullopt;
  return static_cast<std::int32_t>(v);
}

double BearingTo(const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const Eigen::Vector2d d = to - from;
  return std::atan2(d.y(), d.x());  // NED: yaw 0 = north, + toward east
}

void SurfaceBehaviour::Start(double t_s) {
  start_s_ = t_s;
  surfaced_at_s_ = -1.0;
  got_gps_ = false;
  timeout_fired_ = false;
}

Status SurfaceBehaviour::Step(const ControllerConfig& cfg, double t_s, const NavEstimate& nav, const Input& in,
                              Setpoint* sp) {
  *sp = Setpoint{};
  sp->vertical = VerticalMode::kSurface;
  sp->speed_mps = cfg.surface_speed_mps;
  sp->heading_rad = nav.yaw_rad;
  sp->steer = SteerMode::kRudder;  // climb straight: rudder neutral
  sp->rudder_rad = 0.0;
  if (nav.depth_m < cfg.surface_depth_m && surfaced_at_s_ < 0.0) surfaced_at_s_ = t_s;
  if (in.gps_valid) got_gps_ = true;
  if (at_surface() && (got_gps_ || t_s - surfaced_at_s_ >= cfg.gps_wait_s)) return Status::kDone;
  if (!at_surface() && t_s - start_s_ >= cfg.surface_timeout_s) {
    timeout_fired_ = true;
    sp->drop_weight = cfg.drop_weight_on_surface_timeout;
    return Status::kTimedOut;
  }
  return Status::kRunning;
}

Setpoint YoyoBehaviour::Step(const ControllerConfig& cfg, const NavEstimate& nav, double speed_mps) {
  if (diving_ && nav.depth_m >= cfg.yoyo_max_depth_m) {
    diving_ = false;
    ++reversals_;
  } else if (!diving_ && nav.depth_m <= cfg.yoyo_min_depth_m) {
    diving_ = true;
    ++reversals_;
  }
  Setpoint sp;
  sp.speed_mps = speed_mps;
  sp.steer = SteerMode::kRudder;
  sp.rudder_rad = cfg.yoyo_rudder_rad;
  sp.vertical = VerticalMode::kPitch;
  sp.pitch_rad = diving_ ? -cfg.yoyo_pitch_rad : cfg.yoyo_pitch_rad;
  return sp;
}

Status GotoStep(const Eigen::Vector2d& target_ne_m, double depth_m, double speed_mps, double radius_m,
                const NavEstimate& nav, Setpoint* sp) {
  *sp = Setpoint{};
  sp->speed_mps = speed_mps;
  sp->steer = SteerMode::kHeading;
  sp->heading_rad = BearingTo(nav.p_ne_m, target_ne_m);
  sp->vertical = VerticalMode::kDepth;
  sp->depth_m = depth_m;
  return (target_ne_m - nav.p_ne_m).norm() <= radius_m ? Status::kDone : Status::kRunning;
}

Setpoint DriftSetpoint(double depth_m) {
  Setpoint sp;
  sp.speed_mps = 0.0;
  sp.vertical = VerticalMode::kBuoyancy;
  sp.depth_m = depth_m;
  return sp;
}

}  // namespace shoal::controller
