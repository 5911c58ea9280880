# A vehicle over real-format bathymetry: GeoTIFF -> `shoal tiles build` ->
# scenario -> vehicle node under the orchestrator (files and over LCM), and
# seabed contact on tiles and slopes.
shoal_add_test(seabed_scenario_test LABEL integration
  SOURCES seabed_scenario_test.cpp ../world/bathy_fixtures.cpp
  DEPS shoal_vehicle_node shoal_orchestrator shoal_tile_server shoal_bathymetry Shoal::proj TIFF::TIFF Shoal::netcdf)
shoal_add_test(seabed_contact_test LABEL integration
  SOURCES contact_test.cpp ../world/bathy_fixtures.cpp
  DEPS shoal_vehicle shoal_bathymetry Shoal::proj TIFF::TIFF Shoal::netcdf)
