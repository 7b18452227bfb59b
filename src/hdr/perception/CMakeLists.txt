# hdrvr_perception: what the eye sees — the DICOM GSDF (PS3.14), SMPTE ST 2084 PQ, and the one JND
# comparator every error figure is measured with.
add_library(hdrvr_perception STATIC gsdf.cpp pq.cpp jnd_error.cpp)
target_link_libraries(hdrvr_perception PUBLIC hdrvr::core PRIVATE hdrvr::warnings)
add_library(hdrvr::perception ALIAS hdrvr_perception)
