hdrvr_add_test(plot_tests SOURCES plot_test.cpp LIBS hdrvr::plot hdrvr::calibration hdrvr::hdr_io LABELS unit)
