#include "shoal/world/geotiff_tags.hpp"

#include <tiffio.h>

#include <mutex>

namespace shoal::world {
namespace {

TIFFExtendProc g_previous_extender = nullptr;

// Count conventions as in libgeotiff: TIFF_VARIABLE with a uint16 count.
const TIFFFieldInfo kFields[] = {
    {kTagModelPixelScale, -1, -1, TIFF_DOUBLE, FIELD_CUSTOM, 1, 1, const_cast<char*>("ModelPixelScaleTag")},
    {kTagModelTiepoint, -1, -1, TIFF_DOUBLE, FIELD_CUSTOM, 1, 1, const_cast<char*>("ModelTiepointTag")},
    {kTagModelTransformation, -1, -1, TIFF_DOUBLE, FIELD_CUSTOM, 1, 1,
     const_cast<char*>("ModelTransformationTag")},
    {kTagGeoKeyDirectory, -1, -1, TIFF_SHORT, FIELD_CUSTOM, 1, 1, const_cast<char*>("GeoKeyDirectoryTag")},
    {kTagGdalNodata, -1, -1, TIFF_ASCII, FIELD_CUSTOM, 1, 0, const_cast<char*>("GDALNoDataTag")},
};

void Extender(TIFF* tif) {
  TIFFMergeFieldInfo(tif, kFields, sizeof(kFields) / sizeof(kFields[0]));
  if (g_previous_extender) g_previous_extender(tif);
}

}  // namespace

void RegisterGeoTiffTags() {
  static std::once_flag once;
  std::call_once(once, [] { g_previous_extender = TIFFSetTagExtender(Extender); });
}

}  // namespace shoal::world
