#pragma once
// WGS84 geodesy: geodetic (lat, lon, height) <-> ECEF <-> local NED tangent
// plane at a geodetic origin. Exact (closed-form forward, iterative Bowring
// inverse to below 1e-12 rad), so a 250 km excursion round-trips to well
// under a millimetre. Every component converts positions through this file.
//
// Conventions: latitude/longitude in degrees at the boundary (as they appear
// in scenarios and data files), height positive up (ellipsoidal), depth = -height.
// NED: x north, y east, z down, metres, at the origin's tangent plane.
#include <Eigen/Core>

namespace shoal::world {

struct Geodetic {
  double lat_deg{0.0};
  double lon_deg{0.0};
  double height_m{0.0};  // ellipsoidal, positive up (depth_m = -height_m)
};

// WGS84 ellipsoid constants.
inline constexpr double kWgs84A_m = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;

Eigen::Vector3d GeodeticToEcef(const Geodetic& g);
Geodetic EcefToGeodetic(const Eigen::Vector3d& ecef_m);

// A local NED frame fixed at a geodetic origin. Immutable once built.
class LocalFrame {
 public:
  explicit LocalFrame(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  Eigen::Vector3d ToNed(const Geodetic& g) const;
  Geodetic ToGeodetic(const Eigen::Vector3d& p_ned_m) const;

  // The simulation's flat-sea map (horizontal position <-> lat/lon). The
  // physics works in a flat tangent-plane frame: (n, e, z) is the point at
  // horizontal position (n, e) and depth z below the LOCAL sea surface there.
  // Horizontal (n, e) stands for the geodetic (ellipsoid-normal) vertical
  // through the tangent-plane point (n, e, 0); its lat/lon is therefore
  // ToGeodetic({n, e, 0}). Both directions are exact:
  //  - LatLonOf(n, e): lat/lon of that vertical (height_m = 0).
  //  - HorizontalOf(lat, lon): where the ellipsoid normal through (lat, lon)
  //    pierces the tangent plane (a straight line meeting a plane: closed form).
  // Depth in this frame is -height (ellipsoidal, the sea surface taken as the
  // ellipsoid), never the tangent-plane z, which differs by d^2/2R (31 m at 20 km).
  Geodetic LatLonOf(double north_m, double east_m) const;
  Eigen::Vector2d HorizontalOf(double lat_deg, double lon_deg) const;
  // Flat-frame point (n, e, depth) of a geodetic position, and back.
  Eigen::Vector3d ToFlat(const Geodetic& g) const;
  Geodetic FromFlat(const Eigen::Vector3d& p_flat_m) const;

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_m_;
  Eigen::Matrix3d r_ned_from_ecef_;
};

}  // namespace shoal::world
