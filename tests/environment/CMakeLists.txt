shoal_add_test(environment_test LABEL unit
  SOURCES csv_loader_test.cpp interpolation_test.cpp binary_netcdf_test.cpp
  DEPS shoal_environment Shoal::netcdf)
# The server protocol over memq://: messages, server, client, bad input.
shoal_add_test(environment_server_test LABEL unit
  SOURCES server_test.cpp
  DEPS shoal_environment_node)
# A real vehicle node served by a real environment node under the orchestrator (memq://).
shoal_add_test(environment_served_vehicle_test LABEL integration
  SOURCES served_vehicle_test.cpp
  DEPS shoal_environment_node shoal_vehicle_node shoal_orchestrator)
add_dependencies(environment_server_test shoal-environment)
