find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(DCMTK REQUIRED CONFIG)
hdrvr_add_test(hdr_tests SOURCES gsdf_test.cpp display_profile_test.cpp present_test.cpp quantize_test.cpp pq_test.cpp LIBS hdrvr::hdr hdrvr::hdr_io DCMTK::dcmimgle nlohmann_json::nlohmann_json LABELS unit)
