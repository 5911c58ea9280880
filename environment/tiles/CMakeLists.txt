# environment/tiles: bathymetry tiles over LCM (the environment server's side).
# The requesting side's bookkeeping is pure (world/tile_transfer.hpp) and bound
# to the wire in the vehicle node.
shoal_add_library(shoal_tile_server
  SOURCES src/tile_server.cpp src/tile_wire.cpp
  DEPS shoal_bathymetry shoal_runtime shoal_lcmtypes)

