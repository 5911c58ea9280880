# vehicle/controller/: the reference controller (an external LCM client of a
# vehicle: STATE in, COMMAND out). Pure core (loops, navigation, behaviours,
# missions), config loader, LCM node, the shoal-controller process, and a
# minimal C controller showing the protocol in another language.
# shoal_controller_core: everything but the LCM node (no LCM: its config
# code reads YAML through shoal_config); shoal_controller: the node.
shoal_add_library(shoal_controller_core
  SOURCES src/loops.cpp src/navigation.cpp src/behaviours.cpp src/missions.cpp src/core.cpp src/config.cpp
  DEPS shoal_config shoal_world Eigen3::Eigen)
shoal_add_library(shoal_controller
  SOURCES src/node.cpp
  DEPS shoal_controller_core shoal_runtime shoal_codec)

shoal_add_executable(shoal-controller SOURCES tools/controller_main.cpp DEPS shoal_controller)

# The C example: only the lcm-gen C bindings, liblcm and the port map (ports.h, plain C).
add_executable(shoal-c-controller examples/c_controller.c)
target_link_libraries(shoal-c-controller PRIVATE shoal_lcmtypes_c PkgConfig::LCM m)
target_include_directories(shoal-c-controller PRIVATE ${CMAKE_SOURCE_DIR}/world/include ${CMAKE_SOURCE_DIR}/orchestrator/include)
target_compile_options(shoal-c-controller PRIVATE -Wall -Wextra -Wshadow -Wconversion)
set_target_properties(shoal-c-controller PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin C_STANDARD 99)

shoal_add_benchmark(shoal_bench_controller SOURCES bench/controller_bench.cpp DEPS shoal_controller)

# Closed-loop tuning checks against the real vehicle physics (a tool, not a test).
if(TARGET shoal_vehicle)
  shoal_add_executable(shoal-controller-tune SOURCES tools/tune_main.cpp DEPS shoal_controller_core shoal_vehicle)
  target_compile_definitions(shoal-controller-tune PRIVATE SHOAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
