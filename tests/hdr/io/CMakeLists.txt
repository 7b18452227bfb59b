# A display's output files (drive PNGs with their chunks, EXRs) as present_io writes them.
hdrvr_add_test(hdr_io_tests SOURCES present_io_test.cpp
  LIBS hdrvr::hdr_io nlohmann_json::nlohmann_json OpenEXR::OpenEXR LABELS unit)
