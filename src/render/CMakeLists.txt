# hdrvr_render: volume, derived fields, transfer functions, CPU reference renderer (issue 4).
add_library(hdrvr_volume INTERFACE)
target_include_directories(hdrvr_volume INTERFACE ${PROJECT_SOURCE_DIR}/src)
add_library(hdrvr::volume ALIAS hdrvr_volume)

# NRRD reader/writer for Volume (standard library only): used by `hdrvr import --out` and as render input.
add_library(hdrvr_nrrd STATIC nrrd.cpp)
target_include_directories(hdrvr_nrrd PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_nrrd PUBLIC hdrvr::volume PRIVATE hdrvr::warnings)
add_library(hdrvr::nrrd ALIAS hdrvr_nrrd)
