#include <cstring>
#include <fstream>

#include "shoal/environment/binary_format.hpp"
#include "shoal/environment/loaders.hpp"

namespace shoal::environment {

DataFormat DetectFormat(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw EnvironmentError(path + ": cannot open ocean-data file");
  char head[8] = {0};
  in.read(head, sizeof head);
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got >= 8 && std::memcmp(head, kBinaryMagic, 8) == 0) return DataFormat::kShoalBinary;
  if (got >= 4 && std::memcmp(head, "CDF", 3) == 0 && (head[3] == 1 || head[3] == 2 || head[3] == 5)) {
    return DataFormat::kNetcdf;
  }
  if (got >= 8 && std::memcmp(head, "\x89HDF\r\n\x1a\n", 8) == 0) return DataFormat::kNetcdf;
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0) return DataFormat::kLrauvCsv;
  throw EnvironmentError(path + ": unrecognised ocean-data format (expected an LRAUV .csv, a NetCDF file or a "
                                "Shoal environment binary)");
}

Grid LoadOceanData(const std::string& path) {
  switch (DetectFormat(path)) {
    case DataFormat::kLrauvCsv: return LoadLrauvCsv(path);
    case DataFormat::kNetcdf: return LoadNetcdf(path);
    case DataFormat::kShoalBinary: return MapBinary(path);
  }
  throw EnvironmentError(path + ": unrecognised ocean-data format");
}

}  // namespace shoal::environment
