# Tests of the VTK GPU path; they need an X server (label xserver; run ctest under xvfb-run -a).
hdrvr_add_test(render_vtk_tests
  SOURCES vtk_renderer_test.cpp
  LIBS hdrvr::render_vtk hdrvr::render_io hdrvr::hdr_io LABELS xserver)
vtk_module_autoinit(TARGETS render_vtk_tests MODULES ${HDRVR_VTK_LIBRARIES})
