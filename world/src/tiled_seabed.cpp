#include "shoal/world/tiled_seabed.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace shoal::world {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Rotation taking ECEF vectors into the NED axes at (lat, lon): the standard
// matrix (same as LocalFrame's).
Eigen::Matrix3d NedFromEcef(const Geodetic& o) {
  const double sl = std::sin(o.lat_deg * kDeg), cl = std::cos(o.lat_deg * kDeg);
  const double so = std::sin(o.lon_deg * kDeg), co = std::cos(o.lon_deg * kDeg);
  Eigen::Matrix3d r;
  r << -sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl;
  return r;
}

}  // namespace

TiledSeabed::TiledSeabed(TileIndex index, std::shared_ptr<const TileSource> source, const Geodetic& scenario_origin,
                         TileCacheParams params)
    : cache_(std::make_unique<TileCache>(std::move(index), std::move(source), params)) {
  const Geodetic& o = cache_->index().origin;
  identity_ = o.lat_deg == scenario_origin.lat_deg && o.lon_deg == scenario_origin.lon_deg &&
              o.height_m == scenario_origin.height_m;
  if (!identity_) {
    const Eigen::Matrix3d tile_from_ecef = NedFromEcef(o);
    r_ = tile_from_ecef * NedFromEcef(scenario_origin).transpose();
    t_ = tile_from_ecef * (GeodeticToEcef(scenario_origin) - GeodeticToEcef(o));
    // A scenario vertical leans by |r_(0..1, 2)| in the tile frame: over the
    // deepest seabed that moves the query horizontally by this much.
    double max_depth = 0.0;
    for (const TileLevel& l : cache_->index().levels) {
      for (const TileInfo& t : l.tiles) max_depth = std::max(max_depth, std::abs(t.max_depth_m));
    }
    margin_m_ = std::hypot(r_(0, 2), r_(1, 2)) * (max_depth + std::abs(t_.z()) + 100.0) + 1.0;
  }
  march_step_m_ = 0.5 * cache_->finest_resolution_m();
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
  // Solve for s: the point (n, e, s) of the scenario frame lies on the tile
  // surface. The vertical is within d/R rad of the tile's, so each Newton step
  // on the z residual contracts by ~slope * d/R.
  double s = 0.0;
  for (int k = 0; k < 12; ++k) {
    const Eigen::Vector3d p = r_ * Eigen::Vector3d(north_m, east_m, s) + t_;
    const double surface = DepthInTileFrame(p.x(), p.y());
    if (std::isnan(surface)) return surface;
    const double f = p.z() - surface;
    s -= f / r_(2, 2);
    if (std::abs(f) < 1e-9) break;
  }
  return s;
}

std::optional<double> TiledSeabed::RayRange(const Eigen::Vector3d& origin_ned_m, const Eigen::Vector3d& dir_ned_unit,
                                            double max_range_m) const {
  if (!(max_range_m > 0.0)) return std::nullopt;
  const Eigen::Vector3d o = ToTile(origin_ned_m);
  const Eigen::Vector3d d = identity_ ? dir_ned_unit : Eigen::Vector3d(r_ * dir_ned_unit);
  // f(s) < 0 above the seabed, >= 0 at or below it; NaN where unknown.
  auto f = [&](double s) { return o.z() + s * d.z() - DepthInTileFrame(o.x() + s * d.x(), o.y() + s * d.y()); };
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
  const Eigen::Vector3d c = ToTile({north_m, east_m, 0.0});
  return cache_->Covers(c.x(), c.y(), radius_m + margin_m_);
}

void TiledSeabed::Ensure(double north_m, double east_m, double radius_m) {
  const Eigen::Vector3d c = ToTile({north_m, east_m, 0.0});
  cache_->Ensure(c.x(), c.y(), radius_m + margin_m_);
}

void TiledSeabed::Prefetch(double north_m, double east_m, double v_north_mps, double v_east_mps, double horizon_s,
                           double radius_m) {
  const Eigen::Vector3d c = ToTile({north_m, east_m, 0.0});
  const Eigen::Vector3d v = r_ * Eigen::Vector3d(v_north_mps, v_east_mps, 0.0);
  cache_->Prefetch(c.x(), c.y(), v.x(), v.y(), horizon_s, radius_m + margin_m_);
}

}  // namespace shoal::world
