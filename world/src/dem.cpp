#include "shoal/world/dem.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "shoal/world/projection.hpp"

namespace shoal::world {

double Dem::Sample(double x, double y) const {
  const double u = (x - x0) / dx;
  const double v = (y - y0) / dy;
  if (!(u >= 0.0 && v >= 0.0 && u <= cols - 1 && v <= rows - 1)) return std::nan("");
  // Clamp the cell so a point on the last sample line uses the last cell.
  const int c = std::min(static_cast<int>(u), std::max(cols - 2, 0));
  const int r = std::min(static_cast<int>(v), std::max(rows - 2, 0));
  const double fu = cols > 1 ? u - c : 0.0;
  const double fv = rows > 1 ? v - r : 0.0;
  const int c1 = cols > 1 ? c + 1 : c;
  const int r1 = rows > 1 ? r + 1 : r;
  const double z00 = At(c, r), z10 = At(c1, r), z01 = At(c, r1), z11 = At(c1, r1);
  return (z00 * (1.0 - fu) + z10 * fu) * (1.0 - fv) + (z01 * (1.0 - fu) + z11 * fu) * fv;
}

std::size_t Dem::NoDataCount() const {
  std::size_t n = 0;
  for (float v : values) n += std::isnan(v) ? 1 : 0;
  return n;
}

void Dem::Validate() const {
  if (cols < 2 || rows < 2) {
    throw DemError(source + ": grid of " + std::to_string(cols) + " x " + std::to_string(rows) +
                   " samples; at least 2 x 2 are needed");
  }
  if (values.size() != static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows)) {
    throw DemError(source + ": " + std::to_string(values.size()) + " values for a " + std::to_string(cols) +
                   " x " + std::to_string(rows) + " grid");
  }
  if (!(std::isfinite(dx) && std::isfinite(dy) && dx != 0.0 && dy != 0.0 && std::isfinite(x0) &&
        std::isfinite(y0))) {
    throw DemError(source + ": invalid georeferencing (sample steps must be finite and non-zero)");
  }
  if (!IsSupportedEpsg(epsg)) {
    throw DemError(source + ": unsupported projection " + DescribeEpsg(epsg) +
                   " (supported: EPSG:4326 and WGS 84 UTM zones EPSG:326xx/327xx)");
  }
}

Dem ReadDem(const std::string& path, const DemReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DemError(path + ": cannot open file for reading");
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  if (in.gcount() < 4) throw DemError(path + ": file too short to be a DEM");
  const bool tiff = (magic[0] == 'I' && magic[1] == 'I' && (magic[2] == 42 || magic[2] == 43)) ||
                    (magic[0] == 'M' && magic[1] == 'M' && magic[2] == 0 && (magic[3] == 42 || magic[3] == 43));
  const bool netcdf = (magic[0] == 'C' && magic[1] == 'D' && magic[2] == 'F') ||
                      (magic[0] == 0x89 && magic[1] == 'H' && magic[2] == 'D' && magic[3] == 'F');
  if (tiff) return ReadGeoTiff(path, options);
  if (netcdf) return ReadNetcdfGrid(path, options);
  throw DemError(path + ": not a GeoTIFF or NetCDF file (unrecognised magic bytes)");
}

}  // namespace shoal::world
