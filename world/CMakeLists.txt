# world/: geodesy, deterministic random numbers, world config, bathymetry tiles.
shoal_add_library(shoal_world
  SOURCES src/geodesy.cpp src/random.cpp
  DEPS Eigen3::Eigen)
