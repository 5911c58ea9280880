#include "shoal/controller/core.hpp"

#include <cmath>

namespace shoal::controller {
namespace {

Eigen::Vector2d StartPosition(const ControllerConfig& c, const world::Geodetic& origin) {
  if (!std::isfinite(c.start_lat_deg) || !std::isfinite(c.start_lon_deg)) return Eigen::Vector2d::Zero();
  const world::LocalFrame f(origin);
  return f.HorizontalOf(c.start_lat_deg, c.start_lon_deg);
}

}  // namespace

ControllerCore::ControllerCore(ControllerConfig config, const world::Geodetic& origin)
    : config_(std::move(config)), dr_(origin, StartPosition(config_, origin)), mission_(MakeMission(config_)) {}

std::optional<Output> ControllerCore::Step(const Input& in) {
  if (const Output* cached = cache_.Find(in.utime)) {
    ++retransmissions_;
    return *cached;
  }
  if (started_ && in.utime < last_utime_) return std::nullopt;

  // Rate limits and the depth integrator act over the window this command holds for.
  double dt_s = static_cast<double>(in.window_us) * 1e-6;
  if (!(dt_s > 0.0)) dt_s = started_ ? static_cast<double>(in.utime - last_utime_) * 1e-6 : 0.0;

  dr_.Update(in);
  const MissionContext ctx{config_, in, dr_.estimate(), dr_, static_cast<double>(in.utime) * 1e-6};
  MissionStep step;
  mission_->Step(ctx, &step);

  Output out;
  out.utime = in.utime;
  RunLoops(config_, step.sp, dr_.estimate(), in, dt_s, &loops_, &out);
  out.tx = std::move(step.tx);
  out.dat_ping_target = step.dat_ping_target;
  out.events = std::move(step.events);

  cache_.Put(in.utime, out);
  last_utime_ = in.utime;
  started_ = true;
  ++steps_;
  return out;
}

}  // namespace shoal::controller
