# lcm-gen turns every lcmtypes/*.lcm into C++ headers in the build tree
# (and C sources for the example C controller). Nothing generated is committed.
file(GLOB SHOAL_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(gen_cpp ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(gen_c ${CMAKE_CURRENT_BINARY_DIR}/c)
set(cpp_headers "")
set(c_sources "")
foreach(f ${SHOAL_LCM_FILES})
  get_filename_component(stem ${f} NAME_WE)
  list(APPEND cpp_headers ${gen_cpp}/shoal/${stem}.hpp)
  list(APPEND c_sources ${gen_c}/shoal_${stem}.c)
endforeach()
add_custom_command(
  OUTPUT ${cpp_headers} ${c_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_cpp} ${gen_c}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${gen_cpp} ${SHOAL_LCM_FILES}
  COMMAND ${LCM_GEN} --c --c-cpath ${gen_c} --c-hpath ${gen_c} ${SHOAL_LCM_FILES}
  DEPENDS ${SHOAL_LCM_FILES}
  COMMENT "lcm-gen: ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm"
  VERBATIM)
add_custom_target(shoal_lcmtypes_gen DEPENDS ${cpp_headers} ${c_sources})

add_library(shoal_lcmtypes INTERFACE)
add_dependencies(shoal_lcmtypes shoal_lcmtypes_gen)
target_include_directories(shoal_lcmtypes SYSTEM INTERFACE ${gen_cpp})
target_link_libraries(shoal_lcmtypes INTERFACE PkgConfig::LCM)
add_library(Shoal::lcmtypes ALIAS shoal_lcmtypes)

# C bindings, for the example C controller (docs/PROTOCOL.md).
add_library(shoal_lcmtypes_c STATIC ${c_sources})
target_include_directories(shoal_lcmtypes_c SYSTEM PUBLIC ${gen_c})
target_link_libraries(shoal_lcmtypes_c PUBLIC PkgConfig::LCM)
set_source_files_properties(${c_sources} PROPERTIES GENERATED TRUE)
