#pragma once
// The GeoTIFF and GDAL private TIFF tags, registered with libtiff so they can
// be read and written (libtiff itself knows none of them).
#include <cstdint>

namespace shoal::world {

inline constexpr uint32_t kTagModelPixelScale = 33550;     // 3 doubles (Sx, Sy, Sz)
inline constexpr uint32_t kTagModelTiepoint = 33922;       // 6*n doubles (I, J, K, X, Y, Z)
inline constexpr uint32_t kTagModelTransformation = 34264; // 16 doubles (not supported)
inline constexpr uint32_t kTagGeoKeyDirectory = 34735;     // shorts: header + 4 per key
inline constexpr uint32_t kTagGdalNodata = 42113;          // ASCII no-data value

// Installs a libtiff tag extender (once per process, chaining any previous
// one). Call before TIFFOpen; ReadGeoTiff does.
void RegisterGeoTiffTags();

}  // namespace shoal::world
