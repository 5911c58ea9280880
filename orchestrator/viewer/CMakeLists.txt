# orchestrator/viewer: what a run looks like. shoal_run_data decodes a run
# directory (log.lcm, summary.json, scenario.yaml) into tracks, events,
# acoustic frames and DAT fixes (also shoal plot's input); shoal_viewer is
# `shoal view`: a local web server for recorded and live runs, with the page
# (web/) compiled in, and a headless-Chromium driver for screenshots and tests.
shoal_add_library(shoal_run_data
  SOURCES src/log_reader.cpp src/run_data.cpp src/run_dir.cpp src/run_json.cpp src/feed.cpp
  DEPS shoal_lcmtypes shoal_codec shoal_runtime shoal_environment_node shoal_world shoal_bathymetry nlohmann_json::nlohmann_json)

set(web_files index.html app.js style.css)
set(web_deps "")
foreach(f ${web_files})
  list(APPEND web_deps ${CMAKE_CURRENT_SOURCE_DIR}/web/${f})
endforeach()
set(assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp)
string(REPLACE ";" "," web_files_arg "${web_files}")
add_custom_command(
  OUTPUT ${assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${assets_cpp} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/web "-DFILES=${web_files_arg}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${web_deps} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "viewer: embedding web/ into the binary"
  VERBATIM)

shoal_add_library(shoal_viewer
  SOURCES src/server.cpp src/browser.cpp ${assets_cpp}
  DEPS shoal_run_data PkgConfig::HTTPLIB Threads::Threads)
