# hdrvr_render_cpu: the CPU reference ray caster (cpu_raycaster.h), split by march: the cell march,
# the step march and the exact march (headers, instantiated together in tile_caster.cpp so the hot
# kernels inline into the tile loop), the skip tables and the driver. Standard library only (STYLE.md §1).
add_library(hdrvr_render_cpu STATIC
  cpu_raycaster.cpp
  tile_caster.cpp
  skip_tables.cpp
)
target_include_directories(hdrvr_render_cpu PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_render_cpu PUBLIC hdrvr::render PRIVATE hdrvr::warnings)
add_library(hdrvr::render_cpu ALIAS hdrvr_render_cpu)
