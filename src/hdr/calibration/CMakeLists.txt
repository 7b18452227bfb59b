# hdrvr_calibration: display calibration sessions and QA — GSDF conformance (PS3.14 §6), PQ tracking,
# backlight PSF fits from camera captures, the session that builds and checks a profile, its charts.
add_library(hdrvr_calibration STATIC
  conformance.cpp
  pq_calibration.cpp
  backlight_psf_fit.cpp
  calibration.cpp
  conformance_plot.cpp
)
target_link_libraries(hdrvr_calibration PUBLIC hdrvr::display hdrvr::plot PRIVATE hdrvr::warnings)
add_library(hdrvr::calibration ALIAS hdrvr_calibration)
