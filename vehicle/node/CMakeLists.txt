# vehicle/node: the vehicle node (time protocol adapter around VehicleSim) and shoal-vehicle.
shoal_add_library(shoal_vehicle_node
  SOURCES src/vehicle_spec.cpp src/vehicle_node.cpp src/water_factory.cpp
  DEPS shoal_vehicle shoal_runtime shoal_bathymetry shoal_environment_client shoal_tile_wire shoal_codec)
shoal_add_executable(shoal-vehicle SOURCES src/vehicle_main.cpp DEPS shoal_vehicle_node)
