# GUI tests of hdrvr-viewer: they drive the real main window under an X server (xvfb-run in CI,
# QT_QPA_PLATFORM=xcb) and write screenshots into build/artifacts/.
find_package(Qt6 REQUIRED COMPONENTS Widgets Test)
function(hdrvr_add_viewer_test name)
  hdrvr_add_test(${name} SOURCES qt_test_env.cpp ${ARGN} LIBS hdrvr::viewer_core hdrvr::dicom hdrvr::render_io Qt6::Test LABELS xserver)
  target_compile_definitions(${name} PRIVATE HDRVR_ARTIFACTS_DIR="${CMAKE_BINARY_DIR}/artifacts")
  if(TARGET hdrvr::render_vtk)
    vtk_module_autoinit(TARGETS ${name} MODULES ${HDRVR_VTK_LIBRARIES})
  endif()
endfunction()

hdrvr_add_viewer_test(viewer_tests
  main_window_test.cpp render_controller_test.cpp import_dialog_test.cpp slice_view_test.cpp tf_editor_test.cpp
  display_image_test.cpp preset_io_test.cpp orientation_marker_test.cpp view_history_test.cpp)
# The Cuts dock (crop box, clip planes, slab): its own binary, beside the tests above.
hdrvr_add_viewer_test(viewer_cuts_tests main_window_cuts_test.cpp)
# Presets → Gallery… (thumbnails rendered in the background): its own binary.
hdrvr_add_viewer_test(viewer_gallery_tests preset_gallery_test.cpp)
# The display calibration session (Tools → Calibrate display…): its own binary, so it builds
# and runs without the render-heavy tests above.
hdrvr_add_viewer_test(calibration_window_tests calibration_window_test.cpp)
# The VTK GPU path hosted in a QOpenGLWidget.
if(TARGET hdrvr::render_vtk)
  hdrvr_add_viewer_test(hosted_view_tests vtk_gl_view_test.cpp)
endif()
# The output paths read back from an X screen (XGetImage through xcb): the binary starts its own
# Xvfb at depth 30 and at depth 24 (--depth=N), so each depth is its own set of tests.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HDRVR_XCB REQUIRED IMPORTED_TARGET xcb)
add_executable(screen_readback_tests qt_test_env.cpp output_window_readback_test.cpp)
target_link_libraries(screen_readback_tests PRIVATE hdrvr::viewer_core Qt6::Test PkgConfig::HDRVR_XCB GTest::gtest hdrvr::warnings)
target_compile_definitions(screen_readback_tests PRIVATE HDRVR_ARTIFACTS_DIR="${CMAKE_BINARY_DIR}/artifacts"
  HDRVR_SHARED_DATA="${HDRVR_SHARED_DATA}" HDRVR_SOURCE_RESOURCES="${HDRVR_SOURCE_RESOURCES}"
  HDRVR_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_include_directories(screen_readback_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
set_target_properties(screen_readback_tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
if(TARGET hdrvr::render_vtk)
  vtk_module_autoinit(TARGETS screen_readback_tests MODULES ${HDRVR_VTK_LIBRARIES})
endif()
add_dependencies(screen_readback_tests hdrvr-viewer)
foreach(depth 30 24)
  gtest_discover_tests(screen_readback_tests TEST_PREFIX "depth${depth}." EXTRA_ARGS --depth=${depth}
    DISCOVERY_TIMEOUT 60 PROPERTIES LABELS xserver)
endforeach()

# The shared X server takes every connection (the cause of the GUI tests' rare start-up failures).
add_test(NAME XServer.TakesEveryConnectionBetweenTestProcesses COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/x_server_test.sh)
set_tests_properties(XServer.TakesEveryConnectionBetweenTestProcesses PROPERTIES LABELS xserver)
# Linked MPR (crosshairs, readout, zoom/pan) and the slice views' measurements.
hdrvr_add_viewer_test(linked_mpr_tests main_window_linked_mpr_test.cpp)
# Saved scenes: the viewer saves one, the built `hdrvr render --scene` renders it (so it needs the CLI).
hdrvr_add_viewer_test(viewer_scene_tests main_window_scene_test.cpp)
target_link_libraries(viewer_scene_tests PRIVATE hdrvr::hdr_io nlohmann_json::nlohmann_json)
add_dependencies(viewer_scene_tests hdrvr)
# Query/Retrieve and Send to PACS against an Orthanc the tests start (Debian's 'orthanc', a build
# dependency; without it the tests fail and say so).
find_program(HDRVR_ORTHANC Orthanc PATHS /usr/sbin /usr/bin)
hdrvr_add_viewer_test(pacs_viewer_tests query_retrieve_dialog_test.cpp)
target_link_libraries(pacs_viewer_tests PRIVATE hdrvr::dicom_net)
target_compile_definitions(pacs_viewer_tests PRIVATE HDRVR_ORTHANC="${HDRVR_ORTHANC}")
add_dependencies(pacs_viewer_tests hdrvr)
