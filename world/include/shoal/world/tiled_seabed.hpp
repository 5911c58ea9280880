#pragma once
// The tiled bathymetry as a Seabed, in the SCENARIO's flat frame.
//
// Depth semantics (the contract with the physics): the simulation is a
// flat-earth tangent-plane model where a position is (n, e, z) with z the
// depth below the LOCAL sea surface at horizontal position (n, e); the
// horizontal position maps to lat/lon exactly through LocalFrame::LatLonOf
// (geodesy.hpp). Tiles store that depth on a lattice of the index's frame.
//
//  - DepthAt(n, e): depth of the seabed below the sea surface at (n, e), m.
//    Bilinear on the finest level's owner tile; coarser levels only where it
//    is no-data; NaN where no level has data. When the scenario's origin
//    differs from the index's, (n, e) is mapped through lat/lon into the
//    index frame (geodesy only: no PROJ at run time).
//  - RayRange: first crossing of the straight flat-frame ray o + s d with the
//    surface z = DepthAt(n, e): march at half the finest node spacing
//    (horizontally), then Illinois regula falsi to 1e-9 m (exact on planes,
//    which bilinear interpolation reproduces).
// Both throw TileNotResident if a tile they need was not Ensure()d: call
// Ensure(n, e, radius) before a substep, with radius covering every point the
// substep queries (for the DVL: max beam range * sin(beam angle) + motion).
//
// Asynchronous sources (tiles over LCM): Missing(n, e, radius) lists the
// tiles the disc needs that are not resident; the caller requests them,
// waits (without blocking) and Offer()s each one as it arrives; once
// Covers() holds, Ensure() completes without touching the source. The tile
// that answers a query is a function of the index only, so the results are
// identical whichever way and whenever the tiles came.
#include <memory>
#include <optional>
#include <vector>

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
  // Asynchronous sources (TileCache::Want/Offer/MissingOnPath): declares the
  // disc needed next and returns the tiles it lacks; Offer() installs one
  // that arrived (false: nobody wants it now; TileFormatError: bad tile).
  std::vector<TileRef> Want(double north_m, double east_m, double radius_m);
  bool Offer(std::unique_ptr<Tile> tile) { return cache_->Offer(std::move(tile)); }
  std::vector<TileRef> MissingOnPath() const { return cache_->MissingOnPath(); }
  TileCache& mutable_cache() { return *cache_; }
  void Prefetch(double north_m, double east_m, double v_north_mps, double v_east_mps, double horizon_s,
                double radius_m);

  const TileCache& cache() const { return *cache_; }
  bool same_frame() const { return identity_; }

 private:
  double DepthInTileFrame(double north_m, double east_m) const;
  // Scenario horizontal position -> index-frame horizontal position (exact).
  Eigen::Vector2d ToTile(double north_m, double east_m) const;
  // Disc radius in the index frame covering a scenario-frame disc.
  double TileRadius(double radius_m) const { return identity_ ? radius_m : radius_m * (1.0 + 1e-3) + 1.0; }

  std::unique_ptr<TileCache> cache_;
  bool identity_{true};
  LocalFrame scenario_frame_;
  LocalFrame tile_frame_;
  double march_step_m_{0.5};
};

}  // namespace shoal::world
