shoal_add_test(environment_test LABEL unit
  SOURCES csv_loader_test.cpp interpolation_test.cpp binary_netcdf_test.cpp
  DEPS shoal_environment Shoal::netcdf)
