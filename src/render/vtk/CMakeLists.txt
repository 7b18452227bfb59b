# hdrvr_render_vtk: VTK's own ray casters as peers of the CPU reference (the only VTK user, STYLE.md §1).
# Needs an X server at run time (Debian's VTK has no EGL/OSMesa): run under `xvfb-run -a`.
find_package(VTK 9.1 COMPONENTS RenderingVolumeOpenGL2 RenderingOpenGL2 RenderingVolume RenderingCore
  CommonCore CommonDataModel)
if(NOT VTK_FOUND)
  message(STATUS "VTK not found: hdrvr_render_vtk (VTK peers in bench render) is not built")
  return()
endif()
add_library(hdrvr_render_vtk STATIC vtk_raycaster.cpp)
target_include_directories(hdrvr_render_vtk PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_render_vtk PUBLIC hdrvr::render PRIVATE ${VTK_LIBRARIES} hdrvr::warnings)
vtk_module_autoinit(TARGETS hdrvr_render_vtk MODULES ${VTK_LIBRARIES})
target_compile_definitions(hdrvr_render_vtk PUBLIC HDRVR_HAVE_VTK=1)
add_library(hdrvr::render_vtk ALIAS hdrvr_render_vtk)
