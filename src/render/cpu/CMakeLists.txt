# hdrvr_render_cpu: the CPU reference ray caster (cpu_raycaster.h), split by march: the cell march,
# the step march and the exact march (headers, instantiated together in tile_caster.cpp so the hot
# kernels inline into the tile loop), the skip tables and the driver. Standard library only (STYLE.md §1).
add_library(hdrvr_render_cpu STATIC
  cpu_raycaster.cpp
  tile_caster.cpp
  skip_tables.cpp
  cubic_batch.cpp
)
# The batched cubic march's SIMD variants (x86-64 only; elsewhere the scalar march runs): only their
# own files are built for AVX2 and AVX-512, the rest stays at the distribution's baseline;
# cubic_batch.cpp runs one only where the CPU has it. (GCC 12 warns of the `undefined` vectors its
# own gather and extract intrinsics start from, GCC bug 105593: not warnings about this code.)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(hdrvr_render_cpu PRIVATE cubic_batch_avx2.cpp cubic_batch_avx512.cpp)
  target_compile_definitions(hdrvr_render_cpu PRIVATE HDRVR_X86_SIMD=1)
  set(gcc_intrinsics_quiet "$<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>;$<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>")
  set_source_files_properties(cubic_batch_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;${gcc_intrinsics_quiet}")
  set_source_files_properties(cubic_batch_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;${gcc_intrinsics_quiet}")
endif()
target_include_directories(hdrvr_render_cpu PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_render_cpu PUBLIC hdrvr::render PRIVATE hdrvr::warnings)
add_library(hdrvr::render_cpu ALIAS hdrvr_render_cpu)
