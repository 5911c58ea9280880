// GeoTIFF and NetCDF DEM readers, on fixtures the tests write themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "bathy_fixtures.hpp"
#include "shoal/world/dem.hpp"

namespace shoal::world {
namespace {

using testing::NetcdfSpec;
using testing::TempDir;
using testing::TiffSpec;
using testing::WriteGeoTiff;
using testing::WriteNetcdf;

std::vector<float> Ramp(int cols, int rows) {
  std::vector<float> v(static_cast<std::size_t>(cols) * rows);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) v[static_cast<std::size_t>(r) * cols + c] = static_cast<float>(-100 - c - 10 * r);
  return v;
}

// Expects `f` to throw DemError whose message names `path` and contains `reason`.
template <typename F>
void ExpectDemError(F f, const std::string& path, const std::string& reason) {
  try {
    f();
    ADD_FAILURE() << "no error for " << path;
  } catch (const DemError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find(reason), std::string::npos) << m;
  }
}

TEST(GeoTiff, Float32StripsNonSquareWithGeoreferencing) {
  const std::string p = TempDir("tiff_f32") + "/dem.tif";
  TiffSpec s;
  s.cols = 7;
  s.rows = 5;
  s.values = Ramp(7, 5);
  WriteGeoTiff(p, s);
  const Dem d = ReadGeoTiff(p);
  EXPECT_EQ(d.epsg, 32610);
  EXPECT_EQ(d.cols, 7);
  EXPECT_EQ(d.rows, 5);
  // PixelIsArea: the first sample's centre is half a pixel inside the corner.
  EXPECT_DOUBLE_EQ(d.x0, 500005.0);
  EXPECT_DOUBLE_EQ(d.y0, 3999995.0);
  EXPECT_DOUBLE_EQ(d.dx, 10.0);
  EXPECT_DOUBLE_EQ(d.dy, -10.0);
  EXPECT_EQ(d.values, s.values);
  EXPECT_FALSE(d.positive_down);
  // Bilinear between samples: midway between (0,0) = -100 and (1,1) = -111.
  EXPECT_DOUBLE_EQ(d.Sample(500010.0, 3999990.0), -105.5);
}

TEST(GeoTiff, Int16TiledPixelIsPointAndNodata) {
  const std::string p = TempDir("tiff_i16") + "/dem.tif";
  TiffSpec s;
  s.cols = 37;  // not a multiple of the 16-sample tiles
  s.rows = 20;
  s.values = Ramp(37, 20);
  s.values[5] = -9999.0f;
  s.int16 = true;
  s.tiled = true;
  s.pixel_is_point = true;
  s.nodata = "-9999";
  WriteGeoTiff(p, s);
  const Dem d = ReadGeoTiff(p);
  EXPECT_DOUBLE_EQ(d.x0, 500005.0);  // tiepoint already at the sample centre
  EXPECT_EQ(d.NoDataCount(), 1u);
  EXPECT_TRUE(std::isnan(d.At(5, 0)));
  EXPECT_EQ(d.At(36, 19), s.values.back());
  EXPECT_EQ(d.At(17, 3), s.values[3 * 37 + 17]);
}

TEST(GeoTiff, GeographicKey) {
  const std::string p = TempDir("tiff_geo") + "/dem.tif";
  TiffSpec s;
  s.values = Ramp(4, 3);
  s.geographic = true;
  s.epsg = 4326;
  s.corner_x = -122.0;
  s.corner_y = 37.0;
  s.dx = s.dy = 0.001;
  WriteGeoTiff(p, s);
  const Dem d = ReadDem(p);  // dispatch on magic bytes
  EXPECT_EQ(d.epsg, 4326);
  EXPECT_NEAR(d.x0, -121.9995, 1e-12);
}

TEST(GeoTiff, UnreadableFileIsNamed) {
  const std::string p = TempDir("tiff_missing") + "/absent.tif";
  ExpectDemError([&] { ReadGeoTiff(p); }, p, "cannot read as TIFF");
  ExpectDemError([&] { ReadDem(p); }, p, "cannot open");
}

TEST(GeoTiff, NotADemIsNamed) {
  const std::string p = TempDir("tiff_text") + "/notes.tif";
  std::ofstream(p) << "hello, not a raster";
  ExpectDemError([&] { ReadDem(p); }, p, "not a GeoTIFF or NetCDF");
}

TEST(GeoTiff, MissingTiepointIsMissingGeoreferencing) {
  const std::string p = TempDir("tiff_notie") + "/dem.tif";
  TiffSpec s;
  s.values = Ramp(4, 3);
  s.with_tiepoint = false;
  WriteGeoTiff(p, s);
  ExpectDemError([&] { ReadGeoTiff(p); }, p, "missing georeferencing: no ModelTiepointTag (33922)");
}

