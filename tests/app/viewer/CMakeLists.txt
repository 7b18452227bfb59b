# GUI tests of hdrvr-viewer: they drive the real main window under an X server (xvfb-run in CI,
# QT_QPA_PLATFORM=xcb) and write screenshots into build/artifacts/.
find_package(Qt6 REQUIRED COMPONENTS Widgets Test)
hdrvr_add_test(viewer_tests
  SOURCES qt_test_env.cpp main_window_test.cpp render_controller_test.cpp import_dialog_test.cpp
          slice_view_test.cpp tf_editor_test.cpp display_image_test.cpp preset_io_test.cpp
  LIBS hdrvr::viewer_core Qt6::Test
  LABELS xserver)
target_compile_definitions(viewer_tests PRIVATE HDRVR_ARTIFACTS_DIR="${CMAKE_BINARY_DIR}/artifacts")
if(TARGET hdrvr::render_vtk)
  target_sources(viewer_tests PRIVATE vtk_gl_view_test.cpp)  # the VTK GPU path hosted in a QOpenGLWidget
  vtk_module_autoinit(TARGETS viewer_tests MODULES ${HDRVR_VTK_LIBRARIES})
endif()
