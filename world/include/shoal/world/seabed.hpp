#pragma once
// The seabed as the vehicle and its sensors see it, in the scenario's local
// NED frame. Implementations: FlatSeabed (a scenario-given depth, here) and
// the tiled bathymetry of world/ (TiledSeabed). Depth is positive down, m.
#include <Eigen/Core>
#include <cmath>
#include <optional>

namespace shoal::world {

class Seabed {
 public:
  virtual ~Seabed() = default;
  // Seabed depth below the sea surface at (north, east), m, + down; NaN = unknown.
  virtual double DepthAt(double north_m, double east_m) const = 0;
  // Distance along a unit ray from origin to the first seabed hit within
  // max_range_m; nullopt when nothing is hit (or the seabed is unknown).
  virtual std::optional<double> RayRange(const Eigen::Vector3d& origin_ned_m,
                                         const Eigen::Vector3d& dir_ned_unit,
                                         double max_range_m) const = 0;
};

// A horizontal seabed at a fixed depth.
class FlatSeabed final : public Seabed {
 public:
  explicit FlatSeabed(double depth_m) : depth_m_(depth_m) {}
  double DepthAt(double, double) const override { return depth_m_; }
  std::optional<double> RayRange(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                 double max_range_m) const override {
    if (d.z() <= 1e-12 || o.z() >= depth_m_) return std::nullopt;
    const double r = (depth_m_ - o.z()) / d.z();
    if (r > max_range_m) return std::nullopt;
    return r;
  }

 private:
  double depth_m_;
};

}  // namespace shoal::world
