#pragma once
// Test fixtures for the bathymetry tests: small GeoTIFF and NetCDF DEMs
// written with libtiff/libnetcdf directly (no committed binaries), and
// DEMs whose surface is an analytic function of the NED frame.
#include <functional>
#include <string>
#include <vector>

#include "shoal/world/dem.hpp"
#include "shoal/world/geodesy.hpp"

namespace shoal::world::testing {

// A fresh, empty directory under the build tree for one test.
std::string TempDir(const std::string& name);

struct TiffSpec {
  int cols{4};
  int rows{3};
  std::vector<float> values;  // row-major, row 0 = top (north)
  double corner_x{500000.0};  // model x of the raster's top-left corner (PixelIsArea)
  double corner_y{4000000.0};
  double dx{10.0};
  double dy{10.0};            // positive: rows go south
  int epsg{32610};
  bool geographic{false};     // GeographicTypeGeoKey instead of ProjectedCSTypeGeoKey
  bool pixel_is_point{false}; // tiepoint at the first sample's centre
  bool int16{false};          // int16 samples instead of float32
  bool uint8{false};          // an unsupported sample type
  bool tiled{false};          // 16x16 tiles instead of strips
  std::string nodata;         // GDAL_NODATA text, empty = none
  bool with_tiepoint{true};
  bool with_scale{true};
  bool with_geokeys{true};
};
void WriteGeoTiff(const std::string& path, const TiffSpec& spec);

struct NetcdfSpec {
  int cols{4};
  int rows{3};
  std::vector<float> values;  // row-major, row 0 = first y
  std::vector<double> x;      // size cols
  std::vector<double> y;      // size rows
  bool lonlat{false};         // coordinate names lon/lat instead of x/y
  std::string epsg_code{"EPSG:32610"};  // grid_mapping epsg_code ("" = no grid_mapping)
  bool fill{true};            // _FillValue = -99999 where values is NaN
  std::string zname{"z"};
};
void WriteNetcdf(const std::string& path, const NetcdfSpec& spec);

// A UTM zone 10 DEM (elevations) sampling a seabed given as depth(n, e)
// below the sea surface in `frame`'s flat simulation frame: each sample
// stores -depth at its (lat, lon)'s horizontal position (LocalFrame::
// HorizontalOf), so after tiling the tiles reproduce depth(n, e).
Dem MakeSurfaceDemUtm10(const LocalFrame& frame, double north_min, double north_max, double east_min,
                        double east_max, double dx_m, const std::function<double(double, double)>& z_ned);

}  // namespace shoal::world::testing
