# The hdrvr command-line tool (thin over the libraries) and the Qt viewer (viewer/).
find_package(CLI11 REQUIRED CONFIG)

# Resource folders (display profiles), shared by the CLI and the viewer; standard library only.
add_library(hdrvr_app_resources STATIC resources.cpp)
target_include_directories(hdrvr_app_resources PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(hdrvr_app_resources PRIVATE HDRVR_SOURCE_RESOURCES="${HDRVR_SOURCE_RESOURCES}")
target_link_libraries(hdrvr_app_resources PUBLIC hdrvr::render_io PRIVATE hdrvr::warnings)
add_library(hdrvr::app_resources ALIAS hdrvr_app_resources)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)

# The CLI's progress line and its cancel on SIGINT/SIGTERM (standard library and POSIX only; tested).
add_library(hdrvr_app_progress STATIC progress_line.cpp)
target_include_directories(hdrvr_app_progress PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_app_progress PRIVATE hdrvr::warnings)
add_library(hdrvr::app_progress ALIAS hdrvr_app_progress)

# The renderer registry with this build's factories (the CPU reference; the VTK GPU path with VTK),
# shared by the CLI and the viewer.
add_library(hdrvr_app_renderers STATIC renderers.cpp)
target_include_directories(hdrvr_app_renderers PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_app_renderers PUBLIC hdrvr::render_cpu PRIVATE hdrvr::warnings)
if(TARGET hdrvr_render_vtk)
  target_link_libraries(hdrvr_app_renderers PUBLIC hdrvr::render_vtk)
endif()
add_library(hdrvr::app_renderers ALIAS hdrvr_app_renderers)

add_subdirectory(sources)

add_executable(hdrvr
  main.cpp
  cli.cpp
  cmd_jnd.cpp
  cmd_display.cpp
  cmd_bench.cpp
  cmd_present.cpp
  cmd_bench_present.cpp
  cmd_import.cpp
  cmd_phantom.cpp
  cmd_bench_import.cpp
  cmd_bench_pacs.cpp
  cmd_calibrate.cpp
  cmd_render.cpp
  cmd_slices.cpp
  cmd_measure.cpp
  cmd_presets.cpp
  cmd_bench_accuracy.cpp
  cmd_bench_render.cpp
  cmd_bench_lossless.cpp
  cmd_pacs.cpp
)
# `hdrvr --version` states what it was built with; the versions come from the packages' CMake configs.
find_package(OpenEXR CONFIG QUIET)
find_package(DCMTK CONFIG QUIET)
find_package(VTK CONFIG QUIET COMPONENTS CommonCore)
find_package(Qt6 QUIET COMPONENTS Core)
string(TIMESTAMP HDRVR_BUILD_DATE "%Y-%m-%d" UTC)  # honours SOURCE_DATE_EPOCH (reproducible builds)
set(HDRVR_BUILT_WITH "VTK ${VTK_VERSION}, Qt ${Qt6_VERSION}, DCMTK ${DCMTK_VERSION}, OpenEXR ${OpenEXR_VERSION}")
target_compile_definitions(hdrvr PRIVATE
  HDRVR_VERSION="${PROJECT_VERSION}"
  HDRVR_BUILD_DATE="${HDRVR_BUILD_DATE}"
  HDRVR_BUILT_WITH="${HDRVR_BUILT_WITH}"
  HDRVR_SOURCE_RESOURCES="${HDRVR_SOURCE_RESOURCES}"
  HDRVR_SHARED_DATA="${HDRVR_SHARED_DATA}")
target_link_libraries(hdrvr PRIVATE hdrvr::hdr hdrvr::hdr_io hdrvr::app_resources hdrvr::app_progress hdrvr::app_renderers hdrvr::sources hdrvr::dicom hdrvr::dicom_net hdrvr::render_io hdrvr::render
  hdrvr::render_io CLI11::CLI11 nlohmann_json::nlohmann_json hdrvr::warnings)
if(TARGET hdrvr_render_vtk)
  target_link_libraries(hdrvr PRIVATE hdrvr::render_vtk)
  vtk_module_autoinit(TARGETS hdrvr MODULES ${HDRVR_VTK_LIBRARIES})
endif()
install(TARGETS hdrvr RUNTIME DESTINATION bin)

if(HDRVR_WITH_QT)
  add_subdirectory(viewer)
endif()
