# src/render: derived fields, transfer functions, the renderer interface and registry, the views of
# a volume; the CPU reference renderer is cpu/ (hdrvr_render_cpu), the VTK GPU path vtk/.

# hdrvr_render, the numeric core: the standard library only (STYLE.md §1): it links hdrvr_core and src/hdr's numeric targets, nothing else.
add_library(hdrvr_render STATIC
  operators.cpp
  derived_fields.cpp
  transfer_function.cpp
  auto_tf.cpp
  camera.cpp
  cuts.cpp
  volume_renderer.cpp
  renderer_registry.cpp
  chroma.cpp
  analytic_scenes.cpp
  image_compare.cpp
  tf_plot.cpp
  mpr.cpp
  slice_measure.cpp
  head_phantom_volume.cpp
)
target_include_directories(hdrvr_render PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_render PUBLIC hdrvr::core hdrvr::display hdrvr::plot PRIVATE hdrvr::warnings)
add_library(hdrvr::render ALIAS hdrvr_render)

add_subdirectory(io)
add_subdirectory(cpu)
if(HDRVR_WITH_VTK)
  add_subdirectory(vtk)  # the VTK GPU render path
endif()
