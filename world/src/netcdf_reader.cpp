// NetCDF grid DEM reader (GMT .grd v4+ and CF); see dem.hpp.
#include <netcdf.h>

#include <cmath>
#include <cstdlib>

#include "shoal/world/dem.hpp"

namespace shoal::world {
namespace {

struct NcFile {
  int id{-1};
  ~NcFile() {
    if (id >= 0) nc_close(id);
  }
};

void Check(int status, const std::string& path, const std::string& what) {
  if (status != NC_NOERR) throw DemError(path + ": " + what + ": " + nc_strerror(status));
}

int FindVar(int nc, std::initializer_list<const char*> names, std::string* found) {
  for (const char* n : names) {
    int id = -1;
    if (nc_inq_varid(nc, n, &id) == NC_NOERR) {
      *found = n;
      return id;
    }
  }
  return -1;
}

std::string TextAttribute(int nc, int var, const char* name) {
  std::size_t len = 0;
  nc_type type{};
  if (nc_inq_att(nc, var, name, &type, &len) != NC_NOERR || type != NC_CHAR) return "";
  std::string s(len, '\0');
  nc_get_att_text(nc, var, name, s.data());
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

bool DoubleAttribute(int nc, int var, const char* name, double* value) {
  std::size_t len = 0;
  nc_type type{};
  if (nc_inq_att(nc, var, name, &type, &len) != NC_NOERR || len < 1 || type == NC_CHAR) return false;
  return nc_get_att_double(nc, var, name, value) == NC_NOERR;
}

// Reads a 1-D coordinate variable, checks it is uniform, returns first + step.
void ReadAxis(int nc, int var, const std::string& path, const std::string& name, int* dim, int* count,
              double* first, double* step) {
  int ndims = 0;
  Check(nc_inq_varndims(nc, var, &ndims), path, "coordinate " + name);
  if (ndims != 1) throw DemError(path + ": coordinate variable '" + name + "' is not 1-D");
  Check(nc_inq_vardimid(nc, var, dim), path, "coordinate " + name);
  std::size_t len = 0;
  Check(nc_inq_dimlen(nc, *dim, &len), path, "coordinate " + name);
  if (len < 2) throw DemError(path + ": coordinate '" + name + "' has fewer than 2 values");
  std::vector<double> v(len);
  Check(nc_get_var_double(nc, var, v.data()), path, "reading coordinate " + name);
  *count = static_cast<int>(len);
  *first = v[0];
  *step = (v[len - 1] - v[0]) / static_cast<double>(len - 1);
  for (std::size_t i = 1; i < len; ++i) {
    const double expected = v[0] + *step * static_cast<double>(i);
    if (std::abs(v[i] - expected) > 1e-6 * std::abs(*step)) {
      throw DemError(path + ": coordinate '" + name + "' is not uniformly spaced (index " + std::to_string(i) +
                     "); only regular grids are supported");
    }
  }
  if (*step == 0.0) throw DemError(path + ": coordinate '" + name + "' has zero spacing");
}

int EpsgFromText(const std::string& s) {
  const auto p = s.find("EPSG:");
  if (p == std::string::npos) return 0;
  return std::atoi(s.c_str() + p + 5);
}

}  // namespace

Dem ReadNetcdfGrid(const std::string& path, const DemReadOptions& options) {
  NcFile f;
  Check(nc_open(path.c_str(), NC_NOWRITE, &f.id), path, "cannot open as NetCDF");
  Dem dem;
  dem.source = path;

  std::string xname, yname, zname;
  int xvar = FindVar(f.id, {"x", "lon", "longitude"}, &xname);
  int yvar = FindVar(f.id, {"y", "lat", "latitude"}, &yname);
  if (xvar < 0 || yvar < 0) {
    throw DemError(path + ": missing georeferencing: no x/y or lon/lat coordinate variables");
  }
  const bool geographic = xname != "x";
  if ((yname == "y") == geographic) {
    throw DemError(path + ": mixed coordinate variables '" + xname + "' and '" + yname + "'");
  }
  const int zvar = FindVar(f.id, {"z", "elevation", "depth", "Band1"}, &zname);
  if (zvar < 0) throw DemError(path + ": no z, elevation or depth variable");

  int xdim = -1, ydim = -1;
  ReadAxis(f.id, xvar, path, xname, &xdim, &dem.cols, &dem.x0, &dem.dx);
  ReadAxis(f.id, yvar, path, yname, &ydim, &dem.rows, &dem.y0, &dem.dy);

  int ndims = 0;
  int dims[NC_MAX_VAR_DIMS];
  Check(nc_inq_varndims(f.id, zvar, &ndims), path, "variable " + zname);
  if (ndims != 2) throw DemError(path + ": variable '" + zname + "' is not 2-D");
  Check(nc_inq_vardimid(f.id, zvar, dims), path, "variable " + zname);
  const bool row_major_y = dims[0] == ydim && dims[1] == xdim;
  const bool row_major_x = dims[0] == xdim && dims[1] == ydim;
  if (!row_major_y && !row_major_x) {
    throw DemError(path + ": variable '" + zname + "' is not defined on (" + yname + ", " + xname + ")");
  }
  std::vector<float> raw(static_cast<std::size_t>(dem.cols) * dem.rows);
  Check(nc_get_var_float(f.id, zvar, raw.data()), path, "reading " + zname);

  double fill = 0.0, missing = 0.0, scale = 1.0, offset = 0.0;
  const bool has_fill = DoubleAttribute(f.id, zvar, "_FillValue", &fill);
  const bool has_missing = DoubleAttribute(f.id, zvar, "missing_value", &missing);
  DoubleAttribute(f.id, zvar, "scale_factor", &scale);
  DoubleAttribute(f.id, zvar, "add_offset", &offset);
  const float ffill = static_cast<float>(fill), fmissing = static_cast<float>(missing);
  dem.values.resize(raw.size());
  for (int r = 0; r < dem.rows; ++r) {
    for (int c = 0; c < dem.cols; ++c) {
      const float v = row_major_y ? raw[static_cast<std::size_t>(r) * dem.cols + c]
                                  : raw[static_cast<std::size_t>(c) * dem.rows + r];
      const bool nodata = std::isnan(v) || (has_fill && v == ffill) || (has_missing && v == fmissing);
      dem.values[static_cast<std::size_t>(r) * dem.cols + c] =
          nodata ? std::nanf("") : static_cast<float>(v * scale + offset);
    }
  }
  dem.positive_down = zname == "depth" || TextAttribute(f.id, zvar, "positive") == "down";

  if (geographic) {
    dem.epsg = 4326;
  } else {
    const std::string mapping = TextAttribute(f.id, zvar, "grid_mapping");
    int mvar = -1;
    if (!mapping.empty() && nc_inq_varid(f.id, mapping.c_str(), &mvar) == NC_NOERR) {
      dem.epsg = EpsgFromText(TextAttribute(f.id, mvar, "epsg_code"));
      if (dem.epsg == 0) dem.epsg = EpsgFromText(TextAttribute(f.id, mvar, "crs_wkt"));
    }
    if (dem.epsg == 0) dem.epsg = options.epsg;
    if (dem.epsg == 0) {
      throw DemError(path + ": missing georeferencing: x/y coordinates but no CRS (no grid_mapping variable "
                     "with epsg_code \"EPSG:n\"; pass the EPSG code explicitly)");
    }
  }
  dem.Validate();
  return dem;
}

}  // namespace shoal::world
