find_package(DCMTK REQUIRED CONFIG)
hdrvr_add_test(hdr_tests SOURCES gsdf_test.cpp display_profile_test.cpp pq_test.cpp LIBS hdrvr::hdr hdrvr::hdr_io DCMTK::dcmimgle LABELS unit)
