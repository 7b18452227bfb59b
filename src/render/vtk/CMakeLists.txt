# hdrvr_render_vtk: the VTK render paths (the only VTK user, STYLE.md §1):
#  - VtkGpuRenderer (vtk_renderer.h): vtkGPUVolumeRayCastMapper with the CPU reference's
#    integral in a shader replacement, float read-back; its public header includes no VTK header;
#  - VTK's stock CPU and GPU ray casters as peers for `hdrvr bench render` (vtk_raycaster.h).
# Needs an X server at run time (Debian's VTK has no EGL/OSMesa): run under `xvfb-run -a`.
find_package(VTK 9.1 REQUIRED COMPONENTS RenderingVolumeOpenGL2 RenderingOpenGL2 RenderingVolume RenderingCore
  InteractionStyle ImagingCore CommonCore CommonDataModel FiltersCore
  GLOBAL)  # GLOBAL (CMake ≥ 3.24): tests/ and src/app run vtk_module_autoinit on their targets too
add_library(hdrvr_render_vtk STATIC
  vtk_renderer.cpp
  gpu_scene.cpp
  embedded_view.cpp
  float_readback_pass.cpp
  exact_raycast_glsl.cpp
  gpu_layout.cpp
  vtk_raycaster.cpp
)
target_include_directories(hdrvr_render_vtk PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_render_vtk PUBLIC hdrvr::render ${VTK_LIBRARIES} VTK::opengl VTK::glew
  PRIVATE hdrvr::warnings)
vtk_module_autoinit(TARGETS hdrvr_render_vtk MODULES ${VTK_LIBRARIES})
target_compile_definitions(hdrvr_render_vtk PUBLIC HDRVR_HAVE_VTK=1)
add_library(hdrvr::render_vtk ALIAS hdrvr_render_vtk)
# For the targets that link it: vtk_module_autoinit(TARGETS t MODULES ${HDRVR_VTK_LIBRARIES}).
set(HDRVR_VTK_LIBRARIES ${VTK_LIBRARIES} CACHE INTERNAL "VTK modules of hdrvr_render_vtk")
