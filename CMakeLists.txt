cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(SHOAL_SANITIZE "" CACHE STRING "Sanitizer build: address | undefined | thread | (empty)")
set(SHOAL_DATA_DIR "${CMAKE_SOURCE_DIR}/data")   # the ocean data and fixtures shipped with Shoal

include(cmake/ShoalDeps.cmake)
include(cmake/ShoalHelpers.cmake)

enable_testing()

# Bottom layer first: dependencies point one way (docs/ARCHITECTURE.md, layers).
add_subdirectory(lcmtypes)
add_subdirectory(world)
add_subdirectory(codec)          # LCM message <-> in-process struct, one codec per message
add_subdirectory(orchestrator)   # runtime (bottom) and launcher (top) targets
add_subdirectory(environment)
if(EXISTS ${CMAKE_SOURCE_DIR}/environment/tiles/CMakeLists.txt)
  add_subdirectory(environment/tiles)    # bathymetry tiles over LCM
endif()
add_subdirectory(acoustics)
add_subdirectory(vehicle)
add_subdirectory(vehicle/node)           # the vehicle node: VehicleSim on the time protocol
if(EXISTS ${CMAKE_SOURCE_DIR}/vehicle/controller/CMakeLists.txt)
  add_subdirectory(vehicle/controller)   # the reference controller (an external LCM client)
endif()
add_subdirectory(orchestrator/viewer)   # run data, `shoal view`
add_subdirectory(orchestrator/plot)     # PNG figures, `shoal plot`
add_subdirectory(orchestrator/launcher)
add_subdirectory(orchestrator/sweep)      # shoal sweep: Monte Carlo campaigns (docs/SWEEP.md)
add_subdirectory(orchestrator/replay)     # shoal replay / shoal resim (docs/REPLAY.md)
add_subdirectory(tests)
