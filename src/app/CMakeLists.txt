# The hdrvr command-line tool (thin over the libraries). The Qt viewer joins it here later.
find_package(CLI11 REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)

add_executable(hdrvr
  main.cpp
  cli.cpp
  cmd_jnd.cpp
  cmd_display.cpp
  cmd_bench.cpp
  cmd_present.cpp
  cmd_bench_present.cpp
  cmd_render.cpp
  cmd_bench_accuracy.cpp
  cmd_bench_render.cpp
)
target_compile_definitions(hdrvr PRIVATE
  HDRVR_VERSION="${PROJECT_VERSION}"
  HDRVR_SOURCE_RESOURCES="${HDRVR_SOURCE_RESOURCES}"
  HDRVR_SHARED_DATA="${HDRVR_SHARED_DATA}")
target_link_libraries(hdrvr PRIVATE hdrvr::hdr hdrvr::hdr_io hdrvr::render hdrvr::render_io CLI11::CLI11 nlohmann_json::nlohmann_json hdrvr::warnings)
if(TARGET hdrvr_render_vtk)
  target_link_libraries(hdrvr PRIVATE hdrvr::render_vtk)
  vtk_module_autoinit(TARGETS hdrvr MODULES ${HDRVR_VTK_LIBRARIES})
endif()
install(TARGETS hdrvr RUNTIME DESTINATION bin)
