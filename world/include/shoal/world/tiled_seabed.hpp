#pragma once
// The tiled bathymetry as a Seabed, in the SCENARIO's NED frame.
//
// Tiles are a height field z(n, e) over the Cartesian NED plane of the tile
// index's origin (tiler.hpp). When the scenario's origin differs, the two
// Cartesian frames (both ECEF-derived) are related by an exact rigid
// transform p_tile = R p_scn + t, precomputed once; queries are a few
// multiplies plus bilinear lookups, never PROJ. With equal origins R = I.
//
//  - DepthAt(n, e): NED z of the seabed on the scenario-frame vertical through
//    (n, e) (= depth below the tangent plane; equals depth below the sea
//    surface to within d^2 / 2R of the origin, since NED is Cartesian).
//    Bilinear on the finest level's owner tile; coarser levels only where it
//    is no-data; NaN where no level has data.
//  - RayRange: first crossing of the ray with that surface: march at half the
//    finest node spacing (horizontally), then Illinois regula falsi to 1e-9 m
//    (exact on planes, which bilinear interpolation reproduces).
// Both throw TileNotResident if a tile they need was not Ensure()d: call
// Ensure(n, e, radius) before a substep, with radius covering every point the
// substep queries (for the DVL: max beam range * sin(beam angle) + motion).
#include <memory>
#include <optional>

#include "shoal/world/geodesy.hpp"
#include "shoal/world/seabed.hpp"
#include "shoal/world/tile_cache.hpp"

namespace shoal::world {

class TiledSeabed final : public Seabed {
 public:
  TiledSeabed(TileIndex index, std::shared_ptr<const TileSource> source, const Geodetic& scenario_origin,
              TileCacheParams params = {});

  double DepthAt(double north_m, double east_m) const override;
  std::optional<double> RayRange(const Eigen::Vector3d& origin_ned_m, const Eigen::Vector3d& dir_ned_unit,
                                 double max_range_m) const override;

  // Disc in the scenario frame. Covers: every tile a query in it may need is
  // resident. Ensure: make it so (synchronous). Prefetch: load ahead along
  // the velocity for horizon_s (may use the loader thread).
  bool Covers(double north_m, double east_m, double radius_m) const;
  void Ensure(double north_m, double east_m, double radius_m);
  void Prefetch(double north_m, double east_m, double v_north_mps, double v_east_mps, double horizon_s,
                double radius_m);

  const TileCache& cache() const { return *cache_; }
  bool same_frame() const { return identity_; }

 private:
  double DepthInTileFrame(double north_m, double east_m) const;
  Eigen::Vector3d ToTile(const Eigen::Vector3d& p_scn) const { return identity_ ? p_scn : r_ * p_scn + t_; }
  double DiscMargin() const { return margin_m_; }

  std::unique_ptr<TileCache> cache_;
  bool identity_{true};
  Eigen::Matrix3d r_{Eigen::Matrix3d::Identity()};  // tile NED from scenario NED
  Eigen::Vector3d t_{Eigen::Vector3d::Zero()};     // scenario origin in tile NED, m
  double margin_m_{0.0};  // horizontal slack when mapping discs across frames
  double march_step_m_{0.5};
};

}  // namespace shoal::world
