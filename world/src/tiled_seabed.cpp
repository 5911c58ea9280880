#include "shoal/world/tiled_seabed.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace shoal::world {

TiledSeabed::TiledSeabed(TileIndex index, std::shared_ptr<const TileSource> source, const Geodetic& scenario_origin,
                         TileCacheParams params)
    : cache_(std::make_unique<TileCache>(std::move(index), std::move(source), params)),
      scenario_frame_(scenario_origin),
      tile_frame_(cache_->index().origin) {
  const Geodetic& o = cache_->index().origin;
  identity_ = o.lat_deg == scenario_origin.lat_deg && o.lon_deg == scenario_origin.lon_deg &&
              o.height_m == scenario_origin.height_m;
  march_step_m_ = 0.5 * cache_->finest_resolution_m();
}

Eigen::Vector2d TiledSeabed::ToTile(double north_m, double east_m) const {
  if (identity_) return {north_m, east_m};
  const Geodetic g = scenario_frame_.LatLonOf(north_m, east_m);
  return tile_frame_.HorizontalOf(g.lat_deg, g.lon_deg);
}

double TiledSeabed::DepthInTileFrame(double north_m, double east_m) const {
  for (const TileCache::Level& l : cache_->levels()) {
    const TileCache::Level::Slot* s = l.Owner(north_m, east_m);
    if (!s || !s->info) continue;
    if (!s->tile) {
      throw TileNotResident("bathymetry tile " + s->info->file + " (level " + std::to_string(l.info->level) +
                            ") is not loaded for NED (" + std::to_string(north_m) + ", " + std::to_string(east_m) +
                            ") in the tile frame: call Ensure() before querying");
    }
    const double z = s->tile->Bilinear(north_m, east_m);
    if (!std::isnan(z)) return z;
  }
  return std::nan("");
}

double TiledSeabed::DepthAt(double north_m, double east_m) const {
  if (identity_) return DepthInTileFrame(north_m, east_m);
  const Eigen::Vector2d t = ToTile(north_m, east_m);
  return DepthInTileFrame(t.x(), t.y());
}

std::optional<double> TiledSeabed::RayRange(const Eigen::Vector3d& origin_ned_m, const Eigen::Vector3d& dir_ned_unit,
                                            double max_range_m) const {
  if (!(max_range_m > 0.0)) return std::nullopt;
  const Eigen::Vector3d& o = origin_ned_m;
  const Eigen::Vector3d& d = dir_ned_unit;
  // f(s) < 0 above the seabed, >= 0 at or below it; NaN where unknown.
  auto f = [&](double s) { return o.z() + s * d.z() - DepthAt(o.x() + s * d.x(), o.y() + s * d.y()); };
  const double horizontal = std::hypot(d.x(), d.y());
  const double ds = horizontal > 1e-12 ? std::min(max_range_m, march_step_m_ / horizontal) : max_range_m;
  double a = 0.0;
  double fa = f(a);
  if (!(fa < 0.0)) return std::nullopt;  // starts at/under the seabed or over no data
  for (int k = 1;; ++k) {
    const double b = std::min(max_range_m, k * ds);
    const double fb = f(b);
    if (fb >= 0.0) {
      // Illinois regula falsi on [a, b]: exact in one step where f is linear.
      double lo = a, flo = fa, hi = b, fhi = fb;
      int side = 0;
      for (int it = 0; it < 100 && hi - lo > 1e-9; ++it) {
        const double m = hi - fhi * (hi - lo) / (fhi - flo);
        const double fm = f(m);
        if (std::isnan(fm)) break;
        if (fm >= 0.0) {
          hi = m;
          fhi = fm;
          if (side == +1) flo *= 0.5;
          side = +1;
          if (fm == 0.0) break;
        } else {
          lo = m;
          flo = fm;
          if (side == -1) fhi *= 0.5;
          side = -1;
        }
      }
      return hi;
    }
    if (b >= max_range_m) return std::nullopt;
    a = b;
    fa = fb;
    if (std::isnan(fa)) {
      // Over no-data: skip on until the ray is over known seabed again.
      while (std::isnan(fa) && a < max_range_m) {
        ++k;
        a = std::min(max_range_m, k * ds);
        fa = f(a);
      }
      if (!(fa < 0.0)) return std::nullopt;
    }
  }
}

bool TiledSeabed::Covers(double north_m, double east_m, double radius_m) const {
  const Eigen::Vector2d c = ToTile(north_m, east_m);
  return cache_->Covers(c.x(), c.y(), TileRadius(radius_m));
}

void TiledSeabed::Ensure(double north_m, double east_m, double radius_m) {
  const Eigen::Vector2d c = ToTile(north_m, east_m);
  cache_->Ensure(c.x(), c.y(), TileRadius(radius_m));
}

std::vector<TileRef> TiledSeabed::Want(double north_m, double east_m, double radius_m) {
  const Eigen::Vector2d c = ToTile(north_m, east_m);
  return cache_->Want(c.x(), c.y(), TileRadius(radius_m));
}

void TiledSeabed::Prefetch(double north_m, double east_m, double v_north_mps, double v_east_mps, double horizon_s,
                           double radius_m) {
  const Eigen::Vector2d c = ToTile(north_m, east_m);
  // The velocity's direction in the index frame: map a point 1 s ahead.
  const Eigen::Vector2d ahead = ToTile(north_m + v_north_mps, east_m + v_east_mps);
  cache_->Prefetch(c.x(), c.y(), ahead.x() - c.x(), ahead.y() - c.y(), horizon_s, TileRadius(radius_m));
}

}  // namespace shoal::world