TEST(GeoTiff, MissingPixelScaleIsMissingGeoreferencing) {
  const std::string p = TempDir("tiff_noscale") + "/dem.tif";
  TiffSpec s;
  s.values = Ramp(4, 3);
  s.with_scale = false;
  WriteGeoTiff(p, s);
  ExpectDemError([&] { ReadGeoTiff(p); }, p, "ModelPixelScaleTag (33550)");
}

TEST(GeoTiff, MissingGeoKeysIsMissingGeoreferencing) {
  const std::string p = TempDir("tiff_nokeys") + "/dem.tif";
  TiffSpec s;
  s.values = Ramp(4, 3);
  s.with_geokeys = false;
  WriteGeoTiff(p, s);
  ExpectDemError([&] { ReadGeoTiff(p); }, p, "ProjectedCSTypeGeoKey (3072)");
  // ... unless the caller states the CRS.
  EXPECT_EQ(ReadGeoTiff(p, {32610}).epsg, 32610);
}

TEST(GeoTiff, UnsupportedProjectionIsNamed) {
  const std::string p = TempDir("tiff_3857") + "/dem.tif";
  TiffSpec s;
  s.values = Ramp(4, 3);
  s.epsg = 3857;  // Web Mercator
  WriteGeoTiff(p, s);
  ExpectDemError([&] { ReadGeoTiff(p); }, p, "unsupported projection EPSG:3857");
}

TEST(GeoTiff, UnsupportedSampleTypeIsNamed) {
  const std::string p = TempDir("tiff_u8") + "/dem.tif";
  TiffSpec s;
  s.values = std::vector<float>(12, 3.0f);
  s.uint8 = true;
  WriteGeoTiff(p, s);
  ExpectDemError([&] { ReadGeoTiff(p); }, p, "unsupported sample type (8-bit");
}

NetcdfSpec XySpec() {
  NetcdfSpec s;
  s.cols = 5;
  s.rows = 3;
  s.values = Ramp(5, 3);
  s.x = {600000, 600020, 600040, 600060, 600080};
  s.y = {4070000, 4070020, 4070040};
  return s;
}

TEST(Netcdf, XyGridWithGridMappingAndFill) {
  const std::string p = TempDir("nc_xy") + "/dem.grd";
  NetcdfSpec s = XySpec();
  s.values[7] = std::nanf("");
  WriteNetcdf(p, s);
  const Dem d = ReadDem(p);
  EXPECT_EQ(d.epsg, 32610);
  EXPECT_EQ(d.cols, 5);
  EXPECT_EQ(d.rows, 3);
  EXPECT_DOUBLE_EQ(d.x0, 600000.0);
  EXPECT_DOUBLE_EQ(d.dy, 20.0);  // south-up as stored: rows in increasing y
  EXPECT_EQ(d.NoDataCount(), 1u);
  EXPECT_TRUE(std::isnan(d.At(2, 1)));
  EXPECT_EQ(d.At(4, 2), s.values[14]);
}

TEST(Netcdf, LonLatDepthVariable) {
  const std::string p = TempDir("nc_ll") + "/dem.nc";
  NetcdfSpec s = XySpec();
  s.lonlat = true;
  s.zname = "depth";
  s.x = {-122.0, -121.99, -121.98, -121.97, -121.96};
  s.y = {36.7, 36.71, 36.72};
  WriteNetcdf(p, s);
  const Dem d = ReadNetcdfGrid(p);
  EXPECT_EQ(d.epsg, 4326);
  EXPECT_TRUE(d.positive_down);
}

TEST(Netcdf, XyWithoutCrsIsMissingGeoreferencing) {
  const std::string p = TempDir("nc_nocrs") + "/dem.grd";
  NetcdfSpec s = XySpec();
  s.epsg_code = "";
  WriteNetcdf(p, s);
  ExpectDemError([&] { ReadNetcdfGrid(p); }, p, "missing georeferencing: x/y coordinates but no CRS");
  EXPECT_EQ(ReadNetcdfGrid(p, {32611}).epsg, 32611);
}

TEST(Netcdf, UnsupportedProjectionIsNamed) {
  const std::string p = TempDir("nc_3857") + "/dem.grd";
  NetcdfSpec s = XySpec();
  s.epsg_code = "EPSG:3857";
  WriteNetcdf(p, s);
  ExpectDemError([&] { ReadNetcdfGrid(p); }, p, "unsupported projection");
}

TEST(Netcdf, NonUniformAxisIsRejected) {
  const std::string p = TempDir("nc_nonuniform") + "/dem.grd";
  NetcdfSpec s = XySpec();
  s.x[2] = 600031;
  WriteNetcdf(p, s);
  ExpectDemError([&] { ReadNetcdfGrid(p); }, p, "not uniformly spaced");
}

TEST(Netcdf, NoElevationVariableIsNamed) {
  const std::string p = TempDir("nc_noz") + "/dem.grd";
  NetcdfSpec s = XySpec();
  s.zname = "temperature";
  WriteNetcdf(p, s);
  ExpectDemError([&] { ReadNetcdfGrid(p); }, p, "no z, elevation or depth variable");
}

}  // namespace
}  // namespace shoal::world
