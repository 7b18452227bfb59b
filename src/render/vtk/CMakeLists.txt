# hdrvr_render_vtk: the VTK GPU render path (issue 5) — the only target that includes VTK.
# Its public header (vtk_renderer.h) includes no VTK header (pimpl), so dependants compile fast;
# they still link VTK and need vtk_module_autoinit (see tests/render/vtk and src/app).
find_package(VTK 9.1 REQUIRED COMPONENTS RenderingVolumeOpenGL2 RenderingOpenGL2 InteractionStyle
  ImagingCore CommonCore FiltersCore GLOBAL)  # GLOBAL (CMake ≥ 3.24): tests/ and src/app autoinit too
add_library(hdrvr_render_vtk STATIC
  vtk_renderer.cpp
  float_readback_pass.cpp
  exact_raycast_glsl.cpp
)
target_include_directories(hdrvr_render_vtk PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_render_vtk PUBLIC hdrvr::render ${VTK_LIBRARIES} VTK::opengl VTK::glew
  PRIVATE hdrvr::warnings)
vtk_module_autoinit(TARGETS hdrvr_render_vtk MODULES ${VTK_LIBRARIES})
add_library(hdrvr::render_vtk ALIAS hdrvr_render_vtk)
# For the targets that link it: vtk_module_autoinit(TARGETS t MODULES ${HDRVR_VTK_LIBRARIES}).
set(HDRVR_VTK_LIBRARIES ${VTK_LIBRARIES} CACHE INTERNAL "VTK modules of hdrvr_render_vtk")
