find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(DCMTK REQUIRED CONFIG)
find_package(OpenEXR 3.1 REQUIRED CONFIG)
hdrvr_add_test(hdr_tests SOURCES gsdf_test.cpp progress_test.cpp display_profile_test.cpp present_test.cpp dual_modulation_test.cpp quantize_test.cpp pq_test.cpp output_set_test.cpp screen_levels_test.cpp display_output_test.cpp utf8_test.cpp jnd_error_test.cpp LIBS hdrvr::hdr hdrvr::hdr_io DCMTK::dcmimgle nlohmann_json::nlohmann_json OpenEXR::OpenEXR LABELS unit)

# Display calibration: runs DCMTK's own dcmdspfn on DCMTK's shipped monitor characteristic files
# (Debian package dcmtk, listed in packaging/debian-build-deps.txt).
find_program(HDRVR_DCMDSPFN dcmdspfn REQUIRED)
find_path(HDRVR_DCMTK_DATA monitor.lut PATHS /usr/share/dcmtk /usr/local/share/dcmtk PATH_SUFFIXES dcmtk REQUIRED)
hdrvr_add_test(calibration_tests SOURCES calibration_test.cpp pq_calibration_test.cpp backlight_psf_fit_test.cpp plot_test.cpp LIBS hdrvr::hdr hdrvr::hdr_io nlohmann_json::nlohmann_json LABELS unit)
target_compile_definitions(calibration_tests PRIVATE HDRVR_DCMDSPFN="${HDRVR_DCMDSPFN}" HDRVR_DCMTK_DATA="${HDRVR_DCMTK_DATA}")
