# GUI tests of hdrvr-viewer: they drive the real main window under an X server (xvfb-run in CI,
# QT_QPA_PLATFORM=xcb) and write screenshots into build/artifacts/.
find_package(Qt6 REQUIRED COMPONENTS Widgets Test)
function(hdrvr_add_viewer_test name)
  hdrvr_add_test(${name} SOURCES qt_test_env.cpp ${ARGN} LIBS hdrvr::viewer_core Qt6::Test LABELS xserver)
  target_compile_definitions(${name} PRIVATE HDRVR_ARTIFACTS_DIR="${CMAKE_BINARY_DIR}/artifacts")
  if(TARGET hdrvr::render_vtk)
    vtk_module_autoinit(TARGETS ${name} MODULES ${HDRVR_VTK_LIBRARIES})
  endif()
endfunction()

hdrvr_add_viewer_test(viewer_tests
  main_window_test.cpp render_controller_test.cpp import_dialog_test.cpp slice_view_test.cpp tf_editor_test.cpp
  display_image_test.cpp preset_io_test.cpp orientation_gui_test.cpp)
# The display calibration session (Tools → Calibrate display…, issue 7): its own binary, so it builds
# and runs without the render-heavy tests above.
hdrvr_add_viewer_test(calibration_window_tests calibration_window_test.cpp)
# The VTK GPU path hosted in a QOpenGLWidget (issue 6).
if(TARGET hdrvr::render_vtk)
  hdrvr_add_viewer_test(hosted_view_tests vtk_gl_view_test.cpp)
endif()
# Linked MPR (crosshairs, readout, zoom/pan) and the slice views' measurements.
hdrvr_add_viewer_test(linked_mpr_tests linked_mpr_gui_test.cpp)
