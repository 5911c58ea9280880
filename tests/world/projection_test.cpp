// PROJ-based projections of input data against reference values.
#include <gtest/gtest.h>

#include <cmath>

#include "shoal/world/geodesy.hpp"
#include "shoal/world/projection.hpp"

namespace shoal::world {
namespace {

constexpr double kPi = 3.14159265358979323846;

// WGS84 meridian arc length from the equator to latitude phi, by Simpson's
// rule on dM/dphi = a (1 - e^2) / (1 - e^2 sin^2 phi)^1.5 (independent of PROJ;
// 20000 intervals put the quadrature error far below a micrometre).
double MeridianArc(double lat_deg) {
  const double e2 = kWgs84F * (2.0 - kWgs84F);
  auto f = [&](double p) { return kWgs84A_m * (1.0 - e2) / std::pow(1.0 - e2 * std::sin(p) * std::sin(p), 1.5); };
  const int n = 20000;
  const double b = lat_deg * kPi / 180.0, h = b / n;
  double s = f(0.0) + f(b);
  for (int i = 1; i < n; ++i) s += f(i * h) * (i % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

TEST(Projection, UtmCentralMeridianAtEquatorIsFalseEasting) {
  // Zone 10's central meridian is 123 W: (0, -123) -> (500000, 0) by definition.
  const Projection utm(32610);
  double x = 0, y = 0;
  utm.FromLatLon(0.0, -123.0, &x, &y);
  EXPECT_NEAR(x, 500000.0, 1e-6);
  EXPECT_NEAR(y, 0.0, 1e-6);
}

TEST(Projection, UtmNorthingOnCentralMeridianIsScaledMeridianArc) {
  // On the central meridian, UTM northing = k0 * M(phi), k0 = 0.9996.
  // Tolerance 1 mm: PROJ's Poder/Engsager series is accurate to ~5 nm here.
  const Projection utm(32610);
  for (double lat : {10.0, 36.8, 45.0, 70.0}) {
    double x = 0, y = 0;
    utm.FromLatLon(lat, -123.0, &x, &y);
    EXPECT_NEAR(x, 500000.0, 1e-6) << lat;
    EXPECT_NEAR(y, 0.9996 * MeridianArc(lat), 1e-3) << lat;
  }
}

TEST(Projection, UtmKnownPointCnTower) {
  // CN Tower, 43 38'33.24"N 79 23'13.7"W: UTM 17T 630084 E, 4833438 N
  // (published to the metre; tolerance 1 m for that rounding).
  const Projection utm(32617);
  double x = 0, y = 0;
  utm.FromLatLon(43.0 + 38.0 / 60 + 33.24 / 3600, -(79.0 + 23.0 / 60 + 13.7 / 3600), &x, &y);
  EXPECT_NEAR(x, 630084.0, 1.0);
  EXPECT_NEAR(y, 4833438.0, 1.0);
}

TEST(Projection, UtmSouthHasFalseNorthing) {
  const Projection utm(32733);  // zone 33S, central meridian 15 E
  double x = 0, y = 0;
  utm.FromLatLon(-45.0, 15.0, &x, &y);
  EXPECT_NEAR(x, 500000.0, 1e-6);
  EXPECT_NEAR(y, 10000000.0 - 0.9996 * MeridianArc(45.0), 1e-3);
}

TEST(Projection, RoundTripIsSubMillimetreAcrossAZone) {
  // 1e-9 deg ~ 0.1 mm: the inverse series is accurate far below that.
  const Projection utm(32610);
  for (double lat : {30.0, 36.7, 48.0}) {
    for (double lon : {-126.0, -123.3, -120.0}) {
      double x = 0, y = 0, la = 0, lo = 0;
      utm.FromLatLon(lat, lon, &x, &y);
      utm.ToLatLon(x, y, &la, &lo);
      EXPECT_NEAR(la, lat, 1e-9);
      EXPECT_NEAR(lo, lon, 1e-9);
    }
  }
}

TEST(Projection, GeographicIsLonLatIdentity) {
  const Projection geo(4326);
  double x = 0, y = 0;
  geo.FromLatLon(36.8, -121.9, &x, &y);
  EXPECT_DOUBLE_EQ(x, -121.9);
  EXPECT_DOUBLE_EQ(y, 36.8);
}

TEST(Projection, UnsupportedEpsgIsRejectedNamingIt) {
  try {
    Projection p(3857, "some.tif");
    FAIL() << "EPSG:3857 accepted";
  } catch (const ProjectionError& e) {
    EXPECT_NE(std::string(e.what()).find("some.tif"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("EPSG:3857"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace shoal::world
