# hdrvr_sources: a path or spec → its candidate volumes → one loaded (DICOM, NRRD, the Stanford CT
# head, raw specs, the built-in phantom), for the CLI and the viewer alike. No Qt.
add_library(hdrvr_sources STATIC volume_source.cpp)
target_include_directories(hdrvr_sources PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(hdrvr_sources PUBLIC hdrvr::core PRIVATE hdrvr::dicom hdrvr::render_io hdrvr::warnings)
add_library(hdrvr::sources ALIAS hdrvr_sources)
