shoal_add_test(world_geodesy_test LABEL unit SOURCES geodesy_test.cpp random_test.cpp flat_frame_proj_test.cpp
  DEPS shoal_world Shoal::proj)
shoal_add_test(world_bathymetry_test LABEL unit
  SOURCES bathy_fixtures.cpp projection_test.cpp dem_reader_test.cpp tiler_test.cpp tiled_seabed_test.cpp
          tile_transfer_test.cpp
  DEPS shoal_bathymetry Shoal::proj TIFF::TIFF Shoal::netcdf)
# One test per source file of the tile store (world/tile_format.hpp, world/tile_cache.hpp).
shoal_add_test(tile_format_test LABEL unit SOURCES tile_format_test.cpp DEPS shoal_bathymetry)
shoal_add_test(tile_cache_test LABEL unit SOURCES tile_cache_test.cpp DEPS shoal_bathymetry)
shoal_add_test(recent_test LABEL unit SOURCES recent_test.cpp DEPS shoal_world)
