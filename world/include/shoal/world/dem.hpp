#pragma once
// Digital elevation models as read from input files (offline tools only).
// A Dem is a regular grid of samples in its source CRS (see projection.hpp):
// sample (col, row) sits at x = x0 + col*dx, y = y0 + row*dy (cell centres;
// dy < 0 for the usual north-up raster). Values are metres, NaN = no data;
// `positive_down` says whether they are depths (+ down) or elevations (+ up).
//
// Readers:
//  - GeoTIFF (libtiff): one band, float32 or int16 samples, strips or tiles;
//    georeferencing from ModelTiepointTag (33922) + ModelPixelScaleTag (33550)
//    and GeoKeyDirectoryTag (34735: ProjectedCSTypeGeoKey 3072 or
//    GeographicTypeGeoKey 2048; GTRasterTypeGeoKey 1025 PixelIsArea/Point);
//    GDAL_NODATA (42113) marks no-data.
//  - NetCDF grids (GMT .grd v4+/CF): 1-D uniform coordinate variables x/y
//    (CRS from the data variable's grid_mapping variable attribute
//    `epsg_code` = "EPSG:n", or from DemReadOptions::epsg) or lon/lat
//    (EPSG:4326), and a 2-D variable z / elevation / depth; _FillValue and
//    missing_value are no-data; scale_factor/add_offset are applied; `depth`
//    or positive="down" marks depths.
// Every failure throws DemError with a message that names the file.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace shoal::world {

class DemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Dem {
  std::string source;        // path it was read from (provenance, messages)
  int epsg{0};               // source CRS (projection.hpp)
  int cols{0};               // samples along x
  int rows{0};               // samples along y
  double x0{0.0};            // CRS x of sample column 0 (cell centre)
  double y0{0.0};            // CRS y of sample row 0 (cell centre)
  double dx{0.0};            // CRS step per column (!= 0)
  double dy{0.0};            // CRS step per row (!= 0; < 0 for north-up)
  bool positive_down{false}; // values are depths rather than elevations
  std::vector<float> values; // row-major, rows*cols; NaN = no data

  float At(int col, int row) const { return values[static_cast<std::size_t>(row) * cols + col]; }
  // Bilinear interpolation at CRS (x, y); NaN outside the grid's sample
  // hull or when any of the four surrounding samples is no-data.
  double Sample(double x, double y) const;
  std::size_t NoDataCount() const;
  // Throws DemError (naming `source`) unless sizes and steps are consistent.
  void Validate() const;
};

struct DemReadOptions {
  int epsg{0};  // CRS to assume when the file carries none (0 = require one in the file)
};

Dem ReadGeoTiff(const std::string& path, const DemReadOptions& options = {});
Dem ReadNetcdfGrid(const std::string& path, const DemReadOptions& options = {});
// Dispatches on the file's magic bytes (TIFF or NetCDF/HDF5).
Dem ReadDem(const std::string& path, const DemReadOptions& options = {});

}  // namespace shoal::world
