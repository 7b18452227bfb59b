# Tests of the VTK GPU path; they need an X server (label xserver; run ctest under xvfb-run -a).
hdrvr_add_test(render_vtk_tests
  SOURCES vtk_renderer_test.cpp gpu_layout_test.cpp
  LIBS hdrvr::render_vtk hdrvr::render_cpu hdrvr::render_io hdrvr::hdr_io LABELS xserver)
vtk_module_autoinit(TARGETS render_vtk_tests MODULES ${HDRVR_VTK_LIBRARIES})
# The built-in phantom through the DICOM importer, when that library is part of the build.
if(TARGET hdrvr::dicom)
  target_link_libraries(render_vtk_tests PRIVATE hdrvr::dicom)
  target_compile_definitions(render_vtk_tests PRIVATE HDRVR_TEST_PHANTOM=1)
endif()
