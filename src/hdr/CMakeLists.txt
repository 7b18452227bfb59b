# src/hdr: photometry and displays, one folder a target, in pipeline order. The numeric targets use
# the standard library only (STYLE.md §1); io/ holds the file formats around them.
#   perception/   GSDF (PS3.14), PQ (ST 2084), the JND comparator
#   display/      display profiles and what each kind of display does with a luminance image
#   plot/         the one plotting module (axes, ticks, units, legend) every chart is drawn with
#   calibration/  calibration sessions and QA: conformance, PQ tracking, backlight PSF fits, charts
#   io/           JSON profiles and calibration results, float EXR and PNG, a display's output files
add_subdirectory(perception)
add_subdirectory(display)
add_subdirectory(plot)
add_subdirectory(calibration)
add_subdirectory(io)

# hdrvr::hdr: all of the numeric src/hdr, for callers that use several of its parts (the CLI, tests).
add_library(hdrvr_hdr INTERFACE)
target_link_libraries(hdrvr_hdr INTERFACE hdrvr::perception hdrvr::display hdrvr::plot hdrvr::calibration)
add_library(hdrvr::hdr ALIAS hdrvr_hdr)
