#include "shoal/world/projection.hpp"

#include <proj.h>

#include <cmath>

namespace shoal::world {

bool IsSupportedEpsg(int epsg) {
  return epsg == 4326 || (epsg >= 32601 && epsg <= 32660) || (epsg >= 32701 && epsg <= 32760);
}

std::string DescribeEpsg(int epsg) {
  if (epsg == 4326) return "WGS 84 geographic";
  if (epsg >= 32601 && epsg <= 32660) return "WGS 84 / UTM zone " + std::to_string(epsg - 32600) + "N";
  if (epsg >= 32701 && epsg <= 32760) return "WGS 84 / UTM zone " + std::to_string(epsg - 32700) + "S";
  return "EPSG:" + std::to_string(epsg) + " (unsupported)";
}

struct Projection::Impl {
  PJ_CONTEXT* ctx{nullptr};
  PJ* pj{nullptr};  // source CRS -> EPSG:4326, normalised (lon, lat)
  ~Impl() {
    if (pj) proj_destroy(pj);
    if (ctx) proj_context_destroy(ctx);
  }
};

Projection::Projection(int epsg, const std::string& context) : epsg_(epsg), impl_(std::make_unique<Impl>()) {
  const std::string where = context.empty() ? "" : context + ": ";
  if (!IsSupportedEpsg(epsg)) {
    throw ProjectionError(where + "unsupported projection EPSG:" + std::to_string(epsg) +
                          " (supported: EPSG:4326 and WGS 84 UTM zones EPSG:326xx/327xx)");
  }
  impl_->ctx = proj_context_create();
  proj_log_level(impl_->ctx, PJ_LOG_NONE);
  const std::string src = "EPSG:" + std::to_string(epsg);
  PJ* raw = proj_create_crs_to_crs(impl_->ctx, src.c_str(), "EPSG:4326", nullptr);
  if (!raw) {
    throw ProjectionError(where + "PROJ cannot build a transformation from " + src + " to EPSG:4326: " +
                          proj_context_errno_string(impl_->ctx, proj_context_errno(impl_->ctx)));
  }
  impl_->pj = proj_normalize_for_visualization(impl_->ctx, raw);
  proj_destroy(raw);
  if (!impl_->pj) throw ProjectionError(where + "PROJ cannot normalise the axis order of " + src);
}

Projection::~Projection() = default;

void Projection::ToLatLon(double x, double y, double* lat_deg, double* lon_deg) const {
  const PJ_COORD out = proj_trans(impl_->pj, PJ_FWD, proj_coord(x, y, 0.0, 0.0));
  *lon_deg = out.xy.x;
  *lat_deg = out.xy.y;
}

void Projection::FromLatLon(double lat_deg, double lon_deg, double* x, double* y) const {
  const PJ_COORD out = proj_trans(impl_->pj, PJ_INV, proj_coord(lon_deg, lat_deg, 0.0, 0.0));
  *x = out.xy.x;
  *y = out.xy.y;
}

}  // namespace shoal::world
