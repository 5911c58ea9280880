// GeoTIFF DEM reader over libtiff (see dem.hpp for the supported subset).
#include <tiffio.h>

#include <cmath>
#include <cstdarg>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "shoal/world/dem.hpp"
#include "shoal/world/geotiff_tags.hpp"

namespace shoal::world {
namespace {

int CollectError(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  auto* msg = static_cast<std::string*>(user);
  if (msg->empty()) *msg = std::string(module ? module : "libtiff") + ": " + buf;
  return 1;
}
int IgnoreWarning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

struct TiffCloser {
  void operator()(TIFF* t) const { TIFFClose(t); }
};

struct GeoKeys {
  int model_type{0};   // 1024: 1 projected, 2 geographic
  int raster_type{1};  // 1025: 1 PixelIsArea (default), 2 PixelIsPoint
  int geographic{0};   // 2048
  int projected{0};    // 3072
};

GeoKeys ParseGeoKeys(const std::string& path, const uint16_t* dir, uint32_t count) {
  if (count < 4) throw DemError(path + ": GeoKeyDirectoryTag (34735) is truncated");
  const uint32_t n = dir[3];
  if (count < 4 + 4 * n) throw DemError(path + ": GeoKeyDirectoryTag (34735) lists more keys than it holds");
  GeoKeys keys;
  for (uint32_t k = 0; k < n; ++k) {
    const uint16_t* e = dir + 4 + 4 * k;
    if (e[1] != 0) continue;  // value stored in another tag: none of the keys we need
    switch (e[0]) {
      case 1024: keys.model_type = e[3]; break;
      case 1025: keys.raster_type = e[3]; break;
      case 2048: keys.geographic = e[3]; break;
      case 3072: keys.projected = e[3]; break;
      default: break;
    }
  }
  return keys;
}

void ReadSamples(const std::string& path, TIFF* tif, int cols, int rows, int bits, int format, Dem* dem) {
  const bool is_float = format == SAMPLEFORMAT_IEEEFP && bits == 32;
  const bool is_int16 = format == SAMPLEFORMAT_INT && bits == 16;
  if (!is_float && !is_int16) {
    throw DemError(path + ": unsupported sample type (" + std::to_string(bits) + "-bit, SampleFormat " +
                   std::to_string(format) + "); float32 or int16 are supported");
  }
  const int bytes = bits / 8;
  auto convert = [&](const unsigned char* src, float* dst, int n) {
    for (int i = 0; i < n; ++i) {
      if (is_float) {
        std::memcpy(&dst[i], src + i * 4, 4);
      } else {
        int16_t v;
        std::memcpy(&v, src + i * 2, 2);
        dst[i] = static_cast<float>(v);
      }
    }
  };
  dem->values.assign(static_cast<std::size_t>(cols) * rows, 0.0f);
  if (TIFFIsTiled(tif)) {
    uint32_t tw = 0, th = 0;
    TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw);
    TIFFGetField(tif, TIFFTAG_TILELENGTH, &th);
    std::vector<unsigned char> buf(static_cast<std::size_t>(TIFFTileSize(tif)));
    for (uint32_t ty = 0; ty < static_cast<uint32_t>(rows); ty += th) {
      for (uint32_t tx = 0; tx < static_cast<uint32_t>(cols); tx += tw) {
        const ttile_t t = TIFFComputeTile(tif, tx, ty, 0, 0);
        if (TIFFReadEncodedTile(tif, t, buf.data(), static_cast<tmsize_t>(buf.size())) < 0) {
          throw DemError(path + ": cannot decode tile " + std::to_string(t));
        }
        const int w = std::min<int>(static_cast<int>(tw), cols - static_cast<int>(tx));
        const int h = std::min<int>(static_cast<int>(th), rows - static_cast<int>(ty));
        for (int r = 0; r < h; ++r) {
          convert(buf.data() + static_cast<std::size_t>(r) * tw * bytes,
                  &dem->values[(static_cast<std::size_t>(ty) + r) * cols + tx], w);
        }
      }
    }
  } else {
    uint32_t rps = 0;
    if (!TIFFGetField(tif, TIFFTAG_ROWSPERSTRIP, &rps) || rps == 0 || rps > static_cast<uint32_t>(rows)) {
      rps = static_cast<uint32_t>(rows);
    }
    std::vector<unsigned char> buf(static_cast<std::size_t>(TIFFStripSize(tif)));
    for (uint32_t r0 = 0; r0 < static_cast<uint32_t>(rows); r0 += rps) {
      const tstrip_t s = TIFFComputeStrip(tif, r0, 0);
      const tmsize_t got = TIFFReadEncodedStrip(tif, s, buf.data(), static_cast<tmsize_t>(buf.size()));
      const int h = std::min<int>(static_cast<int>(rps), rows - static_cast<int>(r0));
      if (got < static_cast<tmsize_t>(h) * cols * bytes) throw DemError(path + ": cannot decode strip " + std::to_string(s));
      convert(buf.data(), &dem->values[static_cast<std::size_t>(r0) * cols], h * cols);
    }
  }
}

}  // namespace

