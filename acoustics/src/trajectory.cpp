#include "shoal/acoustics/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shoal::acoustics {

Eigen::Quaterniond BodyToNed(const Eigen::Vector3d& rpy) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()));
}

void Trajectory::Add(double t_s, const Pose& pose) {
  Sample s{t_s, pose.p_ned_m, BodyToNed(pose.rpy_rad)};
  if (!samples_.empty()) {
    if (t_s < samples_.back().t_s) throw std::logic_error("Trajectory::Add: pose time goes backwards");
    if (t_s == samples_.back().t_s) {
      samples_.back() = s;
      return;
    }
  }
  samples_.push_back(s);
}

std::size_t Trajectory::SegmentIndex(double t) const {
  // First sample with time > t, minus one.
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](double v, const Sample& s) { return v < s.t_s; });
  if (it == samples_.begin()) return 0;
  return static_cast<std::size_t>(it - samples_.begin()) - 1;
}

Eigen::Vector3d Trajectory::PositionAt(double t) const {
  const std::size_t i = SegmentIndex(t);
  const Sample& a = samples_[i];
  if (t <= a.t_s || i + 1 >= samples_.size()) return a.p;
  const Sample& b = samples_[i + 1];
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  return a.p + u * (b.p - a.p);
}

Eigen::Quaterniond Trajectory::AttitudeAt(double t) const {
  const std::size_t i = SegmentIndex(t);
  const Sample& a = samples_[i];
  if (t <= a.t_s || i + 1 >= samples_.size()) return a.q;
  const Sample& b = samples_[i + 1];
  return a.q.slerp((t - a.t_s) / (b.t_s - a.t_s), b.q);
}

void Trajectory::PruneBefore(double t) {
  while (samples_.size() >= 2 && samples_[1].t_s <= t) samples_.pop_front();
}

std::optional<double> Trajectory::Intercept(const Eigen::Vector3d& p_tx, double t_send, double t_from,
                                            double horizon, const SoundSpeed& sound) const {
  if (samples_.empty()) return std::nullopt;
  // Work in time since the send, so the tolerance is not eaten by a large utime.
  auto g = [&](double tau) {
    const Eigen::Vector3d p = PositionAt(t_send + tau);
    return tau - (p - p_tx).norm() * sound.PathSlownessSpm(p_tx.z(), p.z());
  };
  double lo = std::max(t_from, t_send) - t_send;
  double glo = g(lo);
  if (glo >= 0.0) return t_send + lo;
  const double hi_end = horizon - t_send;
  std::size_t i = SegmentIndex(t_send + lo);
  while (lo < hi_end) {
    double hi = hi_end;
    if (i + 1 < samples_.size() && samples_[i + 1].t_s - t_send < hi_end) hi = samples_[i + 1].t_s - t_send;
    ++i;
    if (hi <= lo) continue;
    const double ghi = g(hi);
    if (ghi < 0.0) {
      lo = hi;
      glo = ghi;
      continue;
    }
    // Root bracketed in [lo, hi] where the trajectory is one straight segment.
    double a = lo, fa = glo, b = hi, fb = ghi;
    int side = 0;
    for (int it = 0; it < 100 && (b - a) > 1e-12; ++it) {
      const double c = (fb - fa) != 0.0 ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
      const double fc = g(c);
      if (fc == 0.0) return t_send + c;
      if (fc < 0.0) {
        a = c;
        fa = fc;
        if (side == -1) fb *= 0.5;
        side = -1;
      } else {
        b = c;
        fb = fc;
        if (side == 1) fa *= 0.5;
        side = 1;
      }
    }
    return t_send + b;  // g(b) >= 0: within 1e-12 s of the root, never before it
  }
  return std::nullopt;
}

}  // namespace shoal::acoustics
