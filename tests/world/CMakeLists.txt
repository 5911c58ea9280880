shoal_add_test(world_geodesy_test LABEL unit SOURCES geodesy_test.cpp random_test.cpp DEPS shoal_world)
