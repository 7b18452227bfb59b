# Display calibration: runs DCMTK's own dcmdspfn on DCMTK's shipped monitor characteristic files
# (Debian package dcmtk, listed in packaging/debian-build-deps.txt).
find_program(HDRVR_DCMDSPFN dcmdspfn REQUIRED)
find_path(HDRVR_DCMTK_DATA monitor.lut PATHS /usr/share/dcmtk /usr/local/share/dcmtk PATH_SUFFIXES dcmtk REQUIRED)
hdrvr_add_test(calibration_tests SOURCES calibration_test.cpp pq_calibration_test.cpp backlight_psf_fit_test.cpp
  LIBS hdrvr::calibration hdrvr::hdr_io nlohmann_json::nlohmann_json LABELS unit)
target_compile_definitions(calibration_tests PRIVATE HDRVR_DCMDSPFN="${HDRVR_DCMDSPFN}" HDRVR_DCMTK_DATA="${HDRVR_DCMTK_DATA}")
