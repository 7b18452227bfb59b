# hdrvr-viewer: the Qt6 workstation. src/app is the only place that includes Qt.
# hdrvr_viewer_core holds every widget and the render controller, so the GUI tests drive the same
# code the executable runs; the executable is main() and the --bench-tf-edit benchmark.
find_package(Qt6 REQUIRED COMPONENTS Widgets OpenGLWidgets Test Concurrent)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)

add_library(hdrvr_viewer_core STATIC
  display_image.cpp
  render_controller.cpp
  render_view.cpp
  tf_editor.cpp
  slice_view.cpp
  orientation_marker.cpp
  crop_box_handles.cpp
  import_dialog.cpp
  query_retrieve_dialog.cpp
  send_dialog.cpp
  synthetic_head.cpp
  output_window.cpp
  show_image.cpp
  pattern_window.cpp
  calibration_window.cpp
  preset_io.cpp
  preset_gallery.cpp
  main_window.cpp
  main_window_cuts.cpp
  main_window_files.cpp
  main_window_gallery.cpp
  main_window_history.cpp
  main_window_measurements.cpp
  main_window_output.cpp
  main_window_scene.cpp
  main_window_settings.cpp
  main_window_tf.cpp
  main_window_views.cpp
  workstation_style.cpp
)
set_target_properties(hdrvr_viewer_core PROPERTIES AUTOMOC ON)
target_include_directories(hdrvr_viewer_core PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_viewer_core
  PUBLIC hdrvr::render hdrvr::render_io hdrvr::hdr hdrvr::hdr_io hdrvr::app_resources hdrvr::app_renderers
         Qt6::Widgets Qt6::Concurrent
  PRIVATE nlohmann_json::nlohmann_json hdrvr::warnings)

# Volumes come through the resolver the CLI uses (src/app/sources), which always has the DICOM importer.
target_link_libraries(hdrvr_viewer_core PUBLIC hdrvr::sources hdrvr::dicom_net)
target_compile_definitions(hdrvr_viewer_core PUBLIC HDRVR_VIEWER_DICOM=1)
# The VTK GPU path as a second renderer when it is part of the build.
if(TARGET hdrvr::render_vtk)
  target_link_libraries(hdrvr_viewer_core PUBLIC hdrvr::render_vtk Qt6::OpenGLWidgets)
  target_sources(hdrvr_viewer_core PRIVATE vtk_gl_view.cpp)  # the VTK GPU path hosted in a QOpenGLWidget
  target_compile_definitions(hdrvr_viewer_core PUBLIC HDRVR_VIEWER_VTK=1)
endif()
add_library(hdrvr::viewer_core ALIAS hdrvr_viewer_core)

add_executable(hdrvr-viewer viewer_main.cpp bench_tf_edit.cpp)
set_target_properties(hdrvr-viewer PROPERTIES AUTOMOC ON)
target_compile_definitions(hdrvr-viewer PRIVATE HDRVR_VERSION="${PROJECT_VERSION}")
# The About box states what it was built with (variables from src/app/CMakeLists.txt).
target_compile_definitions(hdrvr_viewer_core PRIVATE HDRVR_VERSION="${PROJECT_VERSION}" HDRVR_BUILD_DATE="${HDRVR_BUILD_DATE}"
  HDRVR_BUILT_WITH="${HDRVR_BUILT_WITH}")
target_link_libraries(hdrvr-viewer PRIVATE hdrvr::viewer_core hdrvr::warnings)
install(TARGETS hdrvr-viewer RUNTIME DESTINATION bin)
if(TARGET hdrvr::render_vtk)
  vtk_module_autoinit(TARGETS hdrvr-viewer MODULES ${HDRVR_VTK_LIBRARIES})
endif()
