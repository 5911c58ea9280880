#pragma once
// Map projections of INPUT data (offline tools only; never in a run's hot
// path). A thin owner of a PROJ transformation from a source CRS to WGS84
// geographic, built with proj_create_crs_to_crs and normalised to the
// traditional GIS axis order (x = easting or longitude, y = northing or
// latitude), so no hand-rolled series is ever used (a Transverse Mercator
// approximation drifts by metres over 100 km).
//
// Supported CRSs: EPSG:4326 (WGS84 geographic, x = lon deg, y = lat deg) and
// WGS84 UTM zones EPSG:32601..32660 (north) and 32701..32760 (south),
// x = easting m, y = northing m. Anything else is rejected, naming the code.
#include <memory>
#include <stdexcept>
#include <string>

namespace shoal::world {

class ProjectionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// True for the EPSG codes above.
bool IsSupportedEpsg(int epsg);
// "WGS 84 / UTM zone 10N", "WGS 84 geographic" (for provenance and messages).
std::string DescribeEpsg(int epsg);

class Projection {
 public:
  // Throws ProjectionError naming `epsg` (and `context`, e.g. the file) when
  // the CRS is unsupported or PROJ cannot build the transformation.
  explicit Projection(int epsg, const std::string& context = "");
  ~Projection();
  Projection(const Projection&) = delete;
  Projection& operator=(const Projection&) = delete;

  int epsg() const { return epsg_; }
  bool geographic() const { return epsg_ == 4326; }
  // Source CRS (x, y) -> WGS84 latitude/longitude, degrees.
  void ToLatLon(double x, double y, double* lat_deg, double* lon_deg) const;
  // WGS84 latitude/longitude, degrees -> source CRS (x, y).
  void FromLatLon(double lat_deg, double lon_deg, double* x, double* y) const;

 private:
  struct Impl;
  int epsg_{0};
  std::unique_ptr<Impl> impl_;
};

}  // namespace shoal::world
