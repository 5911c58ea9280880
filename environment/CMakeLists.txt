# environment/: ocean data (grid, loaders, binary format, interpolation, cells)
# and the shoal-environment tool. Pure core: no LCM here.
shoal_add_library(shoal_environment
  SOURCES src/grid.cpp src/interpolation.cpp src/csv_loader.cpp src/netcdf_loader.cpp
          src/binary_format.cpp src/loaders.cpp src/cli.cpp
  DEPS shoal_world Eigen3::Eigen
  PRIVATE_DEPS Shoal::netcdf)

# The LCM side: the server node (EnvironmentNode, `shoal-environment serve`)
# and the vehicle's client (EnvClient), over the messages in protocol.hpp.
shoal_add_library(shoal_environment_node
  SOURCES src/protocol.cpp src/environment_node.cpp src/env_client.cpp src/served_world.cpp src/serve.cpp
  DEPS shoal_environment shoal_runtime shoal_tile_server)

shoal_add_executable(shoal-environment SOURCES src/main.cpp DEPS shoal_environment_node)

shoal_add_benchmark(shoal_bench_environment SOURCES bench/environment_bench.cpp DEPS shoal_environment)
shoal_add_benchmark(shoal_bench_environment_server SOURCES bench/server_bench.cpp DEPS shoal_environment_node)