Dem ReadGeoTiff(const std::string& path, const DemReadOptions& options) {
  RegisterGeoTiffTags();
  std::string error;
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(opts, CollectError, &error);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, IgnoreWarning, nullptr);
  std::unique_ptr<TIFF, TiffCloser> tif(TIFFOpenExt(path.c_str(), "r", opts));
  TIFFOpenOptionsFree(opts);
  if (!tif) throw DemError(path + ": cannot read as TIFF" + (error.empty() ? "" : " (" + error + ")"));

  Dem dem;
  dem.source = path;
  uint32_t w = 0, h = 0;
  uint16_t spp = 1, bits = 0, format = SAMPLEFORMAT_UINT;
  TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &h);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  if (spp != 1) throw DemError(path + ": " + std::to_string(spp) + " samples per pixel; a DEM has one band");
  if (w < 2 || h < 2 || w > (1u << 20) || h > (1u << 20)) {
    throw DemError(path + ": raster of " + std::to_string(w) + " x " + std::to_string(h) + " is not a usable DEM");
  }
  dem.cols = static_cast<int>(w);
  dem.rows = static_cast<int>(h);

  // Georeferencing.
  uint16_t n_scale = 0, n_tie = 0, n_keys = 0;
  double* scale = nullptr;
  double* tie = nullptr;
  uint16_t* keys = nullptr;
  const bool has_scale = TIFFGetField(tif.get(), kTagModelPixelScale, &n_scale, &scale) && n_scale >= 2;
  const bool has_tie = TIFFGetField(tif.get(), kTagModelTiepoint, &n_tie, &tie) && n_tie >= 6;
  if (!has_scale || !has_tie) {
    uint16_t n_tr = 0;
    double* tr = nullptr;
    if (TIFFGetField(tif.get(), kTagModelTransformation, &n_tr, &tr)) {
      throw DemError(path + ": georeferencing by ModelTransformationTag (34264) is not supported; "
                     "need ModelTiepointTag (33922) + ModelPixelScaleTag (33550)");
    }
    throw DemError(path + ": missing georeferencing: no " +
                   std::string(!has_tie ? "ModelTiepointTag (33922)" : "ModelPixelScaleTag (33550)"));
  }
  GeoKeys gk;
  if (TIFFGetField(tif.get(), kTagGeoKeyDirectory, &n_keys, &keys)) {
    gk = ParseGeoKeys(path, keys, n_keys);
  }
  if (gk.model_type == 1 || (gk.model_type == 0 && gk.projected != 0)) {
    dem.epsg = gk.projected;
  } else if (gk.model_type == 2 || (gk.model_type == 0 && gk.geographic != 0)) {
    dem.epsg = gk.geographic;
  }
  if (dem.epsg == 0) dem.epsg = options.epsg;
  if (dem.epsg == 0) {
    throw DemError(path + ": missing georeferencing: GeoKeyDirectoryTag (34735) gives no "
                   "ProjectedCSTypeGeoKey (3072) or GeographicTypeGeoKey (2048)");
  }
  if (dem.epsg == 32767) {
    throw DemError(path + ": unsupported projection: user-defined CRS (GeoKey value 32767); "
                   "supported: EPSG:4326 and WGS 84 UTM zones EPSG:326xx/327xx");
  }
  // Raster space (i, j) maps to model (X + (i - I) Sx, Y - (j - J) Sy). With
  // PixelIsArea a pixel's centre is at raster (c + 0.5, r + 0.5).
  const double centre = gk.raster_type == 2 ? 0.0 : 0.5;
  dem.dx = scale[0];
  dem.dy = -scale[1];
  dem.x0 = tie[3] + (centre - tie[0]) * scale[0];
  dem.y0 = tie[4] - (centre - tie[1]) * scale[1];

  ReadSamples(path, tif.get(), dem.cols, dem.rows, bits, format, &dem);

  char* nodata_text = nullptr;
  if (TIFFGetField(tif.get(), kTagGdalNodata, &nodata_text) && nodata_text) {
    char* end = nullptr;
    const double nodata = std::strtod(nodata_text, &end);
    if (end == nodata_text) throw DemError(path + ": GDAL_NODATA (42113) '" + nodata_text + "' is not a number");
    if (!std::isnan(nodata)) {
      const float nd = static_cast<float>(nodata);
      for (float& v : dem.values) {
        if (v == nd) v = std::nanf("");
      }
    }
  }
  dem.Validate();
  return dem;
}

}  // namespace shoal::world
